"""The xArm6, a second robot from a data file, in the kitchen: retrieve plans solved and
replays valid in physics through the CLI, and the IK of a pick from an open drawer is scored
with that drawer pulled out, as the step has it (scored against the closed drawer every
posture inside the drawer counted as a collision and the branch fell to the smallest pose
error: a shoulder turned half round, which the motion into the drawer could not reach); its
sphere model, with the file's self-inset, calls no self-contact PyBullet finds clear."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from shycobra_cli.cli import main
from shycobra_cli.plugins.registry import GeneratorContext
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.worlds.kitchen.agreement import CLEAR, DEEP, compare
from shycobra_cli.worlds.kitchen.generators import (
    ARM_CLEARANCE,
    ik_for_button,
    ik_for_grasp,
    ik_pouring,
)
from shycobra_cli.worlds.kitchen.scene import PRESS_DEPTH, drawers_holding
from shycobra_cli.worlds.kitchen.world import KitchenWorld
from shycobra_cli.worlds.robots.registry import robot

PEAR_IN_DRAWER2 = (1.29, 0.0, 0.77, 0.0)  # retrieve.pddl's pear, the drawer pulled out
# self-contacts PyBullet finds 3.2-8.0 mm deep (links 3-4 on the gripper's outer knuckles,
# link1 on link5) that the sphere model with the Panda's self-inset (0.8) called clear
SELF_CONTACTS = {
    "start": [[0.99, -0.78, -2.63, -0.23, 2.87, 4.82], [4.33, 0.72, -1.98, -2.03, 2.86, 1.39]],
    "cabinet": [[-0.35, 1.31, -1.75, 3.34, 2.88, 1.74]],
    "sink": [[0.45, -1.94, -1.0, -2.31, 2.88, -4.96]],
    "dining": [[0.96, -0.65, 0.05, 2.99, 0.44, -4.7]],
}


@pytest.fixture(scope="module")
def xarm_world():
    return KitchenWorld.create(robot=robot("xarm6"))


def test_a_pose_inside_a_pulled_out_drawer_is_that_drawers_and_no_other(xarm_world):
    scene = xarm_world.scene
    travel = np.array([scene.drawer_travel, 0.0, 0.0, 0.0])
    poses = np.array([PEAR_IN_DRAWER2, np.add(PEAR_IN_DRAWER2, travel), (0.0, 0.0, 0.77, 0.0)])
    assert drawers_holding(scene, poses) == ["drawer2", None, None]
    assert drawers_holding(scene, poses, pulled=False) == [None, "drawer2", None]


def test_picks_from_an_open_drawer_are_clear_with_that_drawer_pulled_out(xarm_world):
    """Every posture the Grip generator gives for the pear in drawer2 is clear of the
    kitchen with drawer2 pulled out (the state pick-from-drawer has)."""
    rng = np.random.default_rng(0)
    n = 12
    p = np.tile(PEAR_IN_DRAWER2, (n, 1))
    g = np.column_stack([rng.uniform(-1.0, 1.0, n), np.full(n, 0.065)])
    q = ik_for_grasp(xarm_world, rng, n, GeneratorContext(("cabinet", "pear", None, p, g), 2))
    arm = xarm_world.arm
    assert (arm.pose_errors(q, "cabinet", *arm.tcp_targets("pear", p, g)) < 0.004).all()
    depth = arm.penetration(q, "cabinet", "drawer2")
    assert (depth < ARM_CLEARANCE).all(), depth


def test_the_xarm_presses_the_cook_button_clear_of_the_counter(xarm_world):
    """A press sends the closed fingertips PRESS_DEPTH into the button whatever their reach:
    the xArm's open fingers (20 mm beyond its grasp point) sent with the grasp point at the
    2 cm button's top straddled it down to the counter, every posture 4.8 mm into it."""
    gripper = xarm_world.arm.robot.gripper
    position, _ = xarm_world.button_target("cook")
    top = xarm_world.scene.buttons["cook"].top
    assert position[2] - gripper.pressing_fingertip == pytest.approx(top - PRESS_DEPTH)
    panda = KitchenWorld.create()
    assert panda.button_target("cook")[0][2] == pytest.approx(top)  # the Panda's as it was
    ctx = GeneratorContext(("stove", "cook", None), 2)
    q = ik_for_button(xarm_world, np.random.default_rng(0), 6, ctx)
    assert (xarm_world.arm.penetration(q, "stove", None) < ARM_CLEARANCE).all()


def test_a_generator_asked_for_no_rows_gives_none(xarm_world):
    """The forward pass may ask a generator for 0 samples (cook with the xArm asked the
    pouring IK so: its frames stacked to a shapeless array and the einsum raised)."""
    ctx = GeneratorContext(("stove", "cup", np.zeros((0, 2)), None), 3)
    q = ik_pouring(xarm_world, np.random.default_rng(0), 0, ctx)
    assert q.shape == (0, xarm_world.arm.dof)


def test_the_xarm_model_calls_no_self_contact_pybullet_finds_clear(xarm_world):
    """The batched model must be conservative: with the robot file's self-inset, each of
    these self-contacts is a collision for it too."""
    for station, qs in SELF_CONTACTS.items():
        model, physics, _, _ = compare(xarm_world, station, None, np.array(qs))
        assert (physics > DEEP).all()
        assert (model >= CLEAR).all(), (station, model)


def test_the_xarm_plans_retrieve_solved_and_valid_in_physics():
    args = [str(domain_file("kitchen")), str(problem_file("kitchen", "retrieve"))]
    run = CliRunner().invoke(main, ["plan", *args, "--robot", "xarm6", "--seed", "0", "--json"])
    assert run.exit_code == 0, run.output
    report = json.loads(run.output)
    assert report["status"] == "solved" and report["violated"] == []
    assert report["validation"]["ok"] and report["validation"]["issues"] == []
    picks = [s for s in report["steps"] if s["action"] == "pick-from-drawer"]
    assert len(picks) == 1 and len(picks[0]["bindings"]["q"]) == 6

"""Where the held object sits in the hand, seen before a placement, and the placement
corrected for it (``worlds/kitchen/in_hand``): a pear held 20 mm off its grasp is put where
the plan put it, an offset the noise explains is left alone."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.planner.skeleton import skeleton_from_plan
from shycobra_cli.resources import domain_file
from shycobra_cli.task import load_domain
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.geometry import Frame
from shycobra_cli.worlds.kitchen.in_hand import corrected_placement, in_hand_offset
from shycobra_cli.worlds.kitchen.world import KitchenWorld

PEAR = np.array([0.42, -1.72, 0.9, 0.0])  # on the stove's counter
GRASP = np.array([0.3, 0.065])
# putting the pear down on the stove's counter: its constraints on ?q (ApproachH) are checked
STEP = skeleton_from_plan(
    load_domain(domain_file("kitchen")), [("place", ("pear", "stove-top", "stove"))], 1.0
).steps[0]


@pytest.fixture(scope="module")
def placed():
    """The world and the configuration whose hand holds the pear at PEAR by GRASP."""
    world = KitchenWorld.create(poses={"pear": tuple(PEAR)})
    world.at_station("stove")
    position, rotation = world.arm.tcp_targets("pear", PEAR[None], GRASP[None])
    q, err = world.arm.inverse(position, rotation, "stove", np.random.default_rng(0), restarts=8)
    assert err[0] < 0.002
    return world, q[0]


def _held_at(world, q, offset):
    """The pear's bottom centre (world) held at ``offset`` (hand frame) from its grasp."""
    expected, _ = world.arm.held_frames("pear", q[None], GRASP[None], "stove")
    _, hand_r = world.arm.tcp(q[None], "stove")
    return expected[0] + hand_r[0] @ offset


def test_an_offset_seen_beyond_the_noise_is_undone_at_the_placement(placed):
    world, q = placed
    off = np.array([0.02, -0.004, 0.003])  # along the pads, a little along the closing axis
    seen = _held_at(world, q, off)
    found = in_hand_offset(world.arm, "stove", "pear", q, GRASP, seen, 0.003**2 * np.eye(3), 0.001)
    np.testing.assert_allclose(found.offset, off, atol=1e-9)
    assert found.real and found.distance2 > 20
    corrected = corrected_placement(world.arm, "stove", q, found, np.random.default_rng(1))
    assert corrected is not None
    q2, moved = corrected
    assert moved == pytest.approx(np.linalg.norm(off[:2]), abs=1e-6)
    # held at the offset, the pear lands where q put it held by its grasp (height aside)
    np.testing.assert_allclose(_held_at(world, q2, off)[:2], PEAR[:2], atol=0.002)
    assert abs(_held_at(world, q, off)[0] - PEAR[0]) > 0.005  # uncorrected it would not


def test_an_offset_the_noise_explains_is_no_offset(placed):
    world, q = placed
    seen = _held_at(world, q, np.array([0.003, 0.002, 0.0]))
    cov = 0.003**2 * np.eye(3)
    assert not in_hand_offset(world.arm, "stove", "pear", q, GRASP, seen, cov, 0.001).real
    # the joints' noise counts too: 30 mrad a joint puts the hand centimetres off
    far = _held_at(world, q, np.array([0.02, 0.0, 0.0]))
    assert not in_hand_offset(world.arm, "stove", "pear", q, GRASP, far, cov, 0.03).real


def test_the_executor_places_a_pear_held_off_its_grasp_where_the_plan_put_it(placed):
    world, q = placed
    rng = np.random.default_rng(2)
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, q.copy(), "stove")
    off = np.array([-0.025, 0.003, 0.0])
    grasp_in_hand = world.grasp_frame("pear", GRASP).inverse()  # the pear in the hand's frame
    # the pear in the hand's frame, ``off`` from where the grasp has it
    executor.held = ("pear", Frame(grasp_in_hand.position + off, grasp_in_hand.rotation))
    v = {"?q0": q, "?t": np.zeros(14), "?q": q, "?g": GRASP, "?p": PEAR}
    v2, note = executor._placing(STEP, "pear", v)
    assert "25 mm off its grasp, the hand moved 25 mm" in note
    executor.q = v2["?q"]
    executor._carry()
    np.testing.assert_allclose(world.object_pose("pear")[:2], PEAR[:2], atol=0.002)
    # held by its grasp, nothing is corrected
    executor.held = ("pear", grasp_in_hand)
    executor.q = q.copy()
    assert executor._placing(STEP, "pear", v) == (v, "")

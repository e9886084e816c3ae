"""The kitchen world in PyBullet DIRECT mode: scene, robot, constraint functions, generators."""

from __future__ import annotations

import dataclasses
import zlib

import numpy as np
import pytest

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.language.syntax import Atom
from shycobra_cli.plugins import REGISTRY, GeneratorContext
from shycobra_cli.worlds.kitchen.arm import DOWN
from shycobra_cli.worlds.kitchen.bullet import pb
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.generators import _ik_fixed
from shycobra_cli.worlds.kitchen.geometry import carried_pose
from shycobra_cli.worlds.kitchen.object_steps import resting_facts
from shycobra_cli.worlds.kitchen.scene import PLATES, default_scene
from shycobra_cli.worlds.kitchen.world import VIA_POINTS, KitchenWorld
from shycobra_cli.worlds.robots.registry import robot

PEAR_IN_DRAWER = np.array([1.29, 0.0, 0.77, 0.0])  # x, y, z of the bottom centre, yaw

HOME = robot("panda").home


@pytest.fixture(scope="module")
def world():
    w = KitchenWorld.create(poses={"pear": tuple(PEAR_IN_DRAWER)})
    yield w


def fn(name):
    return REGISTRY.find_constraint(name, "kitchen").function


def test_scene_has_every_named_body_and_sliding_drawers(world):
    assert set(world.bodies.drawer_joints) == {"drawer1", "drawer2", "drawer3"}
    assert set(world.bodies.movables) == {"pear", "cup", "tray", "plate1", "plate2"}
    assert set(world.bodies.containers) == {"basin", "saucepan"}
    world.set_open_drawer("drawer2")
    states = {
        n: pb.getJointState(world.bodies.cabinet, j, physicsClientId=world.client)[0]
        for n, j in world.bodies.drawer_joints.items()
    }
    assert states == {
        "drawer1": 0.0,
        "drawer2": pytest.approx(world.scene.drawer_travel),
        "drawer3": 0.0,
    }
    world.set_open_drawer(None)


@pytest.mark.parametrize("station", ["start", "cabinet", "sink", "stove", "dining"])
def test_home_posture_is_collision_free_at_every_station(world, station):
    world.at_station(station)
    world.robot.set_arm(HOME)
    assert world.robot.penetration(set(world.bodies.movables.values())) == 0.0


def test_ik_is_verified_by_forward_kinematics(world):
    rng = np.random.default_rng(0)
    world.at_station("cabinet")
    target = PEAR_IN_DRAWER[:3] + [0, 0, 0.05]
    q, err = world.robot.inverse(target, DOWN, rng)
    pos, _ = world.robot.tcp_pose(q)
    assert err < 0.004 and np.linalg.norm(pos - target) < 0.004
    assert np.all(q >= world.robot.lower) and np.all(q <= world.robot.upper)


def _grasp_conf(world, station, obj, p, g):
    world.at_station(station)
    q, err = world.robot.inverse(*world.tcp_target(obj, p, g), np.random.default_rng(1))
    assert err < 0.004
    return q


def test_kin_scores_a_reaching_configuration_and_rejects_another(world):
    g = np.array([0.3, 0.05])
    q = _grasp_conf(world, "cabinet", "pear", PEAR_IN_DRAWER, g)
    bad = q + np.array([0.3, 0, 0, 0, 0, 0, 0])
    v = fn("Kin")(
        world,
        "cabinet",
        "pear",
        np.stack([q, bad]),
        np.stack([PEAR_IN_DRAWER] * 2),
        np.stack([g] * 2),
    )
    assert v[0] < 0.005 and v[1] > 0.05


def test_grasph_bands(world):
    v = fn("GraspH")(world, "pear", np.array([[0.0, 0.06], [0.0, 0.12], [1.0, 0.0]]))
    np.testing.assert_allclose(v, [0.0, 0.04, 0.05], atol=1e-9)  # band 5-8 cm


def test_stable_inbasin_insaucepan(world):
    basin = np.r_[world.scene.containers["basin"].floor, 0.0]
    pan = np.r_[world.scene.containers["saucepan"].floor, 0.0]
    table = world.scene.surfaces["table-top"]
    on_table = np.array([table.center[0], table.center[1], table.top, 0.0])
    assert fn("Stable")(
        world, "cup", np.stack([on_table, on_table + [0, 0, 0.05, 0]]), "table-top"
    ) == pytest.approx([0, 0.05])
    assert (
        fn("Stable")(
            world, "cup", np.array([[table.center[0] + 0.5, 0, table.top, 0]]), "table-top"
        )[0]
        > 0.05
    )
    v = fn("InBasin")(world, "pear", np.array([basin, basin + [0.3, 0, 0, 0]]))
    assert v[0] == 0.0 and v[1] > 0.1
    v = fn("InSaucepan")(world, "pear", np.array([pan, basin]))
    assert v[0] == 0.0 and v[1] > 1.0


def test_cfree_sees_the_cabinet(world):
    world.at_station("cabinet")
    inside = _grasp_conf(
        world, "start", "pear", np.array([0.5, 0.0, 0.5, 0.0]), np.array([0.0, 0.05])
    )
    zeros = np.zeros((2, 7 * VIA_POINTS))
    # at the start station the reach is clear; the same motion at the cabinet drives into it
    at_start = fn("CFree")(world, "start", np.stack([HOME, HOME]), zeros, np.stack([HOME, inside]))
    assert at_start[0] == 0.0 and at_start[1] == 0.0
    world.at_station("cabinet")
    # reaching for a point inside the closed cabinet (best effort: it cannot get there)
    far, _ = world.robot.inverse(np.array([1.6, 0.0, 0.6]), DOWN, np.random.default_rng(1))
    v = fn("CFree")(world, "cabinet", np.stack([HOME]), zeros[:1], np.stack([far]))
    assert v[0] > 0.002


def test_cfreeh_includes_the_held_object(world):
    world.at_station("sink")
    basin = np.r_[world.scene.containers["basin"].floor, 0.0]
    g = np.array([0.0, 0.05])
    low = _grasp_conf(world, "sink", "pear", basin, g)  # pear on the basin floor: clear
    into_wall = _grasp_conf(
        world, "sink", "pear", basin + [0.0, -0.17, 0.02, 0.0], g
    )  # through a wall
    zeros = np.zeros((2, 7 * VIA_POINTS))
    v = fn("CFreeH")(
        world,
        "sink",
        "pear",
        np.stack([g, g]),
        np.stack([low, into_wall]),
        zeros,
        np.stack([low, into_wall]),
    )
    assert v[0] <= 0.004 and v[1] > 0.004


def test_motion_prefers_straight(world):
    q = np.stack([HOME, HOME])
    t = np.zeros((2, 7 * VIA_POINTS))
    t[1] += 0.3
    v = fn("Motion")(world, q, t, q + 0.5)
    assert v[0] == pytest.approx(0.0, abs=1e-9) and v[1] > 0.5


def test_handle_and_press_generators_satisfy_their_constraints(world):
    rng = np.random.default_rng(0)
    gen = REGISTRY.find_generator("conf", "kitchen", "Handle").function
    closed = gen(world, rng, 5, GeneratorContext(("drawer2", None, None), 1))
    opened = gen(world, rng, 5, GeneratorContext(("drawer2", closed, None), 2))
    v = fn("Handle")(world, "drawer2", closed, opened)
    assert np.median(v) < 0.005
    assert fn("Handle")(world, "drawer2", np.stack([HOME]), np.stack([HOME]))[0] > 0.1
    press = REGISTRY.find_generator("conf", "kitchen", "Press").function(
        world, rng, 4, GeneratorContext(("sink", "tap", None), 2)
    )
    assert np.median(fn("Press")(world, "sink", "tap", press)) < 0.005


@pytest.mark.parametrize("seed", [0, 1, 17, 20])  # 1, 17, 20: the old search missed drawer2
def test_every_drawer_handle_is_reached_closed_and_pulled_out(seed):
    # the middle drawer pulled out is at the edge of the arm's reach (the elbow at its
    # limit): from random rest postures IK found it in some runs only, and a miss was cached
    # for the whole run; the pull is now followed from the closed grips
    world = KitchenWorld.create()
    rng = np.random.default_rng(seed)
    gen = REGISTRY.find_generator("conf", "kitchen", "Handle").function
    for drawer in ("drawer2", "drawer1", "drawer3"):
        closed = gen(world, rng, 4, GeneratorContext((drawer, None, None), 1))
        pulled = gen(world, rng, 4, GeneratorContext((drawer, closed, None), 2))
        assert np.all(fn("Handle")(world, drawer, closed, pulled) < 0.005), drawer


def test_an_ik_miss_on_a_fixed_target_is_not_cached(world):
    world.at_station("cabinet")
    far = (np.array([3.0, 0.0, 1.0]), DOWN)  # 2.3 m from the base: out of reach
    rng = np.random.default_rng(0)
    rows = _ik_fixed(world, rng, ("test", "far"), "cabinet", far, 3, distinct=1)
    assert rows.shape == (3, 7) and ("test", "far") not in world.ik_cache


def test_grasp_generators_and_ik_satisfy_graspH_and_kin(world):
    rng = np.random.default_rng(2)
    g = REGISTRY.find_generator("grasp", "kitchen", "GraspH").function(
        world, rng, 10, GeneratorContext(("pear", None), 1)
    )
    assert np.all(fn("GraspH")(world, "pear", g) == 0.0)
    p = np.tile(PEAR_IN_DRAWER, (10, 1))
    q = REGISTRY.find_generator("conf", "kitchen", "Kin").function(
        world, rng, 10, GeneratorContext(("cabinet", "pear", None, p, g), 2)
    )
    assert np.mean(fn("Kin")(world, "cabinet", "pear", q, p, g) < 0.005) >= 0.9


def test_placement_generators_land_inside(world):
    rng = np.random.default_rng(3)
    for via, name in (("InBasin", "InBasin"), ("InSaucepan", "InSaucepan")):
        p = REGISTRY.find_generator("pose", "kitchen", via).function(
            world, rng, 20, GeneratorContext(("pear", None), 1)
        )
        assert np.all(fn(name)(world, "pear", p) <= 0.002)  # inside: within tolerance


def test_a_placement_in_the_middle_scores_better_than_one_at_the_edge(world):
    """Stable (and the containers' placements) keep a margin: 0 two centimetres from every
    edge, the tolerance at an edge, beyond it more."""
    table = world.scene.surfaces["table-top"]
    low, high = table.xy_bounds()
    r = world.movable("pear").radius
    centre = [(low[0] + high[0]) / 2, (low[1] + high[1]) / 2]
    poses = np.array(
        [
            [*centre, table.top, 0.0],
            [low[0] + r + 0.01, centre[1], table.top, 0.0],  # 1 cm from the edge
            [low[0] + r, centre[1], table.top, 0.0],  # the footprint at the edge
            [low[0] + r - 0.01, centre[1], table.top, 0.0],  # 1 cm over it
        ]
    )
    v = fn("Stable")(world, "pear", poses, "table-top")
    np.testing.assert_allclose(v, [0.0, 0.001, 0.002, 0.012], atol=1e-9)


def test_grasp_feasible_later(world):
    basin = np.r_[world.scene.containers["basin"].floor, 0.0]
    g = np.array([[0.0, 0.05], [0.0, 0.05]])
    v = fn("Grasp")(world, "sink", "pear", g, np.stack([basin, basin + [3.0, 0, 0, 0]]))
    assert v[0] < 0.005 and v[1] > 1.0


def test_snapshot_is_a_png_of_the_scene(world, tmp_path):
    out = tmp_path / "kitchen.png"
    world.snapshot(out, width=160, height=120)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert int.from_bytes(data[16:20], "big") == 160 and int.from_bytes(data[20:24], "big") == 120
    start = data.index(b"IDAT") + 4
    length = int.from_bytes(data[start - 8 : start - 4], "big")
    raw = np.frombuffer(zlib.decompress(data[start : start + length]), dtype=np.uint8)
    assert raw.std() > 10  # not a blank frame


def test_retrieve_is_planned_bound_and_validated_in_physics(tmp_path):
    from shycobra_cli.binding import plan_task
    from shycobra_cli.resources import data_root
    from shycobra_cli.task import load_task

    task = load_task(
        data_root() / "domains/kitchen/domain.pddl", data_root() / "problems/kitchen/retrieve.pddl"
    )
    plan = plan_task(task, seed=0)
    assert [str(s) for s in plan.symbolic.skeleton.steps] == [
        "(open-drawer drawer2)",
        "(inspect drawer2 pear)",
        "(pick-from-drawer pear drawer2)",
    ]
    assert plan.inference.solved, [f.label for f in plan.inference.violated]
    assert plan.validation.ok, [str(i) for i in plan.validation.issues]
    assert plan.validation.checks == 3
    # the grasp the plan chose closes where the pear believed most likely is
    pick = plan.step_values()[2]
    _, p = pick["?p"]
    assert np.linalg.norm(p[:2] - PEAR_IN_DRAWER[:2]) < 0.03
    plan.world.snapshot(tmp_path / "end.png", 80, 60)
    assert (tmp_path / "end.png").stat().st_size > 100


def test_trajectory_generator_finds_collision_free_paths_into_an_open_drawer(world):
    rng = np.random.default_rng(4)
    world.at_station("cabinet")
    goal, err = world.robot.inverse(np.array([1.27, 0.0, 0.84]), DOWN, rng)
    assert err < 0.004
    n = 6
    q0, q1 = np.tile(HOME, (n, 1)), np.tile(goal, (n, 1))
    gen = REGISTRY.find_generator("traj", "kitchen", "CFreeDrawer")
    assert gen.expensive
    t = gen.function(world, rng, n, GeneratorContext(("drawer2", q0, None, q1), 2))
    assert t.shape == (n, 7 * VIA_POINTS)
    world.refine(True)
    try:
        v = fn("CFreeDrawer")(world, "drawer2", q0, t, q1)
    finally:
        world.refine(False)
    assert np.mean(v <= 0.002) >= 0.5  # planned ones are free; perturbed copies mostly
    assert v.min() == 0.0


def test_trajectories_are_proposed_for_each_row_in_one_batch_and_rrt_only_where_none_connects(
    world, monkeypatch
):
    # each row's own ends get candidates checked together (backing out, straight, bent);
    # RRT-Connect plans only for rows none of them connects, PLANNED at most a call
    from shycobra_cli.worlds.kitchen import generators

    planned = []
    real = generators.plan_path
    monkeypatch.setattr(generators, "plan_path", lambda *a, **k: planned.append(1) or real(*a, **k))
    rng = np.random.default_rng(11)
    world.at_station("cabinet")
    targets = np.array([[1.27, y, 0.84] for y in (-0.04, -0.02, 0.0, 0.02, 0.04, 0.06)])
    goals = np.array([world.robot.inverse(t, DOWN, rng)[0] for t in targets])
    goals = goals[generators.FreeSpace(world, "cabinet", "drawer2").states(goals)]
    n = len(goals)
    assert n >= 4  # postures in the pulled-out drawer that are themselves clear
    q0 = np.tile(HOME, (n, 1))
    gen = REGISTRY.find_generator("traj", "kitchen", "CFreeDrawer")
    t = gen.function(world, rng, n, GeneratorContext(("drawer2", q0, None, goals), 2))
    assert not planned  # a candidate connects every row: no RRT-Connect
    world.refine(True)
    try:
        v = fn("CFreeDrawer")(world, "drawer2", q0, t, goals)
    finally:
        world.refine(False)
    assert (v <= 0.002).all()  # each row's path is its own, not a perturbed copy of another's
    # ends in the cabinet's wall: no candidate connects them, so RRT-Connect is asked, PLANNED
    # rows at most, and every row still gets a trajectory
    planned.clear()
    wall = np.tile(HOME, (n, 1))
    wall[:, 1] += 1.6
    t = gen.function(world, rng, n, GeneratorContext(("drawer2", wall, None, goals), 2))
    assert t.shape == (n, 7 * VIA_POINTS) and np.isfinite(t).all()
    assert 1 <= len(planned) <= generators.PLANNED


def test_grasp_families_put_the_hand_where_their_names_say(world):
    cup, tray = np.array([0.0, 0.0, 0.9, 0.0]), np.array([0.0, 0.0, 0.9, 0.0])
    pos, orn = world.tcp_target("cup", cup, np.array([0.0, 0.05]))  # side, from +x
    approach = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
    np.testing.assert_allclose(pos, [0.0, 0.0, 0.95], atol=1e-9)
    np.testing.assert_allclose(approach, [-1.0, 0.0, 0.0], atol=1e-9)
    pos, orn = world.tcp_target("tray", tray, np.array([0.0, 0.045]))  # top, on its handle
    axes = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
    # over the tray's middle, pointing down, the fingers closing across the handle (its y)
    np.testing.assert_allclose(pos, [0.0, 0.0, 0.945], atol=1e-9)
    np.testing.assert_allclose(axes[:, 2], [0, 0, -1], atol=1e-9)
    np.testing.assert_allclose(np.abs(axes[:, 1]), [0, 1, 0], atol=1e-9)


def test_held_frame_inverts_the_grasp(world):
    world.at_station("sink")
    g = np.array([-np.pi / 2 - 0.3, 0.05])  # the hand comes from the robot's side (-y)
    p = np.array([-0.35, 1.72, 0.9, 0.3])
    q = _grasp_conf(world, "sink", "cup", p, g)
    frame = world.held_frame("cup", q, g)
    np.testing.assert_allclose(frame.position, p[:3], atol=0.004)
    assert abs(np.arctan2(frame.rotation[1, 0], frame.rotation[0, 0]) - p[3]) < 0.05


@pytest.mark.parametrize("turn", [-0.3, 0.0, 0.3])
@pytest.mark.parametrize("loaded", [False, True])
def test_the_tray_is_pinched_by_its_handle_and_lifts_level(turn, loaded):
    # physics: the fingers close on the handle, the hand lifts and the tray (with a pear in
    # its load area) rises level where the grasp says (pinched by its rim it tilted 6 degrees)
    world = KitchenWorld.create()
    tray = world.object_pose("tray") + [0.0, 0.0, 0.0, turn]
    world.place_object("tray", tray)
    shape = world.movable("tray")
    g = np.array([0.0, 0.045])
    world.at_station("stove")
    clear = lambda q: world.penetration_at(q) < 0.002  # noqa: E731
    q, err = world.robot.inverse(
        *world.tcp_target("tray", tray, g), np.random.default_rng(1), accept=clear
    )
    assert err < 0.004
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), np.random.default_rng(0), q, "stove")
    if loaded:
        x, y, _ = shape.load_disc()
        on = carried_pose(np.array([[x, y, shape.load_height, 0.0]]), np.zeros((1, 4)), tray[None])
        world.place_object("pear", on[0])
        executor.riders["tray"] = [("pear", world.frame_on("tray", "pear"))]
    executor.restore(save=True)
    outcome = executor._grasp("tray")
    assert outcome.ok, outcome.detail
    held, in_hand = executor.held
    nominal = world.grasp_frame("tray", g).inverse()
    assert held == "tray"
    assert np.linalg.norm(in_hand.position - nominal.position) < 0.002
    turned = in_hand.rotation[:, 0] @ nominal.rotation[:, 0]
    assert turned > np.cos(0.015)  # the pads turned it < 15 mrad (1.4 mm at its load)
    # level in the hand: its axis where the grasp puts it, within half a degree
    assert in_hand.rotation[:, 2] @ nominal.rotation[:, 2] > np.cos(np.radians(0.5))
    lifted = world.object_pose("tray")
    assert lifted[2] - tray[2] > 0.028  # rose (nearly) the hand's 3 cm
    # the handle is what is pinched: every finger contact is on it
    contacts = pb.getContactPoints(
        world.robot.body, world.bodies.movables["tray"], physicsClientId=world.client
    )
    assert contacts
    frame = world.object_frame("tray")
    across = (np.array([c[5] for c in contacts]) - frame.position) @ frame.rotation
    assert np.all(np.abs(across[:, 1]) < shape.handle[1] / 2 + 0.001)
    if loaded:  # the pear came up with it and its place on the tray is what physics says
        ((rider, on_tray),) = executor.riders["tray"]
        assert rider == "pear" and world.object_pose("pear")[2] - tray[2] > 0.028
        np.testing.assert_allclose(on_tray.position, world.frame_on("tray", "pear").position)


def test_a_grip_too_weak_to_lift_the_object_is_a_grasp_miss():
    # both fingers touch the pear, but at 0.3 N a finger it slips out when the hand lifts
    scene = default_scene()
    weak = dataclasses.replace(scene.movables["pear"], grip_force=0.3)
    world = KitchenWorld.create(
        dataclasses.replace(scene, movables={**scene.movables, "pear": weak}),
        poses={"pear": (0.42, -1.72, 0.9, 0.0)},
    )
    q = _grasp_conf(world, "stove", "pear", world.object_pose("pear"), np.array([0.0, 0.06]))
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), np.random.default_rng(0), q, "stove")
    executor.restore(save=True)
    outcome = executor._grasp("pear")
    assert not outcome.ok and outcome.expected and executor.held is None
    assert "pear" in outcome.detail and "rose" in outcome.detail
    # it fell back and came to rest on the counter, where the robot then sees it
    assert abs(world.object_pose("pear")[2] - 0.9) < 0.002
    assert [o.obj for o in outcome.observations] == ["pear"]
    strong = KitchenWorld.create(poses={"pear": (0.42, -1.72, 0.9, 0.0)})
    executor = KitchenExecutor(strong, NoiseModel(0.0, 0.0), np.random.default_rng(0), q, "stove")
    executor.restore(save=True)
    assert executor._grasp("pear").ok


def test_ontray_and_moved(world):
    pt = np.array([[-0.2, -1.9, 0.9, 0.0]])
    on = pt + [-0.09, 0.0, world.movable("tray").load_height, 0.0]  # the back of the tray
    assert fn("OnTray")(world, "pear", on, "tray", pt)[0] <= 0.002  # inside: accepted
    assert fn("OnTray")(world, "pear", on + [-0.2, 0, 0, 0], "tray", pt)[0] > 0.1  # off it
    # by the handle, where the hand holds it, is no place for a load; turned, the back is
    assert fn("OnTray")(world, "pear", on + [0.09, 0, 0, 0], "tray", pt)[0] > 0.05
    turned = pt + [0, 0, 0, np.pi / 2]
    assert fn("OnTray")(world, "pear", on + [0.09, -0.09, 0, 0], "tray", turned)[0] <= 0.002
    pt2 = np.array([[-1.9, 0.0, 0.75, np.pi / 2]])  # moved and turned a quarter
    # 9 cm back along the tray's x before the turn is 9 cm along world -y after it
    expected = np.array([[-1.9, -0.09, 0.75 + world.movable("tray").load_height, np.pi / 2]])
    v = fn("Moved")(
        world,
        np.vstack([expected, expected + [0.05, 0, 0, 0]]),
        np.vstack([on] * 2),
        np.vstack([pt] * 2),
        np.vstack([pt2] * 2),
    )
    assert v[0] < 1e-9 and v[1] > 0.04


def test_a_load_seen_where_its_carrier_took_it_is_believed_at_its_loading_pose(world):
    # (at pear p) names where the pear stood when it was loaded (Moved carries it to where
    # the tray is now): a perception of the pear on the moved tray is carried back to p
    pc, pc2 = np.array([-0.15, -1.81, 0.9, np.pi / 2]), np.array([-1.8, 0.02, 0.75, 3.0])
    p = np.array([-0.15, -1.87, 0.908, 0.4])
    seen = carried_pose(p[None], pc[None], pc2[None])[0]
    means = {"pc": pc, "pc2": pc2}
    loaded = {Atom("loaded", ("pear", "tray", "pc")), Atom("at", ("pear", "p"))}
    moved = loaded | {Atom("at", ("tray", "pc2"))}
    np.testing.assert_allclose(world.perceived_as("pear", seen, moved, means.get), p, atol=1e-12)
    still = loaded | {Atom("at", ("tray", "pc"))}  # the tray has not moved: as seen
    np.testing.assert_allclose(world.perceived_as("pear", p, still, means.get), p)
    np.testing.assert_allclose(world.perceived_as("cup", seen, moved, means.get), seen)
    # and back: where poses named by (at pear p) put the pear now, row by row
    rows = np.stack([p, p + [0.01, -0.02, 0.0, 0.1]])
    now = world.located_as("pear", rows, moved, means.get)
    np.testing.assert_allclose(now[0], seen, atol=1e-12)
    for row, there in zip(rows, now):
        np.testing.assert_allclose(world.perceived_as("pear", there, moved, means.get), row)
    np.testing.assert_allclose(world.located_as("pear", rows, still, means.get), rows)


def test_what_a_pick_felt_of_a_carried_load_weighs_its_belief_where_the_load_is_now(world):
    # the belief of a load on a moved tray is of its loading pose; a stopped pick feels the
    # pear where it is on the tray. Weighed as if the loading pose were where it is, no
    # particle explained it and the belief stayed as it was: nine stopped picks from the
    # tray in a row (serve-meal, δp 8 mm ×3, bench --seed 6363 problem 1, SS-Replan*)
    from shycobra_cli.execution.belief import Belief, ParticleSet
    from shycobra_cli.execution.noise import NoiseModel
    from shycobra_cli.execution.observing import observe
    from shycobra_cli.execution.outcome import ContactObservation, StepOutcome
    from shycobra_cli.execution.state import BelievedState

    pc, pc2 = np.array([-0.15, -1.81, 0.9, np.pi / 2]), np.array([-1.8, 0.02, 0.75, 3.0])
    p = np.array([-0.15, -1.87, 0.908, 0.4])
    rng = np.random.default_rng(3)
    loading = p + np.c_[rng.normal(0.0, 0.006, (200, 2)), np.zeros((200, 2))]
    now = carried_pose(p[None], pc[None], pc2[None])[0]

    def likelihood(poses):  # a finger felt the pear on the tray 6 mm from its middle, +x
        return (np.linalg.norm(poses[:, :2] - now[:2] - [0.006, 0.0], axis=1) < 0.004) * 1.0

    belief = Belief(
        [],
        {
            "p": ParticleSet(loading, np.full(200, 1 / 200)),
            "pc": ParticleSet(pc[None], np.ones(1)),
            "pc2": ParticleSet(pc2[None], np.ones(1)),
        },
    )
    facts = {Atom("loaded", ("pear", "tray", "pc")), Atom("at", ("pear", "p"))}
    state = BelievedState(facts | {Atom("at", ("tray", "pc2"))}, {})
    felt = StepOutcome(False, observations=[ContactObservation("pear", likelihood)])
    observe(felt, state, belief, NoiseModel(), world, rng, {})
    particles = belief.continuous["p"]
    kept = particles.weights > 0
    assert 0 < kept.sum() < 100  # weighed: only particles where the finger felt the pear
    where = world.located_as(
        "pear", particles.values[kept], state.facts, lambda n: belief.continuous[n].mean
    )
    assert np.all(np.linalg.norm(where[:, :2] - now[:2] - [0.006, 0.0], axis=1) < 0.004)


@pytest.mark.parametrize("name,station", [("Fill", "sink"), ("Pour", "stove")])
def test_fill_and_pour_accept_their_generated_configurations_and_reject_home(world, name, station):
    rng = np.random.default_rng(0)
    g = np.tile([np.pi / 2, 0.05], (12, 1))
    gen = REGISTRY.find_generator("conf", "kitchen", name, 3)
    q = gen.function(world, rng, 12, GeneratorContext((station, "cup", g, None), 3))
    v = fn(name)(world, station, "cup", g, q)
    assert np.min(v) < 0.005  # at least one reachable: the constraint holds there
    home = fn(name)(world, station, "cup", g[:1], HOME[None])
    assert home[0] > 0.05


def test_serve_meal_bound_by_sampling_replays_in_physics():
    # the longest task (cup filled and poured, tray carried with the pear on it, served onto a
    # plate) bound by the sequential sampler that also warm-starts PMPNBP: every factor within
    # tolerance and the physics replay (the pear riding the tray included) agrees. Through the
    # CLI, in its own process: OMPL's stream is per process (docs/kitchen.md)
    import json
    import subprocess
    import sys

    from shycobra_cli.resources import data_root

    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "shycobra_cli",
            "plan",
            str(data_root() / "domains/kitchen/domain.pddl"),
            str(data_root() / "problems/kitchen/serve-meal.pddl"),
            "--algorithm",
            "ss-replan",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["status"] == "solved" and not out["violated"]
    assert out["validation"]["ok"] and out["validation"]["checks"] >= 30
    actions = [s["action"] for s in out["steps"]]
    assert {"fill", "pour", "put-on-tray", "pick-from-tray", "serve"} <= set(actions)
    serve = out["steps"][actions.index("serve")]
    plate = PLATES[serve["args"][1]]
    assert np.linalg.norm(np.array(serve["bindings"]["p"][:2]) - plate) < 0.05  # on its plate


def test_a_let_go_object_is_found_where_it_rests(world):
    # after a missed placement the world names where the object stands, so a plan can pick
    # it from there: on the free end of the stove counter, in the saucepan, or nowhere
    pan = world.scene.containers["saucepan"]
    assert resting_facts(world, "pear", np.array([0.44, -1.9, 0.9, 0.0])) == (
        Atom("on", ("pear", "stove-top")),
    )
    in_pan = np.array([pan.floor[0], pan.floor[1], pan.floor[2], 0.0])
    assert resting_facts(world, "pear", in_pan) == (Atom("in-saucepan", ("pear",)),)
    assert resting_facts(world, "pear", np.array([0.44, -1.9, 1.2, 0.0])) == ()  # in the air
    assert not world.stands_in("pear", "tray")  # the pear is in its drawer


def test_a_motion_plan_depends_on_its_generator_not_on_the_plans_before_it():
    # OMPL's generators are made from a process-wide seed generator: seeded once per
    # process, a path depended on what the process had planned before (tests passed or
    # failed with their order)
    from shycobra_cli.worlds.kitchen.motion import plan_path

    lower, upper = -3 * np.ones(7), 3 * np.ones(7)

    def valid(q):  # a wall across the first two joints: the straight line is blocked
        return ~np.all(np.abs(np.atleast_2d(q)[:, :2]) < 1.0, axis=1)

    q0, q1 = np.r_[-2.0, np.zeros(6)], np.r_[2.0, np.zeros(6)]
    first = plan_path(q0, q1, lower, upper, valid, np.random.default_rng(5))
    plan_path(q1, q0, lower, upper, valid, np.random.default_rng(6))  # another plan between
    again = plan_path(q0, q1, lower, upper, valid, np.random.default_rng(5))
    other = plan_path(q0, q1, lower, upper, valid, np.random.default_rng(7))
    assert first is not None and len(first) > 2 and valid(first).all()
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)

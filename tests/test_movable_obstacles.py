"""Movable objects are obstacles of the arm's motions: in the batched model (the obstacle
kernel, the Clear constraints) and in the physics replay (validation), the object a pick
closes on excepted in its last approach; a carried tray holds its load's envelope."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.plugins import REGISTRY
from shycobra_cli.worlds.kitchen.validation import COLLISION_TOLERANCE, _fine_path_depths
from shycobra_cli.worlds.kitchen.world import KitchenWorld
from shycobra_cli.worlds.via_points import dense_path

STATION = "stove"
CUP_AWAY = np.array([-0.35, 1.72, 0.9, -1.5708])  # the cup's place by the sink: far away


@pytest.fixture(scope="module")
def world():
    return KitchenWorld.create()


def _clear_motion(world, rng, n=40):
    """Straight joint-space motions at the stove clear of the kitchen, each as (q0, q1)."""
    q = rng.uniform(world.arm.lower, world.arm.upper, (20 * n, 2, 7))
    paths = dense_path(q[:, 0], np.zeros((len(q), 14)), q[:, 1], per_segment=12)
    clear = world.arm.penetration(paths, STATION) == 0.0
    return q[clear][:n]


def _pose_at_middle(world, q0, q1, obj: str) -> np.ndarray:
    """The object's poses (N, 4) with its middle where each motion's hand is half-way."""
    middle = dense_path(q0, np.zeros((len(q0), 14)), q1, per_segment=12)[:, 18]
    hand = world.arm.tcp(middle, STATION)[0]
    height = world.movable(obj).height
    return np.column_stack([hand - np.array([0.0, 0.0, height / 2]), np.zeros(len(hand))])


def test_the_obstacle_model_finds_what_pybullet_finds_of_a_movable(world):
    rng = np.random.default_rng(0)
    world.at_station(STATION)
    found, checked = 0, 0
    for obj, pose in [("cup", (0.05, -1.75, 0.9, 0.3)), ("tray", (-0.15, -1.81, 0.9, 1.57))]:
        with world.keeping_pose(obj):
            world.place_object(obj, pose)
            q = rng.uniform(world.arm.lower, world.arm.upper, (30000, 7))
            near = np.linalg.norm(world.arm.tcp(q, STATION)[0] - np.asarray(pose[:3]), axis=1)
            q = q[near < 0.3][:600]
            q = q[world.arm.penetration(q, STATION) == 0.0]  # the kitchen alone: clear
            model = world.arm.obstacle_penetration(q, STATION, obj, np.asarray(pose, float))
            physics = np.array([world.penetration_at(qi, None, (obj,)) for qi in q])
        # conservative: nothing PyBullet finds deeper than the replay accepts is clear here
        assert not np.any((physics > COLLISION_TOLERANCE) & (model <= 0.002)), obj
        found += int(np.sum(physics > COLLISION_TOLERANCE))
        checked += len(q)
    assert checked > 100 and found > 0  # the states came near enough to touch


def test_clear_refuses_a_motion_through_a_resting_cup_and_not_one_past_it(world):
    motions = _clear_motion(world, np.random.default_rng(1))
    q0, q1 = motions[:, 0], motions[:, 1]
    t = np.zeros((len(q0), 14))
    clear = REGISTRY.find_constraint("Clear", "kitchen")
    middle = _pose_at_middle(world, q0, q1, "cup")
    before = world.refine(True)  # as a binding is decoded and reported: the fine path
    try:
        through = clear.function(world, STATION, "cup", middle, q0, t, q1)
        away = clear.function(world, STATION, "cup", np.tile(CUP_AWAY, (len(q0), 1)), q0, t, q1)
    finally:
        world.refine(before)
    assert np.all(through > clear.tolerance)
    assert np.all(away == 0.0)


def test_a_held_object_is_checked_against_a_resting_one(world):
    motions = _clear_motion(world, np.random.default_rng(2), n=20)
    q0, q1 = motions[:, 0], motions[:, 1]
    t = np.zeros((len(q0), 14))
    g = np.tile([0.0, 0.065], (len(q0), 1))  # the pear held from the top
    pose = _pose_at_middle(world, q0, q1, "cup")
    pose[:, 2] -= 0.10  # the cup under the hand: the held pear reaches it, the arm not
    spec = REGISTRY.find_constraint("ClearH", "kitchen")
    before = world.refine(True)
    try:
        holding = spec.function(world, STATION, "pear", g, "cup", pose, q0, t, q1)
        empty = REGISTRY.find_constraint("Clear", "kitchen").function(
            world, STATION, "cup", pose, q0, t, q1
        )
    finally:
        world.refine(before)
    assert np.mean(holding > spec.tolerance) > np.mean(empty > spec.tolerance)


def test_the_replay_counts_a_resting_object_and_lets_the_picked_one_be_in_its_approach(world):
    motions = _clear_motion(world, np.random.default_rng(3), n=5)
    world.at_station(STATION)
    world.set_open_drawer(None)
    for q0, q1 in motions:
        t = np.zeros(14)
        pose = _pose_at_middle(world, q0[None], q1[None], "cup")[0]
        with world.keeping_pose("cup"):
            world.place_object("cup", pose)
            _, depths, _ = _fine_path_depths(world, q0, t, q1, None, [], STATION)
            assert depths.max() > COLLISION_TOLERANCE  # the arm swept through the cup
            # the cup where the motion ends, a finger in it, picked: the last APPROACH m is
            # the pick's
            end, hand = world.arm.tcp(q1[None], STATION)
            side = end[0] + 0.03 * hand[0][:, 1]  # along the fingers' closing axis
            world.place_object("cup", np.r_[side - [0.0, 0.0, 0.05], 0.0])
            _, whole, _ = _fine_path_depths(world, q0, t, q1, None, [], STATION)
            _, picking, cut = _fine_path_depths(world, q0, t, q1, None, [], STATION, "cup")
        assert whole[-1] > COLLISION_TOLERANCE and picking[-1] == 0.0
        assert cut < len(whole) - 1
        assert np.array_equal(picking[:cut], whole[:cut])


def test_a_carried_tray_holds_its_loads_envelope(world):
    tray = world.movable("tray")
    x, y, radius = tray.load_disc()
    points = world.arm.held_points("tray", np.zeros((1, 2))).points
    inside = np.hypot(points[:, 0] - x, points[:, 1] - y) <= radius + 1e-9
    above = points[:, 2] > tray.floor + 0.05
    tallest = max(world.movable(o).height for o in ("pear", "cup"))
    assert np.any(inside & above)
    assert points[inside, 2].max() == pytest.approx(tray.floor + tallest)


def _tilted_pear_over_the_saucepan_wall(world, rng, n):
    """Configurations at the stove holding the pear (grasp (0, 0.065)) tilted over the
    saucepan's left wall (8 mm thick, its top 0.995 m up), its bottom edge about the top."""
    from shycobra_cli.worlds.kitchen.geometry import Frame

    g = np.array([0.0, 0.065])
    grasp = world.grasp_frame("pear", g)
    targets_p, targets_r = [], []
    for _ in range(n):
        tilt = rng.uniform(-0.25, 0.25)
        c, s = np.cos(tilt), np.sin(tilt)
        rotation = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        bottom = np.array([0.036 + rng.uniform(-0.04, 0.04), -1.85 + rng.uniform(-0.05, 0.05),
                           0.995 + rng.uniform(-0.004, 0.012)])  # fmt: skip
        hand = Frame(bottom, rotation) * grasp
        targets_p.append(hand.position)
        targets_r.append(hand.rotation)
    q, error = world.arm.inverse(np.array(targets_p), np.array(targets_r), STATION, rng)
    return q[error < 0.002], g


def test_a_held_pears_edge_over_a_thin_wall_is_no_shallower_in_the_model(world):
    # the points of the pear read a wall 8 mm thick at most 4 mm deep (half its thickness):
    # the pear's bottom edge over the saucepan's wall, 3.5 mm in the points, was 8.3 mm in
    # PyBullet (serve-meal seed 0); the model corrects a box its points reach up to its
    # projections' overlap
    q, g = _tilted_pear_over_the_saucepan_wall(world, np.random.default_rng(4), 300)
    world.at_station(STATION)
    world.set_open_drawer(None)
    grasps = np.tile(g, (len(q), 1))
    model = world.arm.penetration(q, STATION, None, ("pear", grasps))
    with world.keeping_pose("pear"):
        physics = np.array([world.penetration_at(qi, ("pear", g)) for qi in q])
    accepted = REGISTRY.find_constraint("CFreeH", "kitchen").tolerance
    assert np.sum(physics > COLLISION_TOLERANCE) >= 10  # the states reach into the wall
    assert not np.any((physics > COLLISION_TOLERANCE) & (model <= accepted))
    # resting on the wall's top face (no tilt, a face on a face) it stays as deep as it is
    assert np.mean(model[physics <= 0.0] <= accepted) > 0.5


def test_the_movables_no_problem_moves_are_obstacles_of_every_motion():
    from shycobra_cli.binding import make_world
    from shycobra_cli.resources import domain_file, problem_file
    from shycobra_cli.task import load_task

    serve = make_world(load_task(domain_file("kitchen"), problem_file("kitchen", "serve-meal")))
    cook = make_world(load_task(domain_file("kitchen"), problem_file("kitchen", "cook")))
    assert set(serve.resting) == {"plate1", "plate2"}  # the pear, cup and tray have poses
    assert "tray" in cook.resting and "cup" not in cook.resting  # cook never moves the tray
    # a motion whose hand passes through plate1, at the dining table: CFree refuses it
    rng = np.random.default_rng(5)
    q = rng.uniform(serve.arm.lower, serve.arm.upper, (4000, 2, 7))
    t = np.zeros((len(q), 14))
    paths = dense_path(q[:, 0], t, q[:, 1], per_segment=12)
    plate = serve.resting["plate1"]
    hand = serve.arm.tcp(paths.reshape(-1, 7), "dining")[0].reshape(len(q), -1, 3)
    near = np.linalg.norm(hand - plate[:3], axis=2).min(axis=1) < 0.03  # within the plate
    assert near.sum() >= 3
    without = dict(serve.resting)
    cfree = REGISTRY.find_constraint("CFree", "kitchen").function
    serve.refine(True)
    with_plates = cfree(serve, "dining", q[near, 0], t[near], q[near, 1])
    serve.resting = {}
    bare = cfree(serve, "dining", q[near, 0], t[near], q[near, 1])
    serve.resting = without
    assert np.all(with_plates >= bare) and np.any(with_plates > bare + 0.002)

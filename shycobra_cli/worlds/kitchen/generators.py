"""Generators of the kitchen world (paper §IV-F): grasps per object, IK per (pose, grasp),
handle and button configurations, placements in containers and on surfaces, trajectories."""

from __future__ import annotations

import numpy as np

from ...plugins import GeneratorContext, generator
from ..via_points import dense_path, straight_line
from .constraints import FINGER_CLEARANCE, POUR_MARGIN
from .geometry import (
    Frame,
    axis_angle_matrix,
    carried_pose,
    container_floor,
    in_frame_of,
    surface_top,
    yaw_matrix,
)
from .motion import offsets_from_path, plan_path
from .robot import HOME
from .world import VIA_POINTS, KitchenWorld

# m ahead of the base (along the station's facing) that a side grasp reaches without folding
# the elbow into the base (measured: benchmarks/kitchen_primitives.py --reach)
SIDE_REACH = 0.47
ARM_CLEARANCE = 0.002
# pose error (m + 0.05 m/rad) a cached IK solution to a fixed target may have: Handle sums two
# of them against its tolerance of 5 mm
HANDLE_IK_TOLERANCE = 0.0024  # m of penetration an IK solution may have and still be preferred


@generator("conf", world="kitchen")
def near_home(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Postures around the folded home posture."""
    return np.clip(HOME + 0.3 * rng.standard_normal((n, 7)), world.robot.lower, world.robot.upper)


def _clear(world: KitchenWorld):
    """The test IK solutions should pass: the arm clear of the kitchen as it is set now."""
    return lambda q: world.penetration_at(q) < ARM_CLEARANCE


def _ik_rows(world: KitchenWorld, rng, targets) -> np.ndarray:
    """One IK solution per target, preferring ones where the arm is clear of the kitchen
    (the station's fixtures, as set now): PyBullet's IK from the home posture always lands
    on the same solution, which may fold the arm into its base."""
    clear = _clear(world)
    return np.array(
        [world.robot.inverse(pos, orn, rng, restarts=4, accept=clear)[0] for pos, orn in targets]
    )


def _ik_fixed(
    world: KitchenWorld,
    rng,
    key,
    target,
    n: int,
    drawer=None,
    distinct: int = 6,
    starts: np.ndarray | None = None,
) -> np.ndarray:
    """n configurations reaching one fixed target: up to ``distinct`` different IK solutions
    clear of the kitchen (from ``starts`` if given, then the home posture and random rest
    postures), computed once per world and target, drawn with replacement, the first found
    half the time. Clear means with the cabinet as ``drawer`` says
    (``KitchenWorld.set_open_drawer``), whatever state the last check left it in. When none is
    found the best IK is returned and *not* cached: the next call searches again (a cached
    miss made every later plan of the run miss the handle the same way)."""
    if key not in world.ik_cache:
        robot, found, clear = world.robot, [], _clear(world)
        rests = [] if starts is None else list(starts)
        with world.drawers(drawer):
            for attempt in range(len(rests) + 5 * distinct):
                if attempt < len(rests):
                    near = rests[attempt]
                else:
                    first = attempt == len(rests)
                    near = None if first else rng.uniform(robot.lower, robot.upper)
                q, err = robot.inverse(*target, rng, near=near, accept=clear)
                new = all(np.max(np.abs(q - other)) > 0.1 for other in found)
                if err < HANDLE_IK_TOLERANCE and new:
                    found.append(q)
                if len(found) == distinct:
                    break
            if not found:
                return np.repeat(_ik_rows(world, rng, [target]), n, axis=0)
            world.ik_cache[key] = np.array(found)
    solutions = world.ik_cache[key]
    # the first solution found (from the home posture, where that converges) half the time,
    # the others (elbow or wrist turned) for when its approach is blocked
    weights = np.full(len(solutions), 0.5 / max(1, len(solutions) - 1))
    weights[0] = 0.5 if len(solutions) > 1 else 1.0
    return solutions[rng.choice(len(solutions), size=n, p=weights)]


@generator("conf", world="kitchen", via="Kin")
def ik_for_grasp(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to hold the object at each (pose, grasp) sample."""
    station, obj, _, p, g = ctx.args
    world.at_station(station)
    return _ik_rows(world, rng, [world.tcp_target(obj, p[i], g[i]) for i in range(n)])


@generator("conf", world="kitchen", via="Handle", uses=(0,))
def ik_for_handle(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to the drawer's handle, closed or pulled out."""
    drawer = ctx.args[0]
    world.at_station("cabinet")
    closed, pulled = world.handle_targets(drawer)
    grip = _ik_fixed(world, rng, ("handle", drawer, 0), closed, n)
    if ctx.target == 1:
        return grip
    # pulled out: IK from the closed grips, followed along the pull (the branch the arm
    # is on while it pulls; from the home posture or random ones IK rarely finds it)
    if ("handle", drawer, 1) not in world.ik_cache:
        starts = [
            _follow(world, rng, q, closed, pulled)
            for q in world.ik_cache.get(("handle", drawer, 0), grip[:1])
        ]
    else:
        starts = None
    return _ik_fixed(world, rng, ("handle", drawer, 1), pulled, n, drawer, starts=starts)


PULL_STEPS = 4  # IK waypoints along a drawer's pull


def _follow(world: KitchenWorld, rng, q: np.ndarray, start, end) -> np.ndarray:
    """IK for the hand moved from pose ``start`` to ``end`` (same orientation) in
    PULL_STEPS steps, each from the last solution: a configuration on q's branch near end."""
    (a, orn), (b, _) = start, end
    for k in range(1, PULL_STEPS + 1):
        q, _ = world.robot.inverse(a + (b - a) * k / PULL_STEPS, orn, rng, restarts=1, near=q)
    return q


@generator("conf", world="kitchen", via="Press")
def ik_for_button(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to the top of the button."""
    station, button, _ = ctx.args
    world.at_station(station)
    return _ik_fixed(world, rng, ("button", station, button), world.button_target(button), n)


@generator("grasp", world="kitchen")
def any_grasp(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Top grasps: yaw uniform, height 5 cm."""
    return np.stack([rng.uniform(-np.pi, np.pi, n), np.full(n, 0.05)], axis=-1)


@generator("grasp", world="kitchen", via="GraspH")
def top_grasp(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Grasps of this object: direction uniform within its spread, height uniform in its
    graspable band."""
    m = world.movable(ctx.args[0])
    lo, hi = m.grasp_band
    return np.stack([rng.uniform(-m.spread, m.spread, n), rng.uniform(lo, hi, n)], axis=-1)


def _uniform_on(world, rng, n, obj, low, high, z, clearance: float = 0.0) -> np.ndarray:
    """Poses (x, y, z, yaw) with the footprint inside [low, high], any yaw."""
    r = world.movable(obj).radius + clearance
    lo, hi = low + r, np.maximum(high - r, low + r)
    xy = rng.uniform(lo, hi, size=(n, 2))
    return np.concatenate([xy, np.full((n, 1), z), rng.uniform(-np.pi, np.pi, (n, 1))], axis=1)


@generator("pose", world="kitchen", via="InBasin")
def basin_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the basin's floor."""
    floor = container_floor(world.scene.containers["basin"])
    return _uniform_on(world, rng, n, ctx.args[0], *floor, FINGER_CLEARANCE)


@generator("pose", world="kitchen", via="InSaucepan")
def saucepan_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the saucepan's floor."""
    floor = container_floor(world.scene.containers["saucepan"])
    return _uniform_on(world, rng, n, ctx.args[0], *floor, FINGER_CLEARANCE)


@generator("pose", world="kitchen", via="Stable")
def surface_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the named surface; an object held by its front is put down with the
    front (give or take 0.5 rad) towards the station nearest the surface, where the robot
    will stand to pick it up again."""
    obj, _, surface = ctx.args
    block, m = world.scene.surfaces[surface], world.movable(obj)
    low, high, z = surface_top(block)
    p = _uniform_on(world, rng, n, obj, low, high, z)
    if m.spread < np.pi:
        station = world.nearest_station(block.center)
        p[:, 3] = station.yaw + np.pi + rng.uniform(-0.5, 0.5, n)
        if m.grasp == "side":  # a horizontal hand reaches SIDE_REACH ahead, no further
            facing = np.array([np.cos(station.yaw), np.sin(station.yaw)])
            ahead = (p[:, :2] - [station.x, station.y]) @ facing
            p[:, :2] -= np.maximum(ahead - SIDE_REACH, 0.0)[:, None] * facing
            p[:, :2] = np.clip(p[:, :2], low + m.radius, high - m.radius)
    return p


@generator("pose", world="kitchen", via="OnTray", position=1)
def tray_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements in the tray's load area at each of its pose samples."""
    obj, _, tray, pt = ctx.args
    t = world.movable(tray)
    x, y, radius = t.load_disc()
    r = (radius - world.movable(obj).radius) * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(-np.pi, np.pi, n)
    at = in_frame_of(pt, np.stack([x + r * np.cos(a), y + r * np.sin(a)], axis=-1))
    return np.column_stack([at, pt[:, 2] + t.load_height, rng.uniform(-np.pi, np.pi, n)])


@generator("pose", world="kitchen", via="Moved", position=0)
def tray_moved_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Where the object on the tray went with it (exact)."""
    _, p, pt, pt2 = ctx.args
    return carried_pose(p, pt, pt2)


def _held_targets(world: KitchenWorld, obj: str, g, frames) -> list:
    """Hand targets (position, quaternion) holding the object with grasps g at object frames
    (position, rotation)."""
    return [
        (Frame(pos, rot) * world.grasp_frame(obj, g[i])).position_and_quaternion()
        for i, (pos, rot) in enumerate(frames)
    ]


def _facing_yaw(world: KitchenWorld, rng, station: str, obj: str, g) -> np.ndarray:
    """Object yaws that put a side or edge grasp's hand in front of the base (the hand comes
    from direction g[0] about the object's axis, so it faces the station's way when the
    object's yaw is the station's yaw + pi - g[0]), give or take 0.6 rad."""
    facing = world.scene.stations[station].yaw
    if world.movable(obj).grasp == "top":
        return rng.uniform(-np.pi, np.pi, len(g))
    return facing + np.pi - g[:, 0] + rng.uniform(-0.6, 0.6, len(g))


@generator("conf", world="kitchen", via="Fill")
def ik_under_tap(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK holding the object upright with its mouth 3-7 cm under the spout."""
    station, obj, g, _ = ctx.args
    world.at_station(station)
    spout = np.array(world.scene.spout)
    height = world.movable(obj).height
    frames = [
        (spout - [0, 0, gap + height], yaw_matrix(yaw))
        for gap, yaw in zip(rng.uniform(0.03, 0.07, n), _facing_yaw(world, rng, station, obj, g))
    ]
    return _ik_rows(world, rng, _held_targets(world, obj, g, frames))


@generator("conf", world="kitchen", via="Pour")
def ik_pouring(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK holding the object tipped 1.7-2.1 rad about the hand's approach axis, its mouth
    over the saucepan, 5-10 cm above the rim."""
    station, obj, g, _ = ctx.args
    world.at_station(station)
    pan = world.scene.containers["saucepan"]
    low, high, floor = container_floor(pan)
    height = world.movable(obj).height
    yaws = _facing_yaw(world, rng, station, obj, g)
    frames = []
    for i in range(n):
        upright = yaw_matrix(yaws[i])
        approach = upright @ world.grasp_frame(obj, g[i]).rotation[:, 2]
        turn = rng.choice([-1.0, 1.0]) * rng.uniform(1.7, 2.1)
        rotation = axis_angle_matrix(approach, turn) @ upright
        mouth = np.r_[
            rng.uniform(low + POUR_MARGIN, high - POUR_MARGIN),
            floor + pan.inner[2] + rng.uniform(0.05, 0.10),
        ]
        frames.append((mouth - rotation[:, 2] * height, rotation))
    return _ik_rows(world, rng, _held_targets(world, obj, g, frames))


@generator("traj", world="kitchen")
def any_traj(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Via-point offsets from the straight joint-space line: half straight, half bent by
    N(0, 0.3²) rad."""
    size = rng.choice([0.0, 0.3], size=(n, 1))
    return size * rng.standard_normal((n, 7 * VIA_POINTS))


PLANNED = 2  # RRT-Connect paths per generator call; the other samples perturb them


RETREAT = 0.08  # m the hand backs off along its approach axis before and after a motion


def _retreat_approach(world: KitchenWorld, rng, q0, q1, valid) -> np.ndarray | None:
    """Via points that back the hand out of q0 and into q1 along its approach axis (the way a
    hand leaves a handle or a drawer), if that path is collision-free."""
    out = world.robot.backed_off(q0, RETREAT, rng)
    into = world.robot.backed_off(q1, RETREAT, rng)
    if out is None or into is None:
        return None
    offsets = (np.stack([out, into]) - straight_line(q0, q1, VIA_POINTS)).reshape(-1)
    states = dense_path(q0[None], offsets[None], q1[None], per_segment=8)[0]
    return offsets if all(valid(q) for q in states) else None


def _planned(world: KitchenWorld, rng, n: int, q0s, q1s, valid) -> np.ndarray:
    """Collision-free trajectories: backing out of q0 and into q1 along the hand's approach
    axis where that is free, else straight where the straight line is free, else from
    RRT-Connect; planned for a few (q0, q1) rows, the rest perturbed copies (offsets transfer
    between nearby end configurations)."""
    dim = 7 * VIA_POINTS
    plans = []
    for k in rng.choice(n, size=min(n, PLANNED), replace=False):
        guided = _retreat_approach(world, rng, q0s[k], q1s[k], valid)
        if guided is not None:
            plans.append(guided)
            continue
        states = plan_path(q0s[k], q1s[k], world.robot.lower, world.robot.upper, valid, rng)
        if states is not None:
            offsets = offsets_from_path(q0s[k], q1s[k], states, VIA_POINTS)
            fine = dense_path(q0s[k][None], offsets[None], q1s[k][None], per_segment=12)[0]
            if all(valid(q) for q in fine):  # the via-point encoding may cut a corner
                plans.append(offsets)
    if not plans:
        return any_traj(world, rng, n, GeneratorContext())
    base = np.array(plans)[rng.integers(0, len(plans), n)]
    return base + rng.choice([0.0, 0.05], size=(n, 1)) * rng.standard_normal((n, dim))


def _state_checker(world: KitchenWorld, station: str, drawer, held=None):
    def valid(q) -> bool:
        world.at_station(station)
        world.set_open_drawer(drawer)
        return world.penetration_at(q, held) < 0.002

    return valid


@generator("traj", world="kitchen", via="CFree", expensive=True)
def free_traj(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Collision-free arm trajectories at the station (drawers closed)."""
    station, q0, _, q1 = ctx.args
    return _planned(world, rng, n, q0, q1, _state_checker(world, station, None))


@generator("traj", world="kitchen", via="CFreeDrawer", expensive=True)
def free_drawer_traj(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Collision-free arm trajectories at the cabinet with this drawer pulled out."""
    drawer, q0, _, q1 = ctx.args
    return _planned(world, rng, n, q0, q1, _state_checker(world, "cabinet", drawer))


@generator("traj", world="kitchen", via="CFreeH", expensive=True)
def free_holding_traj(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Collision-free trajectories carrying the object with the grasp of the first row."""
    station, obj, g, q0, _, q1 = ctx.args
    drawer = "*" if station == "cabinet" else None
    with world.keeping_pose(obj):
        return _planned(world, rng, n, q0, q1, _state_checker(world, station, drawer, (obj, g[0])))

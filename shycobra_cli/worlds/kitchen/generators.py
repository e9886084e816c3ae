"""Generators of the kitchen world (paper §IV-F): grasps per object, IK per (pose, grasp),
handle and button configurations, placements in containers and on surfaces, trajectories."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ...plugins import GeneratorContext, generator
from ..robots.collision import Held
from ..robots.ik import nearest_turns
from ..via_points import dense_path, straight_line
from .arm import DISTINCT_POSTURE, yaw_matrices
from .constraints import FINGER_CLEARANCE, POUR_MARGIN
from .geometry import (
    axis_angle_matrix,
    carried_pose,
    container_floor,
    in_frame_of,
    matrix_from_quaternion,
    surface_top,
    yaw_matrix,
)
from .motion import offsets_from_path, plan_path
from .scene import drawers_holding
from .session import VIA_POINTS, KitchenSession

# m ahead of the base (along the station's facing) that a side grasp reaches without folding
# the elbow into the base (measured: benchmarks/kitchen_primitives.py --reach)
SIDE_REACH = 0.47
ARM_CLEARANCE = 0.002
# pose error (m + 0.05 m/rad) a cached IK solution to a fixed target may have: Handle sums two
# of them against its tolerance of 5 mm
HANDLE_IK_TOLERANCE = 0.0024  # m of penetration an IK solution may have and still be preferred


@generator("conf", world="kitchen")
def near_home(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Postures around the folded home posture."""
    arm = world.arm
    return np.clip(arm.home + 0.3 * rng.standard_normal((n, arm.dof)), arm.lower, arm.upper)


def _ik_rows(
    world: KitchenSession, rng, station: str, target_p, target_r, held_at=None
) -> np.ndarray:
    """One IK solution per target, preferring ones where the arm is clear of the kitchen:
    IK from the home posture alone lands on one branch, which may fold the arm into its base.
    Clear means with the drawers as the step has them: a target holding an object at
    ``held_at`` (N, >=3) inside a drawer pulled out is checked with that drawer out, the
    others with the drawers closed (checked against the closed drawer, every posture in a
    pulled-out drawer counts as not clear, and the branch fell to the smallest pose error:
    a flipped shoulder on the xArm, which the motion into the drawer could not reach)."""
    target_p, target_r = np.atleast_2d(target_p), np.asarray(target_r).reshape(-1, 3, 3)
    n = len(target_p)
    drawers = [None] * n if held_at is None else drawers_holding(world.scene, held_at)
    q = np.zeros((n, world.arm.dof))
    for drawer in dict.fromkeys(drawers):
        rows = np.array([i for i, d in enumerate(drawers) if d == drawer])
        q[rows], _ = world.arm.inverse(
            target_p[rows], target_r[rows], station, rng, restarts=4, clear_of=drawer
        )
    return q


def _ik_fixed(
    world: KitchenSession,
    rng,
    key,
    station: str,
    target,
    n: int,
    drawer=None,
    distinct: int = 6,
    starts: np.ndarray | None = None,
) -> np.ndarray:
    """n configurations reaching one fixed target: up to ``distinct`` different IK solutions
    clear of the kitchen (from ``starts`` if given, then the home posture and random rest
    postures, all solved at once), computed once per world and target, drawn with
    replacement, the first found half the time. Clear means with the cabinet as ``drawer``
    says. When none is found the best IK is returned and *not* cached: the next call searches
    again (a cached miss made every later plan of the run miss the handle the same way)."""
    if key not in world.ik_cache:
        arm = world.arm
        dof = arm.dof
        rests = np.zeros((0, dof)) if starts is None else np.asarray(starts).reshape(-1, dof)
        tries = 5 * distinct
        random = rng.uniform(arm.lower, arm.upper, (tries - 1, dof))
        near = np.concatenate([rests, arm.home[None], random])
        position, quaternion = target
        k = len(near)
        rotation = np.broadcast_to(matrix_from_quaternion(quaternion), (k, 3, 3))
        q, err = arm.inverse(
            np.broadcast_to(position, (k, 3)), rotation, station, rng, near=near, restarts=1,
            clear_of=drawer,
        )  # fmt: skip
        # from random rests, whole turns of a joint with more than a turn of range are the
        # rest's: the same poses, nearest the home posture instead
        q = nearest_turns(q, arm.home, arm.chain)
        found: list[np.ndarray] = []
        for qi in q[err < HANDLE_IK_TOLERANCE]:
            if all(np.max(np.abs(qi - other)) > DISTINCT_POSTURE for other in found):
                found.append(qi)
            if len(found) == distinct:
                break
        if not found:
            return np.repeat(q[np.argmin(err)][None], n, axis=0)
        world.ik_cache[key] = np.array(found)
    solutions = world.ik_cache[key]
    # the first solution found (from the home posture, where that converges) half the time,
    # the others (elbow or wrist turned) for when its approach is blocked
    weights = np.full(len(solutions), 0.5 / max(1, len(solutions) - 1))
    weights[0] = 0.5 if len(solutions) > 1 else 1.0
    return solutions[rng.choice(len(solutions), size=n, p=weights)]


@generator("conf", world="kitchen", via="Kin")
@generator("conf", world="kitchen", via="Grip")
def ik_for_grasp(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to hold the object at each (pose, grasp) sample."""
    station, obj, _, p, g = ctx.args
    return _ik_rows(world, rng, station, *world.arm.tcp_targets(obj, p, g), held_at=p)


@generator("conf", world="kitchen", via="Handle", uses=(0,))
@generator("conf", world="kitchen", via="HandlePose", uses=(0,))
def ik_for_handle(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to the drawer's handle, closed or pulled out."""
    drawer = ctx.args[0]
    closed, pulled = world.handle_targets(drawer)
    grip = _ik_fixed(world, rng, ("handle", drawer, 0), "cabinet", closed, n)
    if ctx.target == 1:
        return grip
    # pulled out: IK from the closed grips, followed along the pull (the branch the arm
    # is on while it pulls; from the home posture or random ones IK rarely finds it)
    if ("handle", drawer, 1) not in world.ik_cache:
        starts = _follow(
            world, rng, world.ik_cache.get(("handle", drawer, 0), grip[:1]), closed, pulled
        )
    else:
        starts = None
    return _ik_fixed(world, rng, ("handle", drawer, 1), "cabinet", pulled, n, drawer, starts=starts)


PULL_STEPS = 4  # IK waypoints along a drawer's pull


def _follow(world: KitchenSession, rng, q: np.ndarray, start, end) -> np.ndarray:
    """IK for the hand moved from pose ``start`` to ``end`` (same orientation) in
    PULL_STEPS steps, each from the last solution: configurations on each q's (rows)
    branch near end."""
    (a, orn), (b, _) = start, end
    rotation = np.broadcast_to(matrix_from_quaternion(orn), (len(q), 3, 3))
    for k in range(1, PULL_STEPS + 1):
        at = np.broadcast_to(a + (b - a) * k / PULL_STEPS, (len(q), 3))
        q, _ = world.arm.inverse(at, rotation, "cabinet", rng, near=q, restarts=1)
    return q


@generator("conf", world="kitchen", via="Press")
@generator("conf", world="kitchen", via="PressPose")
def ik_for_button(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to the top of the button."""
    station, button, _ = ctx.args
    target = world.button_target(button)
    return _ik_fixed(world, rng, ("button", station, button), station, target, n)


@generator("grasp", world="kitchen")
def any_grasp(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Top grasps: yaw uniform, height 5 cm."""
    return np.stack([rng.uniform(-np.pi, np.pi, n), np.full(n, 0.05)], axis=-1)


@generator("grasp", world="kitchen", via="GraspH")
def top_grasp(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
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
def basin_pose(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the basin's floor."""
    floor = container_floor(world.scene.containers["basin"])
    return _uniform_on(world, rng, n, ctx.args[0], *floor, FINGER_CLEARANCE)


@generator("pose", world="kitchen", via="InSaucepan")
def saucepan_pose(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the saucepan's floor."""
    floor = container_floor(world.scene.containers["saucepan"])
    return _uniform_on(world, rng, n, ctx.args[0], *floor, FINGER_CLEARANCE)


@generator("pose", world="kitchen", via="Stable")
def surface_pose(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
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
def tray_pose(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements in the tray's load area at each of its pose samples."""
    obj, _, tray, pt = ctx.args
    t = world.movable(tray)
    x, y, radius = t.load_disc()
    r = (radius - world.movable(obj).radius) * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(-np.pi, np.pi, n)
    at = in_frame_of(pt, np.stack([x + r * np.cos(a), y + r * np.sin(a)], axis=-1))
    return np.column_stack([at, pt[:, 2] + t.load_height, rng.uniform(-np.pi, np.pi, n)])


@generator("pose", world="kitchen", via="Moved", position=0)
def tray_moved_pose(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Where the object on the tray went with it (exact)."""
    _, p, pt, pt2 = ctx.args
    return carried_pose(p, pt, pt2)


def _facing_yaw(world: KitchenSession, rng, station: str, obj: str, g) -> np.ndarray:
    """Object yaws that put a side or edge grasp's hand in front of the base (the hand comes
    from direction g[0] about the object's axis, so it faces the station's way when the
    object's yaw is the station's yaw + pi - g[0]), give or take 0.6 rad."""
    facing = world.scene.stations[station].yaw
    if world.movable(obj).grasp == "top":
        return rng.uniform(-np.pi, np.pi, len(g))
    return facing + np.pi - g[:, 0] + rng.uniform(-0.6, 0.6, len(g))


@generator("conf", world="kitchen", via="Fill")
def ik_under_tap(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK holding the object upright with its mouth 3-7 cm under the spout."""
    station, obj, g, _ = ctx.args
    spout = np.array(world.scene.spout)
    height = world.movable(obj).height
    gaps, yaws = rng.uniform(0.03, 0.07, n), _facing_yaw(world, rng, station, obj, g)
    positions = spout - np.column_stack([np.zeros(n), np.zeros(n), gaps + height])
    targets = world.arm.hand_targets(obj, positions, yaw_matrices(yaws), g)
    return _ik_rows(world, rng, station, *targets)


@generator("conf", world="kitchen", via="Pour")
def ik_pouring(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK holding the object tipped 1.7-2.1 rad about the hand's approach axis, its mouth
    over the saucepan, 5-10 cm above the rim."""
    station, obj, g, _ = ctx.args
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
    positions = np.array([f[0] for f in frames]).reshape(n, 3)  # (0, 3) when none is asked
    rotations = np.array([f[1] for f in frames]).reshape(n, 3, 3)
    return _ik_rows(world, rng, station, *world.arm.hand_targets(obj, positions, rotations, g))


@generator("traj", world="kitchen")
def any_traj(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Via-point offsets from the straight joint-space line: half straight, half bent by
    N(0, 0.3²) rad."""
    size = rng.choice([0.0, 0.3], size=(n, 1))
    return size * rng.standard_normal((n, world.arm.dof * VIA_POINTS))


PLANNED = 2  # RRT-Connect paths per generator call, for rows no batched candidate connects
BENT = 6  # bent via-point candidates a row, N(0, BEND²) rad off the straight line
BEND = 0.3
COARSE = 8  # states a segment the candidates are checked at (the forward pass checks 12)


RETREAT = 0.08  # m the hand backs off along its approach axis before and after a motion


def _retreat_approach(
    world: KitchenSession, rng, q0s, q1s, station: str
) -> tuple[np.ndarray, np.ndarray]:
    """Via points (N, dim) that back the hand out of each q0 and into each q1 along its
    approach axis (the way a hand leaves a handle or a drawer), and whether both backed-off
    postures were found (N,)."""
    n = len(q0s)
    backs, found = world.arm.backed_off(np.concatenate([q0s, q1s]), RETREAT, station, rng)
    via = np.stack([backs[:n], backs[n:]], axis=1)  # (N, 2, dof): out of q0, into q1
    offsets = (via - straight_line(q0s, q1s, VIA_POINTS)).reshape(n, -1)
    return offsets, found[:n] & found[n:]


def _planned(world: KitchenSession, rng, n: int, q0s, q1s, free: FreeSpace) -> np.ndarray:
    """Collision-free trajectories, each row from its own (q0, q1): candidates for every row
    checked in one batched call — backing out of q0 and into q1 along the hand's approach
    axis, the straight line, BENT lines bent at random — and the first that is free kept, in
    that order (the bent ones shortest first). RRT-Connect plans only for up to PLANNED rows
    that no candidate connects; the other such rows get perturbed copies of what was found
    (offsets transfer between nearby end configurations), or any trajectory when nothing was."""
    q0s, q1s = np.asarray(q0s, float), np.asarray(q1s, float)
    dim = world.arm.dof * VIA_POINTS
    retreat, found = _retreat_approach(world, rng, q0s, q1s, free.station)
    bent = BEND * rng.standard_normal((n, BENT, dim))
    bent = bent[np.arange(n)[:, None], np.argsort(np.linalg.norm(bent, axis=2), axis=1)]
    candidates = np.concatenate([retreat[:, None], np.zeros((n, 1, dim)), bent], axis=1)
    c = candidates.shape[1]
    ends0, ends1 = np.repeat(q0s, c, axis=0), np.repeat(q1s, c, axis=0)
    tried = np.ones((n, c), dtype=bool)
    tried[:, 0] = found  # a retreat whose backed-off postures were not found is no candidate
    clear = np.zeros(n * c, dtype=bool)
    rows = np.flatnonzero(tried.reshape(-1))
    if len(rows):
        paths = dense_path(ends0[rows], candidates.reshape(n * c, dim)[rows], ends1[rows], COARSE)
        clear[rows] = free.clear(paths)
    clear = clear.reshape(n, c)
    connected = clear.any(axis=1)
    out = candidates[np.arange(n), np.argmax(clear, axis=1)]
    missing = np.flatnonzero(~connected)
    if not len(missing):
        return out
    plans = [out[k] for k in np.flatnonzero(connected)]
    for k in rng.choice(missing, size=min(len(missing), PLANNED), replace=False):
        states = plan_path(q0s[k], q1s[k], world.arm.lower, world.arm.upper, free.states, rng)
        if states is None:
            continue
        offsets = offsets_from_path(q0s[k], q1s[k], states, VIA_POINTS)
        fine = dense_path(q0s[k][None], offsets[None], q1s[k][None], per_segment=12)[0]
        if free.all(fine):  # the via-point encoding may cut a corner
            out[k] = offsets
            connected[k] = True
            plans.append(offsets)
    rest = np.flatnonzero(~connected)
    if not len(rest):
        return out
    if not plans:
        out[rest] = any_traj(world, rng, len(rest), GeneratorContext())
        return out
    base = np.array(plans)[rng.integers(0, len(plans), len(rest))]
    out[rest] = base + rng.choice([0.0, 0.05], size=(len(rest), 1)) * rng.standard_normal(
        (len(rest), dim)
    )
    return out


@dataclass(frozen=True)
class FreeSpace:
    """The configurations where the arm (holding ``held`` = (object, grasp)) is clear of the
    kitchen at the station, the drawers as ``drawer`` says: the batched check."""

    world: KitchenSession
    station: str
    drawer: str | None
    held: tuple[str, np.ndarray] | None = None

    def states(self, qs: np.ndarray) -> np.ndarray:
        """Which of the configurations (S, dof) are clear."""
        return self._depth(np.asarray(qs, dtype=float)) < ARM_CLEARANCE

    def clear(self, paths: np.ndarray) -> np.ndarray:
        """Which of the paths (P, S, dof) are clear all along."""
        return self._depth(np.asarray(paths, dtype=float)) < ARM_CLEARANCE

    def all(self, qs: np.ndarray) -> bool:
        """Whether the whole path (S, dof) is clear."""
        return bool(self.clear(np.asarray(qs, dtype=float)[None])[0])

    @cached_property
    def _cloud(self) -> Held | None:
        """The held object's points, placed once (OMPL asks one state at a time)."""
        return None if self.held is None else self.world.arm.held_points(*self.held)

    def _depth(self, paths: np.ndarray) -> np.ndarray:
        return self.world.arm.penetration(
            paths, self.station, self.drawer, self._cloud, ARM_CLEARANCE
        )


@generator("traj", world="kitchen", via="CFree", expensive=True)
def free_traj(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Collision-free arm trajectories at the station (drawers closed)."""
    station, q0, _, q1 = ctx.args
    return _planned(world, rng, n, q0, q1, FreeSpace(world, station, None))


@generator("traj", world="kitchen", via="CFreeDrawer", expensive=True)
def free_drawer_traj(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Collision-free arm trajectories at the cabinet with this drawer pulled out."""
    drawer, q0, _, q1 = ctx.args
    return _planned(world, rng, n, q0, q1, FreeSpace(world, "cabinet", drawer))


@generator("traj", world="kitchen", via="CFreeH", expensive=True)
def free_holding_traj(world: KitchenSession, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Collision-free trajectories carrying the object with the grasp of the first row."""
    station, obj, g, q0, _, q1 = ctx.args
    drawer = "*" if station == "cabinet" else None
    return _planned(world, rng, n, q0, q1, FreeSpace(world, station, drawer, (obj, g[0])))

"""The kitchen's collision constraints (paper §IV-C): the arm's motions — and what the hand
holds — clear of the kitchen and of the arm itself (CFree, CFreeDrawer, CFreeH), short
motions preferred (Motion), and the approach a pick or a placement ends with (Approach,
ApproachDrawer, ApproachH). Deepest penetrations in metres, as array operations on the
batched robot model (``arm.KitchenArm.penetration``: the sphere model against the scene's
boxes); registered with the rest of the kitchen's constraints (``constraints`` imports it)."""

from __future__ import annotations

import numpy as np

from ...plugins import Clearance, constraint
from ..via_points import dense_path, knots, path_length
from .approach import APPROACH
from .arm import SAME_BRANCH
from .world import KitchenWorld

# A path already this deep in collision is not checked further: its weight is ~0 whatever the
# rest of it does (exp(-0.5 (0.02 / 0.003)^2) < 1e-9).
PENETRATION_CAP = 0.02


def _path_penetration(world: KitchenWorld, station: str, drawer, q0, t, q1, held=None, floor=0.0):
    """Deepest penetration along each path at the station with the drawers as ``drawer``
    says, and into the movables no plan moves (``KitchenSession.resting``: the plates);
    ``held`` = (object, grasp samples) moves with the hand; signed down to -floor."""
    paths = dense_path(q0, t, q1, per_segment=world.path_states)
    arm = world.arm
    depth = arm.penetration(paths, station, drawer, held, cap=PENETRATION_CAP, floor=floor)
    for obj, pose in world.resting.items():
        into = arm.obstacle_penetration(paths, station, obj, pose[None], held, cap=PENETRATION_CAP)
        depth = np.where(into > 0.0, np.maximum(depth, into), depth)
    return depth


def _path_reach(world: KitchenWorld, n: int, held, ends: tuple[int, int]):
    """A path check's Lipschitz bounds (``Clearance.reach``) for its end configurations, at
    argument positions ``ends``. A state of the dense path is a convex combination of the
    knots, each q0 + s (q1 - q0) + a fixed offset: moving q0 and q1 moves every state by no
    more, joint by joint, than the larger of the two moves, and a joint's move by Δ moves
    anything by at most its reach times |Δ| (``CollisionModel.joint_reach``)."""
    reach = np.broadcast_to(world.arm.joint_reach(held), (n, world.arm.dof))
    return dict.fromkeys(ends, reach)


def _signed_cfree(world: KitchenWorld, station: str, q0, t, q1, floor: float):
    return _path_penetration(world, station, None, q0, t, q1, floor=floor)


def _signed_cfree_drawer(world: KitchenWorld, drawer: str, q0, t, q1, floor: float):
    world.drawer(drawer)  # a known drawer, else the one-line error
    return _path_penetration(world, "cabinet", drawer, q0, t, q1, floor=floor)


def _signed_cfreeh(world: KitchenWorld, station: str, obj: str, g, q0, t, q1, floor: float):
    world.movable(obj)  # a known object, else the one-line error
    drawer = "*" if station == "cabinet" else None
    return _path_penetration(world, station, drawer, q0, t, q1, (obj, g), floor)


def _arm_reach(world: KitchenWorld, where: str, q0, t, q1):
    """CFree's and CFreeDrawer's bounds: the arm's, at q0 and q1 (argument positions 1, 3)."""
    return _path_reach(world, len(q0), None, (1, 3))


def _holding_reach(world: KitchenWorld, station: str, obj: str, g, q0, t, q1):
    """CFreeH's: the arm's with the held object, at q0 and q1 (positions 3, 5)."""
    return _path_reach(world, len(q0), (obj, g), (3, 5))


@constraint(
    "CFree",
    world="kitchen",
    args=("station", "conf", "traj", "conf"),
    scale=0.003,
    tolerance=0.002,
    expensive=True,
    clearance=Clearance(_signed_cfree, _arm_reach),
)
def collision_free(world: KitchenWorld, station: str, q0, t, q1) -> np.ndarray:
    """At the station (drawers closed), the arm moving q0 → t → q1 hits neither the kitchen
    nor itself (deepest penetration along the path, m; movable objects are not obstacles)."""
    return _path_penetration(world, station, None, q0, t, q1)


@constraint(
    "CFreeDrawer",
    world="kitchen",
    args=("drawer", "conf", "traj", "conf"),
    scale=0.003,
    tolerance=0.002,
    expensive=True,
    clearance=Clearance(_signed_cfree_drawer, _arm_reach),
)
def collision_free_drawer(world: KitchenWorld, drawer: str, q0, t, q1) -> np.ndarray:
    """As CFree at the cabinet, with this drawer pulled out."""
    world.drawer(drawer)  # a known drawer, else the one-line error
    return _path_penetration(world, "cabinet", drawer, q0, t, q1)


@constraint(
    "CFreeH",
    world="kitchen",
    args=("station", "item", "grasp", "conf", "traj", "conf"),
    scale=0.003,
    tolerance=0.004,
    expensive=True,
    clearance=Clearance(_signed_cfreeh, _holding_reach),
)
def collision_free_holding(world: KitchenWorld, station: str, obj: str, g, q0, t, q1) -> np.ndarray:
    """As CFree, with the held object (at the hand, by grasp g) checked against the kitchen
    (at the cabinet with every drawer pulled out: things are carried out of drawers)."""
    world.movable(obj)  # a known object, else the one-line error
    drawer = "*" if station == "cabinet" else None
    return _path_penetration(world, station, drawer, q0, t, q1, held=(obj, g))


# the arm's last joint (a configuration's last column): it turns the hand about its approach
# axis
WRIST = -1


@constraint("Motion", world="kitchen", args=("conf", "traj", "conf"), scale=0.5, tolerance=np.inf)
def shortest_motion(world: KitchenWorld, q0, t, q1) -> np.ndarray:
    """Prefer short trajectories: joint-space length beyond the straight line, plus the
    wrist's turn beyond SAME_BRANCH (rad); soft. A grip whose pose two IK branches reach
    alike — the wrist wrapped by 5.5 rad, the hand where it was — is no longer a motion on
    the straight line, but a turn of the hand through the bar it is at: close-drawer bound
    that branch as often as the one the arm was on (retrieve, bench --seed 77 problem 3)."""
    detour = path_length(knots(q0, t, q1)) - np.linalg.norm(q1 - q0, axis=-1)
    turn = np.abs(q1[:, WRIST] - q0[:, WRIST]) - SAME_BRANCH
    return np.maximum(detour, 0.0) + np.maximum(turn, 0.0)


# --- the approach: the last APPROACH m of a pick's or a placement's hand travel


APPROACH_STATES = 8  # configurations along the joint-space line checked into a grasp


def _approach_penetration(world: KitchenWorld, station: str, drawer, q, held=None) -> np.ndarray:
    """Deepest penetration along the approach the executor drives into each q: from the
    pre-grasp posture — IK for the hand APPROACH back along its approach axis
    (``KitchenArm.backed_off``, from a fixed seed and the same restarts for every q: a q's
    posture whatever batch it comes in) — in to q
    (the joint-space line, which the executor's Cartesian one bows 2-4 mm off). Where no
    pre-grasp is found the executor drives the trajectory's own last part instead, which
    no check here sees: it scores PENETRATION_CAP."""
    rng = np.random.default_rng(0)
    pre, found = world.arm.backed_off(q, APPROACH, station, rng, shared_restarts=True)
    s = np.linspace(0.0, 1.0, APPROACH_STATES)[None, :, None]
    lines = pre[:, None] + s * (q - pre)[:, None]
    depth = world.arm.penetration(lines, station, drawer, held, cap=PENETRATION_CAP)
    # a placement needs its pre-place posture: without one the executor drives the
    # trajectory's own last part in, which may come at the target sideways, and the target
    # (a tray, a container) is no obstacle of these checks: the pear was driven 27 mm into
    # the tray's rim where the model saw 0.8 mm (serve-meal, 3 of 3 traced runs, both
    # algorithms). A pick without one is no better: CFree checks that last part against the
    # kitchen, but the object to pick is no obstacle of it, and it swept the fingers into the
    # pear on the tray sideways (34-81 mm across, 20-70 mm of descent: 14 of SHY-COBRA's 16
    # tray misses in serve-meal problems 6, 7, 11 — a top-down hand reaches 0.74 m out at
    # the grasp, 0.71 m at its pre-grasp 8 cm up)
    return np.where(found, depth, PENETRATION_CAP)


@constraint(
    "Approach", world="kitchen", args=("station", "conf"), scale=0.003, tolerance=0.002,
    expensive=True,
)  # fmt: skip
def approach_free(world: KitchenWorld, station: str, q) -> np.ndarray:
    """At the station (drawers closed), the hand's way into q along its approach axis — the
    last APPROACH m of a pick, driven in physics from the pre-grasp posture — hits neither
    the kitchen nor the arm (deepest penetration, m). The tap's spout over the basin blocks
    it above much of the basin: a pick there the trajectory reached from the side hit it
    with the wrist (22 mm, ``shycobra simulate`` seed 0)."""
    return _approach_penetration(world, station, None, q)


@constraint(
    "ApproachDrawer", world="kitchen", args=("drawer", "conf"), scale=0.003, tolerance=0.002,
    expensive=True,
)  # fmt: skip
def approach_free_drawer(world: KitchenWorld, drawer: str, q) -> np.ndarray:
    """As Approach at the cabinet, with this drawer pulled out."""
    world.drawer(drawer)  # a known drawer, else the one-line error
    return _approach_penetration(world, "cabinet", drawer, q)


@constraint(
    "ApproachH", world="kitchen", args=("station", "item", "grasp", "conf"), scale=0.003,
    tolerance=0.004, expensive=True,
)  # fmt: skip
def approach_free_holding(world: KitchenWorld, station: str, obj: str, g, q) -> np.ndarray:
    """As Approach, with the held object (at the hand, by grasp g) checked against the
    kitchen too: a placement's descent (every drawer pulled out at the cabinet, as CFreeH)."""
    world.movable(obj)  # a known object, else the one-line error
    drawer = "*" if station == "cabinet" else None
    return _approach_penetration(world, station, drawer, q, held=(obj, g))

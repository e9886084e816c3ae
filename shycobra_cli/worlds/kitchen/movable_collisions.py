"""The movable objects as obstacles of the arm's motions: one factor a motion and an object
resting in the state the motion starts from (the domain's ``(forall (?o2 - item ?p2 - pose)
(imply (at ?o2 ?p2) (Clear… ?o2 ?p2 …)))``), its pose a variable of the network like any
other — a placement the plan chooses, a belief's pose.

Clear, ClearDrawer and ClearH are CFree's, CFreeDrawer's and CFreeH's counterparts (the
deepest penetration along the path into the object, m; ``arm.KitchenArm.obstacle_penetration``),
but for the object the hand has between its fingers at the path's start or end (``_clear``:
the object a pick closes on, or the one a placement has just released). An object in a
closed drawer (its pose in the drawer's footprint pulled out, the drawer closed in the
check) is inside the cabinet, out of the arm's way; an object standing on the carrier the
hand holds rides with it (a carried tray's load is its envelope: ``arm.load_envelope``)."""

from __future__ import annotations

import numpy as np

from ...plugins import constraint
from ..via_points import dense_path
from .approach import APPROACH
from .collisions import PENETRATION_CAP
from .session import KitchenSession


def _in_closed_drawer(world: KitchenSession, p2: np.ndarray, drawer: str | None) -> np.ndarray:
    """(M,) whether each pose stands in a drawer the check has closed (drawer None: all
    closed; "*": all open; else only that one open) — the problem gives a drawer's contents
    where they stand with it pulled out."""
    out = np.zeros(len(p2), dtype=bool)
    for name, d in world.scene.drawers.items():
        if drawer in ("*", name):
            continue
        centre = np.array([d.floor[0] - world.scene.drawer_travel, d.floor[1]])
        inside = np.all(np.abs(p2[:, :2] - centre) <= np.array(d.inner[:2]) / 2, axis=1)
        low, high = d.floor[2] - 0.01, d.floor[2] + d.inner[2]
        out |= inside & (p2[:, 2] >= low) & (p2[:, 2] <= high)
    return out


def _riding(world: KitchenSession, station: str, carrier: str, g, q0, p2) -> np.ndarray:
    """(M,) whether each pose stands on the carrier held with g at q0 (inside its rim, on its
    floor): a load, which moves with it."""
    m = world.movable(carrier)
    if not m.rim:
        return np.zeros(len(p2), dtype=bool)
    position, rotation = world.arm.held_frames(carrier, q0, g, station)
    local = np.einsum("nji,nj->ni", rotation, p2[:, :3] - position)
    inside = np.hypot(local[:, 0], local[:, 1]) <= m.radius - m.rim
    return inside & (np.abs(local[:, 2] - m.floor) <= 0.01)


def _at_hand(world: KitchenSession, obj2: str, p2: np.ndarray, hand: np.ndarray) -> np.ndarray:
    """(M,) whether the grasp point ``hand`` (M, 3) lies inside the object at p2 (a solid
    body's cylinder; a carrier's handle, within the open pads' reach of it, half the
    gripper's ``opening``): the
    hand has it between its fingers — the object a pick ends on, or a placement released
    where the next motion starts. A hand over a carrier's floor holds what stands on it."""
    m = world.movable(obj2)
    reach = world.arm.robot.gripper.opening / 2
    c, s = np.cos(p2[:, 3]), np.sin(p2[:, 3])
    d = hand - p2[:, :3]
    x, y = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]
    if m.handle is not None:
        length, thickness, top = m.handle
        return (
            (np.abs(x) <= length / 2 + reach)
            & (np.abs(y) <= thickness / 2 + reach)
            & (d[:, 2] >= 0.0)
            & (d[:, 2] <= top + reach)
        )
    return (np.hypot(x, y) <= m.radius) & (d[:, 2] >= 0.0) & (d[:, 2] <= m.height)


def _travelled(hand: np.ndarray) -> np.ndarray:
    """(M, S) how far the hand has travelled along each path (M, S, 3) at each state."""
    step = np.linalg.norm(np.diff(hand, axis=1), axis=2)
    return np.concatenate([np.zeros((len(hand), 1)), np.cumsum(step, axis=1)], axis=1)


def _clear(world, station, drawer, obj2, p2, q0, t, q1, held=None, g=None):
    """Deepest penetration along each path into obj2 at p2 (0 where it is in a closed
    drawer, or rides on the held carrier). Where the hand has obj2 between its fingers at
    the path's start (it was just released) or end (it is picked), the first or last
    APPROACH m of the hand's travel may take the palm (and the rest of the arm, and what it
    holds) no deeper into it than that end state has them: the sphere model's palm sticks
    out of PyBullet's by 9 mm on average (a pear just released: 11 mm deep in the model,
    clear in PyBullet), and the contact there is the grasp's business (Grip, Kin). The
    fingers, whose spheres fit them to 4 mm, count in full, but for the depth the start state
    already has them at in the first stretch: the open fingers clear the object they were
    around, and a retreat that swings one deeper into it (5 mm, in PyBullet) is refused."""
    world.movable(obj2)  # a known object, else the one-line error
    p2 = np.asarray(p2, float)
    out = np.zeros(len(p2))
    skip = _in_closed_drawer(world, p2, drawer) | ~world.arm.within_reach(station, obj2, p2, held)
    if held is not None:
        skip |= _riding(world, station, held[0], g, q0, p2) | (obj2 == held[0])
    rows = np.flatnonzero(~skip)
    if not len(rows):
        return out
    paths = dense_path(q0[rows], t[rows], q1[rows], per_segment=world.path_states)
    p2 = p2[rows]
    held_g = None if held is None else np.asarray(held[1])[rows]
    n, s, _ = paths.shape
    hand = world.arm.tcp(paths.reshape(n * s, -1), station)[0].reshape(n, s, 3)
    start, end = _at_hand(world, obj2, p2, hand[:, 0]), _at_hand(world, obj2, p2, hand[:, -1])
    depth = np.zeros(n)
    whole = np.flatnonzero(~start & ~end)
    if len(whole):
        points = None if held is None else (held[0], held_g[whole])
        depth[whole] = world.arm.obstacle_penetration(
            paths[whole], station, obj2, p2[whole], points, cap=PENETRATION_CAP
        )
    ends = np.flatnonzero(start | end)
    if len(ends):  # state by state, the end states' depths subtracted in their approaches
        flat = paths[ends].reshape(-1, 1, world.arm.dof)
        poses = np.repeat(p2[ends], s, axis=0)
        points = None if held is None else (held[0], np.repeat(held_g[ends], s, axis=0))
        arm = world.arm
        fingers = arm.obstacle_penetration(flat, station, obj2, poses, fingers=True)
        each = arm.obstacle_penetration(flat, station, obj2, poses, points, fingers=False)
        each = each.reshape(len(ends), s)
        travelled = _travelled(hand[ends])
        first = (travelled <= APPROACH) & start[ends, None]
        last = (travelled[:, -1:] - travelled <= APPROACH) & end[ends, None]
        rest = np.where(first | last, 0.0, each).max(axis=1)
        out_first = np.where(first, each - each[:, :1], 0.0).max(axis=1)
        out_last = np.where(last, each - each[:, -1:], 0.0).max(axis=1)
        # the fingers count in full, but for what the start state already has them in: at a
        # motion's start the hand is where it is (a belief that moved the object into the
        # fingers after a release is off, not the hand), so only a retreat that takes a
        # finger deeper than that is refused
        fingers = fingers.reshape(len(ends), s)
        fingers = np.where(first, fingers - fingers[:, :1], fingers).max(axis=1)
        worst = np.maximum.reduce([fingers, rest, out_first, out_last])
        depth[ends] = np.minimum(worst, PENETRATION_CAP)
    out[rows] = depth
    return out


ARGS = ("item", "pose", "conf", "traj", "conf")


@constraint(
    "Clear", world="kitchen", args=("station", *ARGS), scale=0.003, tolerance=0.002,
    expensive=True,
)  # fmt: skip
def clear_of(world: KitchenSession, station: str, obj2: str, p2, q0, t, q1) -> np.ndarray:
    """At the station (drawers closed), the arm moving q0 → t → q1 keeps out of the movable
    obj2 standing at p2 (deepest penetration into it along the path, m)."""
    return _clear(world, station, None, obj2, p2, q0, t, q1)


@constraint(
    "ClearDrawer", world="kitchen", args=("drawer", *ARGS), scale=0.003, tolerance=0.002,
    expensive=True,
)  # fmt: skip
def clear_of_drawer(world: KitchenSession, drawer: str, obj2: str, p2, q0, t, q1) -> np.ndarray:
    """As Clear at the cabinet, with this drawer pulled out."""
    world.drawer(drawer)  # a known drawer, else the one-line error
    return _clear(world, "cabinet", drawer, obj2, p2, q0, t, q1)


@constraint(
    "ClearH", world="kitchen", args=("station", "item", "grasp", *ARGS), scale=0.003,
    tolerance=0.004, expensive=True,
)  # fmt: skip
def clear_of_holding(
    world: KitchenSession, station: str, obj: str, g, obj2: str, p2, q0, t, q1
) -> np.ndarray:
    """As Clear, with the object held by grasp g (and what rides on it) kept out of obj2 too
    (at the cabinet with every drawer pulled out, as CFreeH)."""
    world.movable(obj)  # a known object, else the one-line error
    drawer = "*" if station == "cabinet" else None
    return _clear(world, station, drawer, obj2, p2, q0, t, q1, held=(obj, g), g=g)

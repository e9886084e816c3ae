"""Constraint functions of the kitchen world (paper §IV-C), evaluated on whole arrays.

Each takes (M, d) sample arrays and returns (M,) violations in metres (Motion: radians), as
array operations on the batched robot model (``arm.KitchenArm``: forward kinematics, the
sphere model against the scene's boxes, batched IK) — no PyBullet call: physics executes and
validates what these bind. Tolerances are those a gripper (measured on the Panda's: 8 cm of
finger travel) and a cylindrical object need.
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...plugins import Spread, constraint
from ..robots.ik import ORIENTATION_WEIGHT
from .capture import Capture, HandRegion, tilt, twist
from .geometry import (
    carried_pose,
    container_floor,
    disc_placement_value,
    in_frame_of,
    matrix_from_quaternion,
    placement_value,
    surface_top,
)
from .grip_success import grip_success, region_success
from .scene import handle_bar
from .session import KitchenSession

# the motions' collision constraints and the approaches' (CFree …, Approach …) are the
# collisions module's; importing it here registers them with the rest of the kitchen's
from . import collisions  # noqa: F401  isort: skip
from . import movable_collisions  # noqa: F401  isort: skip


def _fixed_target_error(world: KitchenSession, q, station: str, target) -> np.ndarray:
    """Pose error (m + 0.05 m/rad) of the hand at each q from one fixed (position,
    quaternion) target."""
    position, quaternion = target
    rotation = matrix_from_quaternion(quaternion)
    return world.arm.pose_errors(q, station, position[None], rotation[None])


@constraint(
    "Kin",
    world="kitchen",
    args=("station", "item", "conf", "pose", "grasp"),
    scale=0.003,
    tolerance=0.005,
)
def kinematic(world: KitchenSession, station: str, obj: str, q, p, g) -> np.ndarray:
    """At the station, the hand at q holds the object at pose p (x, y, z, yaw) with grasp g
    (pose error, m)."""
    return world.arm.pose_errors(q, station, *world.arm.tcp_targets(obj, p, g))


# Grip: inside the capture region its value runs from 0 (centred: the most margin a pick of
# the object can have) to GRIP_EDGE at the region's edge, in proportion to the margin (or the
# tilt allowance) used; outside, GRIP_EDGE plus the distance beyond the edge. GRIP_EDGE is the
# pear's margin on the closing axis rounded (4 mm: capture.py), so the value reads in
# millimetres of it.
GRIP_EDGE = 0.004


@constraint(
    "Grip",
    world="kitchen",
    args=("station", "item", "conf", "pose", "grasp"),
    scale=0.002,
    tolerance=GRIP_EDGE,
    success=grip_success,
)
def grip(world: KitchenSession, station: str, obj: str, q, p, g) -> np.ndarray:
    """At the station, the open hand at q has the object at pose p between its fingers, as
    grasp g has it, with margin to spare: how much of the capture region (capture.py) the
    hand's offset from the grasp uses (along the hand's own closing axis, on a round body),
    or of the 0.1 rad it may tilt (and twist, on a carrier's handle), 0 centred to 4 mm at
    the edge where a pad lands on the object or the pads let it go; beyond it, 4 mm plus
    the distance outside (m)."""
    target_p, target_r = world.arm.tcp_targets(obj, p, g)
    position, rotation = world.arm.tcp(q, station)
    capture = Capture.of(world.movable(obj), world.arm.robot.gripper)
    turned = tilt(rotation, target_r)
    if capture.twist is None:  # a round body: the fingers close along the hand's own axis
        closing = rotation[:, :, 1]
    else:  # a handle: along the grasp's, the twist measured in shares of its own allowance
        closing = target_r[:, :, 1]
        turned = np.maximum(turned, twist(rotation, target_r) * capture.tilt / capture.twist)
    margin = capture.margin(position - target_p, closing, g[:, 1])
    return _capture_used(margin, capture.centred, turned, capture.tilt)


def _capture_used(margin: np.ndarray, centred: float, angle: np.ndarray, limit: float):
    """A capture region's value (m): inside, from 0 with the hand exactly where it was sent
    to GRIP_EDGE at the region's edge, in proportion to the larger share of the margin and
    of the tilt allowance used; outside, GRIP_EDGE plus the distance beyond the edge and
    5 cm a radian of tilt beyond its limit."""
    used = np.maximum(1.0 - margin / centred, angle / limit)
    beyond = np.maximum(-margin, 0.0) + ORIENTATION_WEIGHT * np.maximum(angle - limit, 0.0)
    return np.where(used <= 1.0, GRIP_EDGE * np.maximum(used, 0.0), GRIP_EDGE + beyond)


def _region_value(world: KitchenSession, q, station: str, target, region: HandRegion):
    """How much of ``region`` (a box in the hand's frame around the fixed (position,
    quaternion) target) and of its tilt the hand at each q uses, as ``_capture_used``."""
    target_p, quaternion = target
    target_r = matrix_from_quaternion(quaternion)
    position, rotation = world.arm.tcp(q, station)
    offset = (position - target_p) @ target_r  # in the target hand's frame
    return _capture_used(
        region.margin(offset), region.centred, tilt(rotation, target_r), region.tilt
    )


@constraint("GraspH", world="kitchen", args=("item", "grasp"), scale=0.002, tolerance=0.001)
def stable_grasp(world: KitchenSession, obj: str, g) -> np.ndarray:
    """The fingers close within the object's graspable band of heights, the hand coming from
    within the object's spread of its front (the arc beyond it counts, m)."""
    m = world.movable(obj)
    lo, hi = m.grasp_band
    turn = np.abs(np.angle(np.exp(1j * g[:, 0])))  # direction wrapped to [0, pi]
    beyond = m.radius * np.maximum(0.0, turn - m.spread)
    return np.maximum(0.0, lo - g[:, 1]) + np.maximum(0.0, g[:, 1] - hi) + beyond


@constraint(
    "Grasp",
    world="kitchen",
    args=("station", "item", "grasp", "pose"),
    scale=0.003,
    tolerance=0.005,
    expensive=True,
)
def feasible_later(world: KitchenSession, station: str, obj: str, g, p) -> np.ndarray:
    """The grasp chosen now stays feasible for the object at a later pose p from the station:
    the IK residual (m) of holding it there with g."""
    rng = np.random.default_rng(0)  # deterministic restarts: a function of its arguments only
    target = world.arm.tcp_targets(obj, p, g)
    _, error = world.arm.inverse(*target, station, rng, restarts=2, shared_restarts=True)
    return error


# A placement's value: 0 with the footprint PLACE_MARGIN from every edge of its region (or as
# far as the region allows), PLACE_EDGE at an edge, then PLACE_EDGE plus the distance outside.
# 2 cm is the 95th percentile of how far joint noise of 10 mrad (the sweep's top level) moves
# the hand (random postures, KitchenArm.tcp): more room than that buys nothing
PLACE_MARGIN = 0.02
PLACE_EDGE = 0.002  # the placements' tolerance: every placement inside its region is accepted


def _stable_on(
    world: KitchenSession, obj: str, p, low, high, z, clearance: float = 0.0
) -> np.ndarray:
    radius = world.movable(obj).radius + clearance
    return placement_value(p, low, high, z, radius, PLACE_EDGE, PLACE_MARGIN)


# The open fingers reach this far beyond the object's side: room a container must leave them.
FINGER_CLEARANCE = 0.02


@constraint(
    "Stable", world="kitchen", args=("item", "pose", "surface"), scale=0.002, tolerance=0.002
)
def stable(world: KitchenSession, obj: str, p, surface: str) -> np.ndarray:
    """The object stands on the surface with its whole footprint on it."""
    if surface not in world.scene.surfaces:
        raise InputError(
            f"kitchen world: unknown surface '{surface}' ({', '.join(world.scene.surfaces)})"
        )
    return _stable_on(world, obj, p, *surface_top(world.scene.surfaces[surface]))


@constraint("InBasin", world="kitchen", args=("item", "pose"), scale=0.002, tolerance=0.002)
def in_basin(world: KitchenSession, obj: str, p) -> np.ndarray:
    """The object stands on the floor of the sink's basin, its walls clear of the fingers."""
    return _stable_on(
        world, obj, p, *container_floor(world.scene.containers["basin"]), FINGER_CLEARANCE
    )


@constraint("InSaucepan", world="kitchen", args=("item", "pose"), scale=0.002, tolerance=0.002)
def in_saucepan(world: KitchenSession, obj: str, p) -> np.ndarray:
    """The object stands on the floor of the saucepan, its walls clear of the fingers."""
    return _stable_on(
        world, obj, p, *container_floor(world.scene.containers["saucepan"]), FINGER_CLEARANCE
    )


def _handle_success(world: KitchenSession, drawer: str, q_closed, q_open, *, spread: Spread):
    """The probability that both grips of the drawer's handle take: closed, and pulled out
    (each posture with its own joint noise)."""
    closed, opened = world.handle_targets(drawer)
    region = HandRegion.of_handle(handle_bar(world.drawer(drawer))[1], world.arm.robot.gripper)
    n = q_closed.shape[1]
    return region_success(world, q_closed, "cabinet", closed, region, spread.of(1, n)) * (
        region_success(world, q_open, "cabinet", opened, region, spread.of(2, n))
    )


def _press_success(world: KitchenSession, station: str, button: str, q, *, spread: Spread):
    """The probability that the press lands on the button's top face."""
    region = HandRegion.of_button(world.scene.buttons[button], world.arm.robot.gripper)
    target = world.button_target(button)
    return region_success(world, q, station, target, region, spread.of(2, q.shape[1]))


@constraint(
    "Handle",
    world="kitchen",
    args=("drawer", "conf", "conf"),
    scale=0.002,
    tolerance=GRIP_EDGE,
    success=_handle_success,
)
def drawer_handle(world: KitchenSession, drawer: str, q_closed, q_open) -> np.ndarray:
    """From the cabinet, the open hand at q_closed has the drawer's handle bar between its
    fingers with margin to spare, and at q_open the same bar pulled out by the drawer's
    travel: the larger of the two grips' use of the bar's capture region (capture.py,
    ``HandRegion.of_handle``, and of the 0.3 rad the hand may tilt: 0 where the hand was
    sent, 4 mm at the region's edge, then 4 mm plus the distance outside; m)."""
    closed, opened = world.handle_targets(drawer)
    region = HandRegion.of_handle(handle_bar(world.drawer(drawer))[1], world.arm.robot.gripper)
    return np.maximum(
        _region_value(world, q_closed, "cabinet", closed, region),
        _region_value(world, q_open, "cabinet", opened, region),
    )


@constraint(
    "HandlePose",
    world="kitchen",
    args=("drawer", "conf", "conf"),
    scale=0.003,
    tolerance=0.005,
)
def drawer_handle_pose(world: KitchenSession, drawer: str, q_closed, q_open) -> np.ndarray:
    """The exact-match variant of Handle: the sum of the hand's pose errors (m + 0.05 m/rad)
    from the handle's grip closed and pulled out."""
    closed, opened = world.handle_targets(drawer)
    return _fixed_target_error(world, q_closed, "cabinet", closed) + _fixed_target_error(
        world, q_open, "cabinet", opened
    )


@constraint(
    "Press",
    world="kitchen",
    args=("station", "button", "conf"),
    scale=0.002,
    tolerance=GRIP_EDGE,
    success=_press_success,
)
def press_button(world: KitchenSession, station: str, button: str, q) -> np.ndarray:
    """At the station, the hand pointing down over the button, its closed fingertips on the
    top face and sent PRESS_DEPTH into it (``press_height``): the use of the press's capture
    region (capture.py, ``HandRegion.of_button``, and of the 0.1 rad tilt; m, as Handle's)."""
    region = HandRegion.of_button(world.scene.buttons[button], world.arm.robot.gripper)
    return _region_value(world, q, station, world.button_target(button), region)


@constraint(
    "PressPose", world="kitchen", args=("station", "button", "conf"), scale=0.003, tolerance=0.005
)
def press_button_pose(world: KitchenSession, station: str, button: str, q) -> np.ndarray:
    """The exact-match variant of Press: the hand's pose error from the press (m)."""
    return _fixed_target_error(world, q, station, world.button_target(button))


# --- the cup: filling under the tap, pouring into the saucepan
FILL_RADIUS = 0.015  # m the cup's mouth may be off the spout's axis
FILL_GAP = (0.02, 0.10)  # m from the cup's rim up to the spout
UPRIGHT = 0.15  # rad the cup may lean while it fills
POUR_TILT = 1.6  # rad: the cup's axis past horizontal, the mouth pointing down
POUR_GAP = (0.03, 0.15)  # m from the saucepan's rim up to the cup's mouth
POUR_MARGIN = 0.03  # m the mouth stays inside the saucepan's walls


def _held_axis_mouth(world: KitchenSession, obj: str, q, g, station: str):
    """Axes (unit, world) and mouths (centres of the tops) of the object held at q with g."""
    position, rotation = world.arm.held_frames(obj, q, g, station)
    axis = rotation[:, :, 2]
    return axis, position + axis * world.movable(obj).height


def _band(x, low: float, high: float) -> np.ndarray:
    return np.maximum(0.0, low - x) + np.maximum(0.0, x - high)


@constraint(
    "Fill",
    world="kitchen",
    args=("station", "item", "grasp", "conf"),
    scale=0.003,
    tolerance=0.005,
)
def under_tap(world: KitchenSession, station: str, obj: str, g, q) -> np.ndarray:
    """At the station, the object held with g at q stands upright with its mouth under the
    tap's spout: off-axis distance beyond 1.5 cm, gap to the spout outside 2-10 cm and lean
    beyond 0.15 rad (5 cm per radian), summed (m)."""
    spout = np.array(world.scene.spout)
    axis, mouth = _held_axis_mouth(world, obj, q, g, station)
    lean = np.arccos(np.clip(axis[:, 2], -1.0, 1.0))
    return (
        np.maximum(0.0, np.linalg.norm(mouth[:, :2] - spout[:2], axis=1) - FILL_RADIUS)
        + _band(spout[2] - mouth[:, 2], *FILL_GAP)
        + ORIENTATION_WEIGHT * np.maximum(0.0, lean - UPRIGHT)
    )


@constraint(
    "Pour",
    world="kitchen",
    args=("station", "item", "grasp", "conf"),
    scale=0.003,
    tolerance=0.005,
)
def pour(world: KitchenSession, station: str, obj: str, g, q) -> np.ndarray:
    """At the station, the object held with g at q is tipped past horizontal (1.6 rad) with
    its mouth over the saucepan, inside its walls by 3 cm and 3-15 cm above its rim (m)."""
    pan = world.scene.containers["saucepan"]
    low, high, floor = container_floor(pan)
    rim = floor + pan.inner[2]
    axis, mouth = _held_axis_mouth(world, obj, q, g, station)
    tilt = np.arccos(np.clip(axis[:, 2], -1.0, 1.0))
    outside = np.maximum(0.0, low + POUR_MARGIN - mouth[:, :2]) + np.maximum(
        0.0, mouth[:, :2] - high + POUR_MARGIN
    )
    return (
        np.linalg.norm(outside, axis=1)
        + _band(mouth[:, 2] - rim, *POUR_GAP)
        + ORIENTATION_WEIGHT * np.maximum(0.0, POUR_TILT - tilt)
    )


# --- the tray: things stand on it and travel with it


@constraint(
    "OnTray", world="kitchen", args=("item", "pose", "item", "pose"), scale=0.002, tolerance=0.002
)
def on_tray(world: KitchenSession, obj: str, p, tray: str, pt) -> np.ndarray:
    """The object stands on the tray's floor at pose pt, its footprint inside the tray's
    load area (``Movable.load_disc``: clear of the rim and of the hand that holds it) (m)."""
    t, m = world.movable(tray), world.movable(obj)
    x, y, radius = t.load_disc()
    off_centre = np.linalg.norm(p[:, :2] - in_frame_of(pt, np.array([x, y])), axis=-1)
    inside = disc_placement_value(off_centre, radius - m.radius, PLACE_EDGE, PLACE_MARGIN)
    return inside + np.abs(p[:, 2] - (pt[:, 2] + t.load_height))


@constraint(
    "Moved",
    world="kitchen",
    args=("pose", "pose", "pose", "pose"),
    scale=0.002,
    tolerance=0.002,
)
def moved_with(world: KitchenSession, p2, p, pt, pt2) -> np.ndarray:
    """p2 is where an object standing at p on a tray at pt went when the tray moved to pt2
    (position error plus 5 cm per radian of yaw error, m)."""
    expected = carried_pose(p, pt, pt2)
    yaw = np.angle(np.exp(1j * (p2[:, 3] - expected[:, 3])))
    return np.linalg.norm(p2[:, :3] - expected[:, :3], axis=-1) + ORIENTATION_WEIGHT * np.abs(yaw)


# --- what a failed step must not be bound to again (execution/failures.py)
UNLIKE_SCALE = 0.02  # rad: a posture inside an exclusion's 0.1 rad weighs as a factor 5 scales off


@constraint("Unlike", world="kitchen", args=("conf", "failure"), scale=UNLIKE_SCALE)
def unlike(world: KitchenSession, q, failure: str) -> np.ndarray:
    """The posture q is none of those a failed step was bound to (``KitchenSession.exclude``):
    how far inside the nearest one's radius it is, on the joint it differs most by (rad)."""
    values, radius = world.excluded[failure]
    gap = np.max(np.abs(q[:, None, :] - values[None]), axis=2).min(axis=1)
    return np.maximum(radius - gap, 0.0)

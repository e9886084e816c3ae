"""What a pick tolerates: the capture region of the open gripper around an object (the
gripper's geometry is the robot's data, ``robots.spec.Gripper``; the numbers below are the
Panda's).

A pick closes the open fingers across the object (its body, or the handle of a carrier).
How far the hand may land from the grasp it was sent to and still hold the object follows
from the gripper's and the object's geometry (docs/noise.md, "Capture region"):

* along the fingers' closing axis, a pad lands on the object once the offset exceeds the
  open pad's distance from the centre (half the ``opening`` less ``pad_inset``) minus the object's
  half-width there: 40 - 1 - 35 = 4 mm each way for the pear and the cup;
* across it (the other horizontal axis), the pads meet a round body off its centre line and
  squeeze it out sideways once the contact normal at the pad's edge leans past the friction
  angle: r sin(atan mu) + the pad's half-width, 24.7 + 8.5 = 33 mm for the pear with mu = 1
  (measured: 32, benchmarks/capture.py); along a handle, its half length;
* vertically, the fingers must close within the object's graspable band of heights.

The margin of a pick is the distance from the hand's offset to the nearest edge of that
region (m, negative outside). The hand may also land turned: tilted off its approach axis up
to ``tilt`` (0.1 rad for a pick: every pick held turned ±0.1 rad about the hand's x and y,
and further up to where IK reached, 0.15-0.4; the one miss at 0.3 about x;
benchmarks/capture.py); twisted about the approach axis any amount where the fingers close
on a round body (the pear held at ±0.4 rad), but on a carrier's handle only up to ``twist``
= the tilt's 0.1 rad: the pads turn the handle, and the carrier with its load, into line with
them (a hand twisted 0.77 rad turned the tray 44° and threw the pear off its floor: simulate
serve-meal seed 0; between 0.1 and 0.77 rad not measured).

A drawer's handle bar and a button have regions of the same kind, a box in the hand's own
frame around the grasp point it was sent to (``HandRegion``; measured against physics by
``benchmarks/capture.py --target handle|tap|cook``, docs/noise.md):

* a handle, gripped with the hand's z towards the cabinet and the fingers closing vertically
  around the bar. The bar does not move, and the fingers close to the hand's centre line:
  on the closing axis (y) that line must cross the bar, its half-thickness each way (10 mm;
  measured 12) — the pear, pushed by the first finger to touch it, allows the whole
  clearance instead. Along the bar (x) its half length plus the pad's half-width, the
  pads' edges still on it (58.5 mm; measured 60). Along the approach (z): outwards until
  only half the fingertips' reach beyond the grasp point is over the bar, which the hand is
  sent HANDLE_DEPTH = 10 mm into (10 + 4.75 = 14.75 mm; measured 18); inwards until the palm
  meets the bar's end (PALM_DEPTH - 10 = 25 mm; further in, the guarded move stops there
  and the grip still takes);
* a button, pressed with the fingers closed and the hand pointing down, the grasp point sent
  where the closed fingertips are PRESS_DEPTH into the top face (``scene.press_height``; the
  Panda's grasp point at the top): the guarded move stops them on contact. Across, the
  fingertips' pad (its half-width) still on the top face; upwards, the fingertips' reach
  (a hand that ends higher never touches it); downwards, the whole driven approach.

A handle's grip took with the hand turned 0.4 rad about any of its axes (0.3 is the region's);
a press up to where IK reached, 0.1-0.4 rad (0.1 is the region's).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robots.spec import Gripper
from .approach import APPROACH
from .handle_sweep import HANDLE_TILT
from .scene import HANDLE_DEPTH, PRESS_DEPTH, Block, Movable

# rad the hand may tilt off its approach axis and the step still take (measured, above)
PICK_TILT = 0.1
PRESS_TILT = 0.1
# The hand's geometry along its z from the grasp point is the gripper's data
# (``Gripper.fingertip``, ``Gripper.palm_depth``): the Panda's fingertips reach 9.5 mm beyond
# it (a press sent 9 mm short of a button's top touches it, 10 mm short does not:
# benchmarks/capture.py --target tap; the finger meshes' bounding boxes, with Bullet's
# margin, say 11.2), its palm stands 35 mm back (the hand mesh's bounding box).


@dataclass(frozen=True)
class Capture:
    closing: float  # m each way along the closing axis before a pad lands on the object
    across: float  # m each way across it before the pads squeeze the object out
    band: tuple[float, float]  # heights (m, from the object's bottom) the fingers may close at
    tilt: float = PICK_TILT  # rad off the approach axis
    twist: float | None = None  # rad about it (None: any, a round body)

    @classmethod
    def of(cls, m: Movable, gripper: Gripper) -> Capture:
        """The region of ``gripper`` picking ``m``."""
        half = m.handle[1] / 2 if m.handle else m.radius
        across = (
            m.handle[0] / 2
            if m.handle
            else m.radius * np.sin(np.arctan(m.friction)) + gripper.pad_half_width
        )
        twist = PICK_TILT if m.handle else None
        closing = gripper.opening / 2 - gripper.pad_inset - half
        return cls(closing, float(across), m.grasp_band, PICK_TILT, twist)

    @property
    def centred(self) -> float:
        """The margin of a pick exactly on a grasp in the middle of the band: the most any
        pick of this object has."""
        return min(self.closing, self.across, (self.band[1] - self.band[0]) / 2)

    @staticmethod
    def axes(closing_axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The region's horizontal axes (N, 3, unit) for fingers closing along
        ``closing_axis`` (N, 3): the closing axis levelled, and the one across it."""
        horizontal = closing_axis.copy()
        horizontal[:, 2] = 0.0
        horizontal /= np.maximum(np.linalg.norm(horizontal, axis=1, keepdims=True), 1e-12)
        across = np.column_stack([-horizontal[:, 1], horizontal[:, 0], np.zeros(len(horizontal))])
        return horizontal, across

    def margin(self, offset: np.ndarray, closing_axis: np.ndarray, height: np.ndarray):
        """Margins (N,) of hands offset by ``offset`` (N, 3, world) from grasps at
        ``height`` (N,) whose fingers close along ``closing_axis`` (N, 3, unit)."""
        horizontal, across_axis = self.axes(closing_axis)
        along = np.abs(np.einsum("ni,ni->n", offset, horizontal))
        across = np.abs(np.einsum("ni,ni->n", offset, across_axis))
        reached = height + offset[:, 2]
        low, high = self.band
        return np.minimum.reduce(
            [self.closing - along, self.across - across, reached - low, high - reached]
        )


@dataclass(frozen=True)
class HandRegion:
    """A capture region as a box in the hand's frame around the grasp point it was sent to:
    how far (m) the hand may land off it along its x (across the closing axis), y (the
    closing axis) and z (the approach) and the grip still take — ``low`` (negative) and
    ``high`` per axis."""

    low: tuple[float, float, float]
    high: tuple[float, float, float]
    tilt: float  # rad the hand may tilt off its approach axis

    @classmethod
    def of_handle(cls, bar: tuple[float, float, float], gripper: Gripper) -> HandRegion:
        """A drawer's handle bar of full size ``bar`` (standoff, length, thickness; x, y, z
        of the world as the cabinet faces +x), gripped by ``gripper`` as
        ``KitchenSession.handle_targets`` sends the hand."""
        standoff, length, thickness = bar
        along = length / 2 + gripper.pad_half_width
        out = HANDLE_DEPTH + gripper.fingertip / 2
        deep = min(gripper.palm_depth, standoff) - HANDLE_DEPTH
        return cls((-along, -thickness / 2, -out), (along, thickness / 2, deep), HANDLE_TILT)

    @classmethod
    def of_button(cls, button: Block, gripper: Gripper) -> HandRegion:
        """A button pressed from above with ``gripper`` closed (``button_target``)."""
        pad = gripper.pad_half_width
        hx, hy = button.size[0] / 2 + pad, button.size[1] / 2 + pad
        low = (-hx, -hy, -PRESS_DEPTH)  # the fingertips sent PRESS_DEPTH in (``press_height``)
        return cls(low, (hx, hy, APPROACH), PRESS_TILT)

    @property
    def centred(self) -> float:
        """The margin of the hand exactly where it was sent."""
        return float(min(min(-lo, hi) for lo, hi in zip(self.low, self.high)))

    def margin(self, offset: np.ndarray) -> np.ndarray:
        """Margins (N,) of hands offset by ``offset`` (N, 3, in the hand's frame): the
        distance to the nearest face of the box, negative outside it."""
        low, high = np.asarray(self.low), np.asarray(self.high)
        return np.min(np.minimum(offset - low, high - offset), axis=1)


def twist(rotation: np.ndarray, target_r: np.ndarray) -> np.ndarray:
    """The angles (N,) the hands (``rotation``, (N, 3, 3)) are turned about their approach
    axes from their targets (``target_r``): between the closing axes, seen along the
    target's approach axis."""
    target = np.broadcast_to(target_r, rotation.shape)
    y = rotation[:, :, 1]
    along = np.einsum("ni,ni->n", y, target[:, :, 1])
    across = np.einsum("ni,ni->n", y, target[:, :, 0])
    return np.abs(np.arctan2(across, along))


def tilt(rotation: np.ndarray, target_r: np.ndarray) -> np.ndarray:
    """The angles (N,) between the hands' approach axes (the z columns of ``rotation``,
    (N, 3, 3)) and their targets' (``target_r``, (N, 3, 3) or (3, 3)); the turn about the
    axis does not count."""
    target_z = np.broadcast_to(target_r, rotation.shape)[:, :, 2]
    return np.arccos(np.clip(np.einsum("ni,ni->n", rotation[:, :, 2], target_z), -1.0, 1.0))


__all__ = ["Capture", "HandRegion", "tilt", "twist"]

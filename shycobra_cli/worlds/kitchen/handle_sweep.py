"""The hand against the drawers' handle bars along a motion.

The arm's sphere model lets the hand touch the handle bars: it grips them, and a grip sent
deep within its capture region puts the palm on the bar's end (9 mm into it in the model at
the region's inner edge). But only a hand oriented as a grip straddles a bar between its open
fingers. A hand turned about its approach axis, or tilted off it, by more than a grip may be
(HANDLE_TILT) sweeps its fingers through a bar it is at. Close-drawer's grip bound on the far
wrist branch — the same hand pose with joint 7 wrapped by 5.5 rad, which the straight
joint-space line between the two turns through — swept the open fingers 13-18 mm into the bar
of drawer 2 in the model and stopped on it in physics, 30-56 mm short, eleven times in a row
(retrieve, bench --seed 77 problem 3). A bar counts against such a hand as any box counts
against the arm (``bar_sweep``); against a hand turned as a grip it does not.

The two-finger hand is symmetric: turned by a half turn about its approach axis it grips a
bar as well (the fingers swapped), so the twist counts modulo π.
"""

from __future__ import annotations

import numpy as np

from .geometry import matrix_from_quaternion

# gripper axes in the world at a handle's grip: x → +y, y (finger travel) → +z, z (approach)
# → +x (``KitchenSession.handle_targets``)
HANDLE_GRASP = np.array([0.5, 0.5, 0.5, 0.5])
GRIP_ROTATION = matrix_from_quaternion(HANDLE_GRASP)
# rad the hand may tilt off a handle grip's approach axis and the grip still take (capture.py)
HANDLE_TILT = 0.3


def turned_from_grip(rotation: np.ndarray) -> np.ndarray:
    """How far (rad, (N,)) hands of world rotations (N, 3, 3) are turned from a handle grip:
    the larger of the tilt of their approach axes (z) and of the twist about it, the twist
    modulo a half turn (the fingers swapped grip as well)."""
    z, y = rotation[:, :, 2], rotation[:, :, 1]
    tilt = np.arccos(np.clip(z @ GRIP_ROTATION[:, 2], -1.0, 1.0))
    twist = np.abs(np.arctan2(y @ GRIP_ROTATION[:, 0], y @ GRIP_ROTATION[:, 1]))
    return np.maximum(tilt, np.minimum(twist, np.pi - twist))


def straddles(
    offset: np.ndarray, half: np.ndarray, turned: np.ndarray, pad_half_width: float
) -> np.ndarray:
    """Whether hands straddle a bar (N,): turned as a grip (``turned`` ≤ HANDLE_TILT) with
    the grasp point's ``offset`` (N, 3) from the bar's centre, in the bar's axes (standoff,
    length, thickness; ``half`` its half extents), within the bar's length (and the pads'
    half width, ``Gripper.pad_half_width``, beyond its ends, as the grip's capture region)
    and thickness — the bar
    between the open fingers, however far along the approach axis."""
    along = np.abs(offset[:, 1]) <= half[1] + pad_half_width
    across = along & (np.abs(offset[:, 2]) <= half[2])
    return across & (turned <= HANDLE_TILT)


__all__ = [
    "GRIP_ROTATION",
    "HANDLE_GRASP",
    "HANDLE_TILT",
    "straddles",
    "turned_from_grip",
]

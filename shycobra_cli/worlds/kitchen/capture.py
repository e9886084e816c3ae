"""What a pick tolerates: the capture region of the open Panda gripper around an object.

A pick closes the open fingers across the object (its body, or the handle of a carrier).
How far the hand may land from the grasp it was sent to and still hold the object follows
from the gripper's and the object's geometry (docs/noise.md, "Capture region"):

* along the fingers' closing axis, a pad lands on the object once the offset exceeds the
  open pad's distance from the centre (``OPEN`` less ``PAD_INSET``) minus the object's
  half-width there: 40 - 1 - 35 = 4 mm each way for the pear and the cup;
* across it (the other horizontal axis), the pads meet a round body off its centre line and
  squeeze it out sideways once the contact normal at the pad's edge leans past the friction
  angle: r sin(atan mu) + the pad's half-width, 24.7 + 8.5 = 33 mm for the pear with mu = 1
  (measured: 32, benchmarks/capture.py); along a handle, its half length;
* vertically, the fingers must close within the object's graspable band of heights.

The margin of a pick is the distance from the hand's offset to the nearest edge of that
region (m, negative outside).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arm import OPEN
from .scene import PAD_INSET, Movable

PAD_HALF_WIDTH = 0.0085  # m: a Panda finger's pad is 17 mm wide at its tip (its mesh)


@dataclass(frozen=True)
class Capture:
    closing: float  # m each way along the closing axis before a pad lands on the object
    across: float  # m each way across it before the pads squeeze the object out
    band: tuple[float, float]  # heights (m, from the object's bottom) the fingers may close at

    @classmethod
    def of(cls, m: Movable) -> Capture:
        half = m.handle[1] / 2 if m.handle else m.radius
        across = (
            m.handle[0] / 2
            if m.handle
            else m.radius * np.sin(np.arctan(m.friction)) + PAD_HALF_WIDTH
        )
        return cls(OPEN - PAD_INSET - half, float(across), m.grasp_band)

    @property
    def centred(self) -> float:
        """The margin of a pick exactly on a grasp in the middle of the band: the most any
        pick of this object has."""
        return min(self.closing, self.across, (self.band[1] - self.band[0]) / 2)

    def margin(self, offset: np.ndarray, closing_axis: np.ndarray, height: np.ndarray):
        """Margins (N,) of hands offset by ``offset`` (N, 3, world) from grasps at
        ``height`` (N,) whose fingers close along ``closing_axis`` (N, 3, unit)."""
        horizontal = closing_axis.copy()
        horizontal[:, 2] = 0.0
        horizontal /= np.maximum(np.linalg.norm(horizontal, axis=1, keepdims=True), 1e-12)
        across_axis = np.column_stack([-horizontal[:, 1], horizontal[:, 0], np.zeros(len(height))])
        along = np.abs(np.einsum("ni,ni->n", offset, horizontal))
        across = np.abs(np.einsum("ni,ni->n", offset, across_axis))
        reached = height + offset[:, 2]
        low, high = self.band
        return np.minimum.reduce(
            [self.closing - along, self.across - across, reached - low, high - reached]
        )


__all__ = ["Capture"]

"""Pose arithmetic and containment tests of the kitchen, vectorized with numpy."""

from __future__ import annotations

import numpy as np

from .scene import Block, Container


def inside_violation(
    p: np.ndarray, low: np.ndarray, high: np.ndarray, z: float, radius: float
) -> np.ndarray:
    """Distance (m) of bottom-centre poses ``p`` (M, 3) from resting at height z with the
    whole footprint inside the box [low, high] shrunk by the radius."""
    lo, hi = low + radius, np.maximum(high - radius, low + radius)
    out = np.maximum(0.0, lo - p[:, :2]) + np.maximum(0.0, p[:, :2] - hi)
    return np.linalg.norm(out, axis=-1) + np.abs(p[:, 2] - z)


def container_floor(c: Container) -> tuple[np.ndarray, np.ndarray, float]:
    x, y, z = c.floor
    w, d, _ = c.inner
    return np.array([x - w / 2, y - d / 2]), np.array([x + w / 2, y + d / 2]), z


def surface_top(b: Block) -> tuple[np.ndarray, np.ndarray, float]:
    low, high = b.xy_bounds()
    return low, high, b.top

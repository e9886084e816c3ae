"""Pose arithmetic and containment tests of the kitchen, vectorized with numpy."""

from __future__ import annotations

import numpy as np

from .builder import container_parts  # noqa: F401  (re-exported for tests)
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


def joint_path(
    q0: np.ndarray, traj: np.ndarray, q1: np.ndarray, per_segment: int = 2
) -> np.ndarray:
    """(M, S, 7): q0, the via points (offsets from the straight line), q1, with per_segment
    states on every segment."""
    m = q0.shape[0]
    offsets = traj.reshape(m, -1, q0.shape[1])
    k = offsets.shape[1]
    s = (np.arange(1, k + 1) / (k + 1))[None, :, None]
    knots = np.concatenate(
        [q0[:, None], q0[:, None] + s * (q1 - q0)[:, None] + offsets, q1[:, None]], axis=1
    )
    f = np.linspace(0.0, 1.0, per_segment, endpoint=False)[None, None, :, None]
    seg = knots[:, :-1, None] + f * (knots[:, 1:, None] - knots[:, :-1, None])
    return np.concatenate([seg.reshape(m, -1, q0.shape[1]), q1[:, None]], axis=1)


def path_length(points: np.ndarray) -> np.ndarray:
    return np.sum(np.linalg.norm(np.diff(points, axis=1), axis=-1), axis=1)

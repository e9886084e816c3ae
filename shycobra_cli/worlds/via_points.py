"""The trajectory encoding both worlds use: k via points stored as offsets from the straight
joint-space line between a motion's end configurations (evenly spaced), so a detour keeps its
shape when its ends move. Pure numpy; rows are samples."""

from __future__ import annotations

import numpy as np


def straight_line(q0: np.ndarray, q1: np.ndarray, k: int) -> np.ndarray:
    """The k evenly spaced interior points of the lines q0 → q1: ``(M, k, d)`` for (M, d)
    ends, ``(k, d)`` for (d,) ends."""
    s = np.arange(1, k + 1) / (k + 1)
    return q0[..., None, :] + s[:, None] * (q1 - q0)[..., None, :]


def knots(q0: np.ndarray, traj: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """The polyline ``(M, k + 2, d)``: q0, the k via points, q1."""
    m, d = q0.shape
    offsets = traj.reshape(m, -1, d)
    via = straight_line(q0, q1, offsets.shape[1]) + offsets
    return np.concatenate([q0[:, None], via, q1[:, None]], axis=1)


def dense_path(q0: np.ndarray, traj: np.ndarray, q1: np.ndarray, per_segment: int) -> np.ndarray:
    """The polyline sampled with ``per_segment`` states on every segment, q1 last: (M, S, d)."""
    k = knots(q0, traj, q1)
    f = np.linspace(0.0, 1.0, per_segment, endpoint=False)[None, None, :, None]
    seg = k[:, :-1, None] + f * (k[:, 1:, None] - k[:, :-1, None])
    return np.concatenate([seg.reshape(len(q0), -1, q0.shape[1]), q1[:, None]], axis=1)


def path_length(points: np.ndarray) -> np.ndarray:
    """Length of each polyline ``(M, S, d)``."""
    return np.sum(np.linalg.norm(np.diff(points, axis=1), axis=-1), axis=1)

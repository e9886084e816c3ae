"""Vectorized kinematics and distances of the planar 2-link arm."""

from __future__ import annotations

import numpy as np

from .world import Arm


def forward(arm: Arm, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Elbow and end-effector positions, each ``q.shape[:-1] + (2,)``."""
    a1 = q[..., 0]
    a12 = a1 + q[..., 1]
    elbow = arm.base + arm.links[0] * np.stack([np.cos(a1), np.sin(a1)], axis=-1)
    hand = elbow + arm.links[1] * np.stack([np.cos(a12), np.sin(a12)], axis=-1)
    return elbow, hand


def inverse(arm: Arm, target: np.ndarray, elbow_sign: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Analytic IK for ``(n, 2)`` targets; returns ``(q, reachable)``. Unreachable targets get the
    configuration pointing at them with the arm stretched or folded as far as it goes."""
    l1, l2 = arm.links
    d = target - arm.base
    r2 = np.sum(d * d, axis=-1)
    c2 = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    reachable = np.abs(c2) <= 1.0
    q2 = elbow_sign * np.arccos(np.clip(c2, -1.0, 1.0))
    q1 = np.arctan2(d[:, 1], d[:, 0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    q1 = (q1 + np.pi) % (2 * np.pi) - np.pi
    return np.stack([q1, q2], axis=-1), reachable


def knots(q0: np.ndarray, traj: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Joint-space polyline ``(M, k + 2, 2)``: q0, the k via points, q1. A trajectory holds the
    via points as offsets from the straight joint-space line (evenly spaced), so a detour keeps
    its shape when its end configurations move."""
    m = q0.shape[0]
    offsets = traj.reshape(m, -1, 2)
    k = offsets.shape[1]
    s = (np.arange(1, k + 1) / (k + 1))[None, :, None]
    via = q0[:, None, :] + s * (q1 - q0)[:, None, :] + offsets
    return np.concatenate([q0[:, None, :], via, q1[:, None, :]], axis=1)


def path(q0: np.ndarray, traj: np.ndarray, q1: np.ndarray, per_segment: int = 6) -> np.ndarray:
    """The polyline of ``knots`` sampled densely: ``(M, S, 2)``."""
    m = q0.shape[0]
    knots_ = knots(q0, traj, q1)
    s = np.linspace(0.0, 1.0, per_segment, endpoint=False)[None, None, :, None]
    seg = knots_[:, :-1, None, :] + s * (knots_[:, 1:, None, :] - knots_[:, :-1, None, :])
    return np.concatenate([seg.reshape(m, -1, 2), q1[:, None, :]], axis=1)


def segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` (P, 2) to segments ``a→b`` (..., 2): ``(..., P)``."""
    ab = (b - a)[..., None, :]
    ap = p - a[..., None, :]
    t = np.clip(np.sum(ap * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-12), 0.0, 1.0)
    closest = a[..., None, :] + t[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1)


def path_length(points: np.ndarray) -> np.ndarray:
    return np.sum(np.linalg.norm(np.diff(points, axis=1), axis=-1), axis=1)

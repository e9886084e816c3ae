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


def segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` (P, 2) to segments ``a→b`` (..., 2): ``(..., P)``."""
    ab = (b - a)[..., None, :]
    ap = p - a[..., None, :]
    t = np.clip(np.sum(ap * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-12), 0.0, 1.0)
    closest = a[..., None, :] + t[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1)

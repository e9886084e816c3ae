"""Inverse kinematics for whole batches: damped least squares over N targets × K starts at
once, joint limits respected (each step clipped into them), every answer verified by the
same forward kinematics that computed it.

The error of a solution is the metric the kitchen's constraints score a pose with: position
error (m) plus ``orientation_weight`` m per radian of orientation error."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import Chain

ORIENTATION_WEIGHT = 0.05  # m per radian


@dataclass(frozen=True)
class IKResult:
    """``q`` (N, K, dof) the solution from each start, ``error`` (N, K) its pose error."""

    q: np.ndarray
    error: np.ndarray


def rotation_log(r: np.ndarray) -> np.ndarray:
    """(…, 3) rotation vectors (axis × angle) of (…, 3, 3) rotations; exact up to π."""
    cos = np.clip((np.trace(r, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    vee = np.stack(
        [r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]],
        axis=-1,
    )
    sin = np.sin(angle)
    small = sin < 1e-6
    scale = np.where(small, 0.5, angle / (2.0 * np.where(small, 1.0, sin)))
    out = vee * scale[..., None]
    near_pi = small & (cos < 0)
    if np.any(near_pi):  # angle ≈ π: the axis from the diagonal of (R + I) / 2
        rp = r[near_pi]
        d = np.sqrt(np.clip((np.diagonal(rp, axis1=-2, axis2=-1) + 1.0) / 2.0, 0.0, None))
        i = np.argmax(d, axis=-1)
        axis = (rp[np.arange(len(rp)), :, i] + rp[np.arange(len(rp)), i, :]) / 2.0
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        out[near_pi] = axis * np.pi
    return out


def pose_error(
    position: np.ndarray,
    rotation: np.ndarray,
    target_p: np.ndarray,
    target_r: np.ndarray,
    orientation_weight: float = ORIENTATION_WEIGHT,
) -> np.ndarray:
    """Position error plus ``orientation_weight`` × the angle between the rotations."""
    rel = np.einsum("...ji,...jk->...ik", rotation, target_r)
    cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    return np.linalg.norm(position - target_p, axis=-1) + orientation_weight * np.arccos(cos)


def _step(jac: np.ndarray, err: np.ndarray, damped: np.ndarray) -> np.ndarray:
    """Damped least squares: Jᵀ (J Jᵀ + λ² I)⁻¹ e for each row."""
    jjt = jac @ np.swapaxes(jac, 1, 2) + damped
    return np.einsum("nji,nj->ni", jac, np.linalg.solve(jjt, err[..., None])[..., 0])


def solve(
    chain: Chain,
    link: int,
    target_p: np.ndarray,
    target_r: np.ndarray,
    starts: np.ndarray,
    iterations: int = 60,
    damping: float = 0.02,
    step: float = 0.4,
    tolerance: float = 1e-4,
) -> IKResult:
    """Move ``link``'s origin to targets (N, 3) / (N, 3, 3) (root frame) from starts (N, K,
    dof) or (K, dof), all N × K problems in each iteration; a problem stops moving once its
    error is below ``tolerance``. ``step`` caps a joint's change per iteration (rad)."""
    n = len(target_p)
    starts = np.asarray(starts, dtype=float)
    if starts.ndim == 2:
        starts = np.broadcast_to(starts, (n, *starts.shape))
    k, dof = starts.shape[1], starts.shape[2]
    lower, upper = chain.lower, chain.upper
    q = np.clip(starts.reshape(n * k, dof), lower, upper)
    tp = np.repeat(target_p, k, axis=0)
    tr = np.repeat(target_r, k, axis=0)
    active = np.arange(n * k)
    eye = damping**2 * np.eye(6)
    for _ in range(iterations):
        frames = chain.forward(q[active])
        rot, pos = frames.link(link)
        err = np.concatenate(
            [tp[active] - pos, rotation_log(tr[active] @ np.swapaxes(rot, -1, -2))], axis=1
        )
        done = pose_error(pos, rot, tp[active], tr[active]) < tolerance
        if np.all(done):
            break
        keep = ~done
        active, err = active[keep], err[keep]
        jac = chain.jacobian(frames, link)[keep]
        dq = _step(jac, err, eye)
        # a joint at its limit that the step pushes further out is held there: its column
        # is dropped and the others take up its share (else the clip stalls at the limit)
        at = q[active]
        pinned = ((at <= lower + 1e-9) & (dq < 0)) | ((at >= upper - 1e-9) & (dq > 0))
        rows = np.flatnonzero(pinned.any(axis=1))
        if len(rows):
            free = jac[rows] * ~pinned[rows][:, None, :]
            dq[rows] = _step(free, err[rows], eye)
        dq = np.clip(dq, -step, step)
        q[active] = np.clip(at + dq, lower, upper)
    rot, pos = chain.forward(q).link(link)
    error = pose_error(pos, rot, tp, tr)
    return IKResult(q.reshape(n, k, dof), error.reshape(n, k))


__all__ = ["ORIENTATION_WEIGHT", "IKResult", "pose_error", "rotation_log", "solve"]

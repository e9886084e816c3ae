"""Inverse kinematics for whole batches: damped least squares over N targets × K starts at
once, joint limits respected (each step clipped into them), every answer verified by the
same forward kinematics that computed it.

The error of a solution is the metric the kitchen's constraints score a pose with: position
error (m) plus ``orientation_weight`` m per radian of orientation error."""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .kernels import PRISMATIC, chain_arrays, forward, kernel_array
from .kinematics import Chain

ORIENTATION_WEIGHT = 0.05  # m per radian
# A start whose error changes by less than STALL for STALL_STEPS iterations in a row sits at a
# fixed point of the iteration (a joint limit, a singularity, an unreachable target): it is
# stopped there. On every IK problem of a cook and a serve-meal plan (30 000 starts) no start
# that would have converged was stopped, a stopped start's error was within 3.4e-7 of where
# 60 iterations leave it, and the starts ran 21-24 % fewer iterations (failed starts are
# 84 % of them).
STALL = 1e-8
STALL_STEPS = 3


@dataclass(frozen=True)
class IKResult:
    """``q`` (N, K, dof) the solution from each start, ``error`` (N, K) its pose error."""

    q: np.ndarray
    error: np.ndarray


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
    stall: float = STALL,
    tool: np.ndarray | None = None,
) -> IKResult:
    """Move the point ``tool`` (3,) of ``link``'s frame (None: its origin) to targets (N, 3) / (N, 3, 3) (root frame) from starts (N, K,
    dof) or (K, dof): each of the N × K problems iterates until its error is below
    ``tolerance`` (or ``iterations`` steps, or it changed by less than ``stall`` for
    STALL_STEPS iterations in a row: stuck; 0 never stops a start early). ``step`` caps a joint's change per iteration
    (rad); a joint at its limit that a step would push further out is held there and the
    others take up its share (else the clip stalls at the limit)."""
    n = len(target_p)
    starts = np.asarray(starts, dtype=float)
    if starts.ndim == 2:
        starts = np.broadcast_to(starts, (n, *starts.shape))
    q, error = _dls(
        kernel_array(target_p),
        kernel_array(target_r),
        kernel_array(starts),
        *chain_arrays(chain),
        np.array(chain.active, dtype=np.int64),
        link + 1,
        kernel_array(np.zeros(3) if tool is None else tool),
        chain.lower,
        chain.upper,
        iterations,
        damping,
        step,
        tolerance,
        ORIENTATION_WEIGHT,
        stall,
        STALL_STEPS,
    )
    return IKResult(q, error)


def nearest_turns(q: np.ndarray, reference: np.ndarray, chain: Chain) -> np.ndarray:
    """``q`` (..., dof) with each revolute joint whose limits span more than a full turn
    moved by whole turns to its value nearest ``reference`` (broadcast to q) within the
    limits: the same pose, reached without a needless turn (an xArm's ±2π joints: IK from a
    random start landed 2π from home and the straight line back swept a full turn)."""
    joints = [chain.description.joints[i] for i in chain.active]
    wide = np.array([j.kind != "prismatic" for j in joints]) & (
        chain.upper - chain.lower > 2 * np.pi
    )
    if not wide.any():
        return q
    shifted = q + 2 * np.pi * np.round((reference - q) / (2 * np.pi))
    inside = (shifted >= chain.lower) & (shifted <= chain.upper)
    return np.where(wide & inside, shifted, q)


@numba.njit(cache=True)
def _rotation_error(target, tip, out) -> float:
    """Rotation vector of target · tipᵀ into out; returns its angle."""
    r = np.empty((3, 3))
    for x in range(3):
        for y in range(3):
            r[x, y] = target[x, 0] * tip[y, 0] + target[x, 1] * tip[y, 1] + target[x, 2] * tip[y, 2]
    cos = min(1.0, max(-1.0, (r[0, 0] + r[1, 1] + r[2, 2] - 1.0) / 2.0))
    angle = np.arccos(cos)
    sin = np.sin(angle)
    vx, vy, vz = r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]
    if sin > 1e-6:
        scale = angle / (2.0 * sin)
        out[0], out[1], out[2] = vx * scale, vy * scale, vz * scale
    elif cos > 0.0:
        out[0], out[1], out[2] = vx / 2.0, vy / 2.0, vz / 2.0
    else:  # about π: the axis from the diagonal of (R + I) / 2
        i = 0
        for d in range(1, 3):
            if r[d, d] > r[i, i]:
                i = d
        a = np.sqrt(max(0.0, (r[i, i] + 1.0) / 2.0))
        for d in range(3):
            out[d] = np.pi * (a if d == i else (r[i, d] + r[d, i]) / (4.0 * a))
    return angle


@numba.njit(cache=True)
def _damped_step(jac, err, damping, use, dq) -> None:
    """dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e over the joints ``use`` marks (Cholesky of the 6 × 6)."""
    dof = jac.shape[1]
    a = np.empty((6, 6))
    for x in range(6):
        for y in range(6):
            v = damping * damping if x == y else 0.0
            for c in range(dof):
                if use[c]:
                    v += jac[x, c] * jac[y, c]
            a[x, y] = v
    chol = np.zeros((6, 6))
    for x in range(6):
        for y in range(x + 1):
            v = a[x, y]
            for z in range(y):
                v -= chol[x, z] * chol[y, z]
            chol[x, y] = np.sqrt(max(v, 1e-18)) if x == y else v / chol[y, y]
    y_ = np.empty(6)
    for x in range(6):
        v = err[x]
        for z in range(x):
            v -= chol[x, z] * y_[z]
        y_[x] = v / chol[x, x]
    for x in range(5, -1, -1):
        v = y_[x]
        for z in range(x + 1, 6):
            v -= chol[z, x] * y_[z]
        y_[x] = v / chol[x, x]
    for c in range(dof):
        v = 0.0
        if use[c]:
            for x in range(6):
                v += jac[x, c] * y_[x]
        dq[c] = v


@numba.njit(cache=True)
def _dls(
    target_p, target_r, starts, origin_r, origin_t, axis, kind, parent, column, value, active,
    tip, tool, lower, upper, iterations, damping, step, tolerance, weight, stall, stall_steps,
):  # fmt: skip
    n, k, dof = starts.shape
    n_links = origin_r.shape[0] + 1
    out_q = np.empty((n, k, dof))
    out_e = np.empty((n, k))
    lr = np.empty((n_links, 3, 3))
    lp = np.empty((n_links, 3))
    m = np.empty((3, 3))
    rj = np.empty((3, 3))
    jac = np.empty((6, dof))
    err = np.empty(6)
    dq = np.empty(dof)
    use = np.ones(dof, dtype=np.bool_)
    q = np.empty(dof)
    ax = np.empty(3)
    tp = np.empty(3)  # the tool point (root frame)
    for i in range(n):
        for s in range(k):
            for c in range(dof):
                q[c] = min(upper[c], max(lower[c], starts[i, s, c]))
            e, previous, still = np.inf, np.inf, 0
            for it in range(iterations + 1):
                forward(q, origin_r, origin_t, axis, kind, parent, column, value, lr, lp, m, rj)
                for x in range(3):
                    tp[x] = lp[tip, x] + (
                        lr[tip, x, 0] * tool[0] + lr[tip, x, 1] * tool[1] + lr[tip, x, 2] * tool[2]
                    )
                    err[x] = target_p[i, x] - tp[x]
                angle = _rotation_error(target_r[i], lr[tip], err[3:])
                e = np.sqrt(err[0] ** 2 + err[1] ** 2 + err[2] ** 2) + weight * angle
                if e < tolerance or it == iterations:
                    break
                still = still + 1 if abs(e - previous) < stall else 0
                if still >= stall_steps:
                    break
                previous = e
                for c in range(dof):
                    j = active[c]
                    for x in range(3):
                        ax[x] = (
                            lr[j + 1, x, 0] * axis[j, 0]
                            + lr[j + 1, x, 1] * axis[j, 1]
                            + lr[j + 1, x, 2] * axis[j, 2]
                        )
                    if kind[j] == PRISMATIC:
                        for x in range(3):
                            jac[x, c], jac[x + 3, c] = ax[x], 0.0
                    else:
                        dx = tp[0] - lp[j + 1, 0]
                        dy = tp[1] - lp[j + 1, 1]
                        dz = tp[2] - lp[j + 1, 2]
                        jac[0, c] = ax[1] * dz - ax[2] * dy
                        jac[1, c] = ax[2] * dx - ax[0] * dz
                        jac[2, c] = ax[0] * dy - ax[1] * dx
                        for x in range(3):
                            jac[x + 3, c] = ax[x]
                for c in range(dof):
                    use[c] = True
                _damped_step(jac, err, damping, use, dq)
                again = False
                for c in range(dof):
                    if (q[c] <= lower[c] + 1e-9 and dq[c] < 0) or (
                        q[c] >= upper[c] - 1e-9 and dq[c] > 0
                    ):
                        use[c] = False
                        again = True
                if again:
                    _damped_step(jac, err, damping, use, dq)
                for c in range(dof):
                    q[c] = min(upper[c], max(lower[c], q[c] + min(step, max(-step, dq[c]))))
            out_q[i, s] = q
            out_e[i, s] = e
    return out_q, out_e


__all__ = ["ORIENTATION_WEIGHT", "IKResult", "nearest_turns", "pose_error", "solve"]

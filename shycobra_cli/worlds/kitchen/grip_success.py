"""The probability that a pick's grip takes, to first order in the noise: Grip's ``success``
(and Handle's and Press's: the hand in a box around a fixed target, ``region_success``).

The hand lands off the grasp it was sent to by J_q ε_q − J_p ε_p: ε_q the joint noise (each
motion's, N(0, δc²) a joint), J_q the arm's Jacobian at the grasp posture, ε_p the error of
the believed pose (its covariance, all particles'), J_p how the grasp point moves with the
object. The grip takes when that offset stays inside the capture region (capture.py) and the
hand's tilt, and on a carrier's handle its twist, inside their allowances: the Gaussian's
mass there, the axes' marginal masses multiplied (``worlds/gaussian_mass``). This is what
the J sub-samples of the joint noise estimated, without their sampling error: with J = 16
fixed draws the inference chose grasps that happened to suit the draws.
"""

from __future__ import annotations

import numpy as np

from ...plugins import Spread
from ..gaussian_mass import axis_std, box_mass, interval_mass, propagated
from .capture import Capture, HandRegion, tilt, twist
from .geometry import matrix_from_quaternion
from .session import KitchenSession

STEP = 1e-6  # rad, m: the finite differences' step (the FK is float64; errors ~1e-10)


def _stencil(x: np.ndarray) -> np.ndarray:
    """Each row of x (N, d) and its d forward-shifted copies, (N, d + 1, d)."""
    shifted = np.repeat(x[:, None, :], x.shape[1] + 1, axis=1)
    shifted[:, 1:, :] += STEP * np.eye(x.shape[1])[None]
    return shifted


def tcp_jacobians(world: KitchenSession, q: np.ndarray, station: str):
    """The grasp point's positional and rotational Jacobians (N, 3, n) at postures q (N, n),
    in the world frame, by forward differences of the batched forward kinematics."""
    n, dof = q.shape
    position, rotation = world.arm.tcp(_stencil(q).reshape(-1, dof), station)
    position = position.reshape(n, dof + 1, 3)
    rotation = rotation.reshape(n, dof + 1, 3, 3)
    linear = np.swapaxes(position[:, 1:] - position[:, :1], 1, 2) / STEP
    turn = rotation[:, 1:] @ np.swapaxes(rotation[:, :1], 2, 3)  # R(q + h e_k) R(q)ᵀ
    omega = 0.5 * np.stack(
        [
            turn[..., 2, 1] - turn[..., 1, 2],
            turn[..., 0, 2] - turn[..., 2, 0],
            turn[..., 1, 0] - turn[..., 0, 1],
        ],
        axis=-1,
    )
    return linear, np.swapaxes(omega, 1, 2) / STEP, position[:, 0], rotation[:, 0]


def target_jacobian(world: KitchenSession, obj: str, p: np.ndarray, g: np.ndarray):
    """How the grasp point (N, 3) moves with the object's pose p (N, 4): (N, 3, 4)."""
    n, d = p.shape
    points, _ = world.arm.tcp_targets(obj, _stencil(p).reshape(-1, d), np.repeat(g, d + 1, axis=0))
    points = points.reshape(n, d + 1, 3)
    return np.swapaxes(points[:, 1:] - points[:, :1], 1, 2) / STEP


def _tilt_mass(angle: np.ndarray, std: np.ndarray, limit: float) -> np.ndarray:
    """P(the tilt stays within ``limit``): the planned ``angle`` moved by a normal of ``std``
    along it, and one of the same std across it (a square inscribing the disc, to first
    order)."""
    return interval_mass(angle, std, -limit, limit) * interval_mass(0.0, std, -limit, limit)


def grip_success(world: KitchenSession, station: str, obj: str, q, p, g, *, spread: Spread):
    """The probability (N,) that the pick at q of the object believed at p with grasp g
    takes, its arguments scattered as ``spread`` says (q is the 3rd, p the 4th)."""
    linear, angular, position, rotation = tcp_jacobians(world, q, station)
    target_p, target_r = world.arm.tcp_targets(obj, p, g)
    cov_q = spread.of(2, q.shape[1])
    cov = propagated(linear, cov_q) + propagated(
        target_jacobian(world, obj, p, g), spread.of(3, p.shape[1])
    )
    cov_turn = propagated(angular, cov_q)
    capture = Capture.of(world.movable(obj), world.arm.robot.gripper)
    offset = position - target_p
    closing, across = capture.axes(
        rotation[:, :, 1] if capture.twist is None else target_r[:, :, 1]
    )
    up = np.tile([0.0, 0.0, 1.0], (len(q), 1))
    low, high = capture.band
    mass = (
        interval_mass(
            np.einsum("ni,ni->n", offset, closing),
            axis_std(cov, closing),
            -capture.closing,
            capture.closing,
        )
        * interval_mass(
            np.einsum("ni,ni->n", offset, across),
            axis_std(cov, across),
            -capture.across,
            capture.across,
        )
        * interval_mass(g[:, 1] + offset[:, 2], axis_std(cov, up), low, high)
    )
    # tilt: the turn about the two axes across the hand's approach axis, each one's std
    approach = rotation[:, :, 2]
    mass = mass * _tilt_mass(tilt(rotation, target_r), _tilt_std(cov_turn, approach), capture.tilt)
    if capture.twist is not None:  # a carrier's handle: its twist about the approach axis
        mass = mass * interval_mass(
            twist(rotation, target_r), axis_std(cov_turn, approach), -capture.twist, capture.twist
        )
    return mass


def _tilt_std(cov_turn: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """The std (N,) of the turn about each of the two axes across ``approach`` (N, 3)."""
    across = np.trace(cov_turn, axis1=1, axis2=2) - np.square(axis_std(cov_turn, approach))
    return np.sqrt(np.maximum(across, 0.0) / 2)


def region_success(
    world: KitchenSession, q, station: str, target, region: HandRegion, cov_q: np.ndarray
) -> np.ndarray:
    """The probability (N,) that the hand sent to postures q lands in ``region`` (a box in
    the frame of the fixed (position, quaternion) ``target``) and within its tilt, q
    scattered by ``cov_q`` (n, n)."""
    linear, angular, position, rotation = tcp_jacobians(world, q, station)
    target_p, quaternion = target
    target_r = matrix_from_quaternion(quaternion)
    offset = (position - target_p) @ target_r  # in the target's frame
    cov = target_r.T @ propagated(linear, cov_q) @ target_r
    cov_turn = propagated(angular, cov_q)
    mass = box_mass(offset, cov, region.low, region.high)
    angle = tilt(rotation, target_r)
    return mass * _tilt_mass(angle, _tilt_std(cov_turn, rotation[:, :, 2]), region.tilt)


__all__ = ["grip_success", "region_success", "target_jacobian", "tcp_jacobians"]

"""Where the held object sits in the hand, as the robot sees it, and a placement corrected
for it (docs/noise.md, "Placing what the hand holds").

A pick that holds may hold the object off its grasp: the fingers close on a pear's side
when the hand came down beside its axis — along the pads the capture region is several
centimetres wide — and the object stays where they pinched it (simulate seed 0, session
11: a saucepan pick held the pear 28 mm off along the pads; put on the tray by its planned
grasp, it landed 34 mm outside the load area, where no fact of the domain describes it).
A grasp parameter is (yaw, height): it cannot say that. So before a placement the robot
looks at what it holds — the camera's perception of the object, with its noise — and
compares it with where the planned grasp puts it from the hand it believes it has (the
commanded configuration; its joints' noise is unknown to it). When the two differ by more
than that noise explains (the horizontal offset's squared whitened distance beyond the
chi-square 99.9 % point), the hand's target at the placement is moved by the offset seen,
in the hand's frame carried to the placement, horizontally (the descent is guarded: a
height that is off stops on the surface), and IK finds the configuration for it near the
planned one. Engine-free: the robot model's batched kinematics and IK."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..via_points import dense_path

if TYPE_CHECKING:
    from .arm import KitchenArm

# the chi-square distribution's 99.9 % point for 2 degrees of freedom (the offset's x, y):
# a horizontal offset this unlikely under the noise of the look and of the joints is real
BEYOND_NOISE = 13.82
JACOBIAN_STEP = 1e-5  # rad, the finite difference of the hand's position Jacobian
REPEATABILITY = 1e-4  # m: the Panda's repeatability, the floor of the hand's noise (noise.py)
IK_TOLERANCE = 0.002  # m (+ 0.05 m/rad): the corrected hand as exactly as the arm's IK gets


@dataclass(frozen=True)
class InHandOffset:
    offset: np.ndarray  # (3,) m: the object seen vs where the grasp puts it, hand's frame
    distance2: float  # the horizontal offset's squared whitened distance (chi-square, 2 dof)

    @property
    def real(self) -> bool:
        """The offset is beyond what the look's and the joints' noise explain."""
        return self.distance2 > BEYOND_NOISE


def in_hand_offset(
    arm: KitchenArm,
    station: str,
    obj: str,
    q: np.ndarray,
    g: np.ndarray,
    seen: np.ndarray,
    seen_covariance: np.ndarray,
    joint_std: float,
) -> InHandOffset:
    """The held object's offset from its grasp g: ``seen`` (its perceived bottom centre,
    world, with ``seen_covariance``) against where the grasp puts it with the arm believed
    at q; its noise adds the hand's, joint noise of ``joint_std`` rad through the arm's
    position Jacobian at q."""
    q = np.asarray(q, float)
    expected, _ = arm.held_frames(obj, q[None], np.asarray(g, float)[None], station)
    hand_p, hand_r = arm.tcp(q[None], station)
    d = np.asarray(seen[:3], float) - expected[0]
    steps = q + JACOBIAN_STEP * np.eye(len(q))
    jacobian = (arm.tcp(steps, station)[0] - hand_p).T / JACOBIAN_STEP  # (3, dof)
    cov = np.asarray(seen_covariance, float) + joint_std**2 * jacobian @ jacobian.T
    cov += REPEATABILITY**2 * np.eye(3)
    xy = d[:2]
    distance2 = float(xy @ np.linalg.solve(cov[:2, :2], xy))
    return InHandOffset(hand_r[0].T @ d, distance2)


def corrected_placement(
    arm: KitchenArm,
    station: str,
    q: np.ndarray,
    offset: InHandOffset,
    rng: np.random.Generator,
) -> tuple[np.ndarray, float] | None:
    """The configuration near the placement's q whose hand puts the object, held at
    ``offset``, where q's hand would put it held by its grasp — the horizontal part of the
    offset undone — and how far (m) the hand moved; None when IK does not reach it."""
    q = np.asarray(q, float)
    hand_p, hand_r = arm.tcp(q[None], station)
    shift = hand_r[0] @ offset.offset
    shift[2] = 0.0
    target = hand_p - shift[None]
    out, err = arm.inverse(target, hand_r, station, rng, near=q, restarts=2)
    if err[0] >= IK_TOLERANCE:
        return None
    return out[0], float(np.linalg.norm(shift))


def held_depth(
    arm: KitchenArm,
    station: str,
    obj: str,
    g: np.ndarray,
    offset: InHandOffset,
    q0: np.ndarray,
    t: np.ndarray,
    q: np.ndarray,
    per_segment: int,
) -> float:
    """The deepest penetration (m) of the motion q0 → t → q with the object held where the
    look has it (``offset`` from its grasp g), as CFreeH checks it for the grasp (with
    every drawer pulled out at the cabinet)."""
    held = arm.held_points(obj, np.asarray(g, float)[None])
    held = replace(held, offset=held.offset + offset.offset[None])
    path = dense_path(*(np.asarray(x, float)[None] for x in (q0, t, q)), per_segment=per_segment)
    drawer = "*" if station == "cabinet" else None
    return float(arm.penetration(path, station, drawer, held)[0])

"""The noise model of a simulated run (docs/noise.md).

Pose noise δp, the shape a depth camera gives: perceiving an object's pose returns its true
position plus zero-mean normal noise of std δp across the camera's viewing ray and
``ray_ratio`` × δp along it (a depth camera's depth is its least certain coordinate, and an
object's centre is estimated from the half of it the camera sees); with ``ray_ratio`` 1 (the
default) the noise is isotropic, δp per axis. The yaw is read without noise. The camera
stands at ``camera`` in the robot base's frame (x forward, z up), so the ray is from where
the robot stands to the object. Joint noise δc: the configuration the arm physically reaches
is the commanded one plus N(0, δc²) per joint, drawn afresh for every motion; the robot
believes it is where it commanded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

# Defaults for the Panda and a head-mounted depth camera (docs/noise.md). Pose noise: a
# RealSense D435 looking into a drawer from 0.7 m has a depth RMS error of 3-5 mm along its
# ray and 1.7 mm a pixel across it; isotropic (the default shape: no ray ratio given), the
# std with the same total variance is sqrt((2 * 1.7^2 + 4^2) / 3) = 2.7 mm, rounded to 3.
# 1 mrad per joint puts the hand 2-4 mm off at the kitchen's reach, about the joint-offset
# calibration error of a Panda (its repeatability is 0.1 mm). The paper's δc = 0.25 rad was
# for a different robot.
DEFAULT_POSE_NOISE = 0.003
DEFAULT_JOINT_NOISE = 0.001
# A head camera 1.2 m above the floor over the base's centre (a Fetch's is at 1.1 m, a
# TIAGo's 1.0-1.4 m): it looks down into a pulled-out drawer from about 0.7 m.
DEFAULT_CAMERA = (0.0, 0.0, 1.2)


@dataclass(frozen=True)
class NoiseModel:
    pose_std: float = DEFAULT_POSE_NOISE  # m, across the viewing ray (per axis when isotropic)
    joint_std: float = DEFAULT_JOINT_NOISE  # rad, per joint
    ray_ratio: float = 1.0  # std along the viewing ray over pose_std
    camera: tuple[float, float, float] = DEFAULT_CAMERA  # m, in the robot base's frame

    def __post_init__(self) -> None:
        for name, value in (("pose noise", self.pose_std), ("joint noise", self.joint_std)):
            if not np.isfinite(value) or value < 0:
                raise InputError(f"{name} must be a finite number >= 0, not {value:g}")
        if not np.isfinite(self.ray_ratio) or self.ray_ratio <= 0:
            raise InputError(f"ray ratio must be a finite number > 0, not {self.ray_ratio:g}")
        if len(self.camera) != 3 or not np.all(np.isfinite(self.camera)):
            raise InputError(f"camera must be three finite numbers (x, y, z), not {self.camera}")

    def covariance(self, position: np.ndarray, camera: np.ndarray | None = None) -> np.ndarray:
        """Covariance (3, 3) of a perceived position, seen from ``camera`` (world; None:
        isotropic)."""
        cov = self.pose_std**2 * np.eye(3)
        if camera is None or self.ray_ratio == 1.0:
            return cov
        ray = np.asarray(position[:3], float) - np.asarray(camera, float)
        u = ray / max(float(np.linalg.norm(ray)), 1e-9)
        return cov + (self.ray_ratio**2 - 1.0) * self.pose_std**2 * np.outer(u, u)

    def perceive(
        self, true_pose: np.ndarray, rng: np.random.Generator, camera: np.ndarray | None = None
    ) -> np.ndarray:
        """A perception of a pose (x, y, z, yaw) from ``camera`` (world; None: isotropic):
        position noise on x, y, z."""
        z = np.array(true_pose, dtype=float)
        if self.pose_std > 0:
            z[:3] += np.linalg.cholesky(self.covariance(z, camera)) @ rng.standard_normal(3)
        return z

    def reach(self, commanded: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Where the arm physically ends up when commanded to a configuration."""
        return np.asarray(commanded, float) + self.joint_std * rng.standard_normal(len(commanded))

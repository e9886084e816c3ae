"""The noise model of a simulated run (docs/noise.md).

Pose noise δp: perceiving an object's pose returns its true position plus N(0, δp²) per axis
(its yaw is read without noise). Joint noise δc: the configuration the arm physically reaches
is the commanded one plus N(0, δc²) per joint, drawn afresh for every motion; the robot
believes it is where it commanded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

# Defaults for the Panda: 5 mm of pose noise is what a depth camera a metre away gives; 3 mrad
# per joint puts the hand ~5 mm off at full reach, about the joint-offset calibration error of
# a Panda (its repeatability is 0.1 mm). The paper's δc = 0.25 rad was for a different robot.
DEFAULT_POSE_NOISE = 0.005
DEFAULT_JOINT_NOISE = 0.001


@dataclass(frozen=True)
class NoiseModel:
    pose_std: float = DEFAULT_POSE_NOISE  # m, per axis
    joint_std: float = DEFAULT_JOINT_NOISE  # rad, per joint

    def __post_init__(self) -> None:
        for name, value in (("pose noise", self.pose_std), ("joint noise", self.joint_std)):
            if not np.isfinite(value) or value < 0:
                raise InputError(f"{name} must be a finite number >= 0, not {value:g}")

    def perceive(self, true_pose: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """A perception of a pose (x, y, z, yaw): position noise on x, y, z."""
        z = np.array(true_pose, dtype=float)
        z[:3] += self.pose_std * rng.standard_normal(3)
        return z

    def reach(self, commanded: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Where the arm physically ends up when commanded to a configuration."""
        return np.asarray(commanded, float) + self.joint_std * rng.standard_normal(len(commanded))

"""How far a robot reaches: the farthest its tool point gets from the first arm joint's axis
over the postures within the joint limits — what ``shycobra robots`` lists. The maximum is
taken over REACH_POSTURES postures drawn uniformly within the limits from a fixed seed (the
same number every time; a lower bound on the true maximum, which a stretched arm attains
only at the corners of the limits it may miss by a few millimetres)."""

from __future__ import annotations

import numpy as np

from .kinematics import Chain
from .spec import RobotSpec

REACH_POSTURES = 20_000
REACH_SEED = 0


def tool_points(spec: RobotSpec, chain: Chain, q: np.ndarray) -> np.ndarray:
    """The tool point (root frame, (N, 3)) at each posture q (N, DOF)."""
    rotation, position = chain.forward(q).link(spec.tcp_link)
    return position + rotation @ spec.tool.xyz


def reach(spec: RobotSpec, postures: int = REACH_POSTURES) -> float:
    """The farthest (m) the tool point gets from the first arm joint's axis (module doc)."""
    chain = Chain.of(spec.description, spec.arm_joints, spec.gripper_values(spec.gripper.open))
    lower, upper = np.maximum(chain.lower, -np.pi), np.minimum(chain.upper, np.pi)
    q = np.random.default_rng(REACH_SEED).uniform(lower, upper, (postures, spec.dof))
    first = spec.arm_joints[0]
    # the first joint's axis: its child link turns about it, keeping the axis and the origin
    r, origin = chain.forward(q[:1]).link(first)
    axis = r[0] @ spec.description.joints[first].axis
    d = tool_points(spec, chain, q) - origin[0]
    radial = d - np.outer(d @ axis, axis)
    return float(np.linalg.norm(radial, axis=1).max())


__all__ = ["REACH_POSTURES", "reach", "tool_points"]

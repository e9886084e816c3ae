"""Forward kinematics of a URDF chain on whole batches of configurations.

Frames are relative to the robot's root link (its base); a configuration drives the chain's
``active`` joints (an arm's seven), every other movable joint (the fingers) takes the value
``Chain.held`` gives it. Rotations are applied as (N, 3, 3) matrix products, one joint at a
time over all N configurations: a batch of 1000 costs about as many microseconds per
configuration as the chain has joints (benchmarks/geometry.py)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .urdf import RobotDescription


@dataclass(frozen=True)
class LinkFrames:
    """Every link's frame for N configurations: ``rotation`` (N, L, 3, 3), ``position``
    (N, L, 3), link i being the child of joint i (PyBullet's numbering)."""

    rotation: np.ndarray
    position: np.ndarray

    def link(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        return self.rotation[:, i], self.position[:, i]


def axis_rotations(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations by ``angle`` (N,) about the unit ``axis`` (Rodrigues)."""
    c, s = np.cos(angle)[:, None, None], np.sin(angle)[:, None, None]
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return c * np.eye(3) + s * k + (1.0 - c) * np.outer(axis, axis)


@dataclass(frozen=True)
class Chain:
    """A robot's kinematic tree, ready for batched forward kinematics."""

    description: RobotDescription
    active: tuple[int, ...]  # joint indices a configuration's columns drive, in order
    held: dict[int, float] = field(default_factory=dict)  # other movable joints' values
    parents: tuple[int, ...] = ()  # parent link index of each joint (-1: the root)

    @classmethod
    def of(
        cls, description: RobotDescription, active: tuple[int, ...], held: dict[int, float]
    ) -> Chain:
        parents = tuple(description.index(j.parent) for j in description.joints)
        for i, joint in enumerate(description.joints):
            if joint.moves and i not in active and i not in held:
                raise ValueError(f"joint {joint.name} is neither active nor held at a value")
        return cls(description, tuple(active), dict(held), parents)

    @property
    def lower(self) -> np.ndarray:
        return np.array([self.description.joints[i].lower for i in self.active])

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.description.joints[i].upper for i in self.active])

    def with_held(self, values: dict[int, float]) -> Chain:
        return Chain(self.description, self.active, {**self.held, **values}, self.parents)

    def forward(self, q: np.ndarray) -> LinkFrames:
        """Every link's frame (relative to the root) at each row of ``q`` (N, len(active))."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        n, joints = len(q), self.description.joints
        rotation = np.empty((n, len(joints), 3, 3))
        position = np.empty((n, len(joints), 3))
        column = {j: k for k, j in enumerate(self.active)}
        for i, joint in enumerate(joints):
            a, t = joint.origin[:3, :3], joint.origin[:3, 3]
            if self.parents[i] < 0:
                r_joint = np.broadcast_to(a, (n, 3, 3))
                p_joint = np.broadcast_to(t, (n, 3))
            else:
                r_parent, p_parent = rotation[:, self.parents[i]], position[:, self.parents[i]]
                r_joint = r_parent @ a
                p_joint = p_parent + r_parent @ t
            if not joint.moves:
                rotation[:, i], position[:, i] = r_joint, p_joint
                continue
            value = q[:, column[i]] if i in column else np.full(n, self.held[i])
            if joint.kind == "prismatic":
                rotation[:, i] = r_joint
                position[:, i] = p_joint + value[:, None] * (r_joint @ joint.axis)
            else:
                rotation[:, i] = r_joint @ axis_rotations(joint.axis, value)
                position[:, i] = p_joint
        return LinkFrames(rotation, position)


__all__ = ["Chain", "LinkFrames", "axis_rotations"]

"""Read a URDF's kinematic tree: joints with their origins, axes, types and limits, in the
order PyBullet numbers links (depth first from the root, children in file order), so that
link i here is PyBullet's link i. Collision geometry is not read here: the sphere model
(``spheres.py``) is fitted to it by ``scripts/fit_spheres.py``."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Joint:
    """One URDF joint: the child link's frame is ``parent frame · origin · motion(q)``."""

    name: str
    kind: str  # "revolute", "continuous", "prismatic" or "fixed"
    parent: str
    child: str
    origin: np.ndarray  # (4, 4) parent link frame -> joint frame
    axis: np.ndarray  # (3,) unit, in the joint frame
    lower: float
    upper: float

    @property
    def moves(self) -> bool:
        return self.kind != "fixed"


@dataclass(frozen=True)
class RobotDescription:
    name: str
    root: str
    joints: tuple[Joint, ...]  # PyBullet's order: joint i moves link i
    path: Path

    @property
    def links(self) -> tuple[str, ...]:
        """Link names by PyBullet index (the root is index -1, not listed)."""
        return tuple(j.child for j in self.joints)

    def index(self, link: str) -> int:
        return -1 if link == self.root else self.links.index(link)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))  # fmt: skip
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _floats(text: str | None, default: str) -> np.ndarray:
    return np.array([float(v) for v in (text or default).split()])


def origin_matrix(element: ET.Element | None) -> np.ndarray:
    """The 4×4 transform of an ``<origin xyz rpy>`` element (identity when absent)."""
    out = np.eye(4)
    if element is not None:
        out[:3, :3] = rpy_matrix(*_floats(element.get("rpy"), "0 0 0"))
        out[:3, 3] = _floats(element.get("xyz"), "0 0 0")
    return out


def read_urdf(path: str | Path) -> RobotDescription:
    path = Path(path)
    tree = ET.parse(path).getroot()
    joints: dict[str, list[Joint]] = {}
    children = set()
    for j in tree.findall("joint"):
        axis = _floats(j.find("axis").get("xyz") if j.find("axis") is not None else None, "1 0 0")
        norm = np.linalg.norm(axis)
        limit = j.find("limit")
        lower = float(limit.get("lower", -np.inf)) if limit is not None else -np.inf
        upper = float(limit.get("upper", np.inf)) if limit is not None else np.inf
        joint = Joint(
            name=j.get("name"),
            kind=j.get("type"),
            parent=j.find("parent").get("link"),
            child=j.find("child").get("link"),
            origin=origin_matrix(j.find("origin")),
            axis=axis / norm if norm > 0 else axis,
            lower=lower,
            upper=upper,
        )
        joints.setdefault(joint.parent, []).append(joint)
        children.add(joint.child)
    roots = [link.get("name") for link in tree.findall("link") if link.get("name") not in children]
    if len(roots) != 1:
        raise ValueError(f"{path}: a URDF tree has one root link, found {roots}")
    ordered: list[Joint] = []

    def visit(link: str) -> None:
        for joint in joints.get(link, []):
            ordered.append(joint)
            visit(joint.child)

    visit(roots[0])
    return RobotDescription(tree.get("name", path.stem), roots[0], tuple(ordered), path)


__all__ = ["Joint", "RobotDescription", "origin_matrix", "read_urdf", "rpy_matrix"]

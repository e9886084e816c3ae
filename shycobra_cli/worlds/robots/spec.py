"""A robot as data (``data/<robot>.json``): its URDF, its sphere model, which joints a
configuration drives, where the fingers are held in collision checks, the tool point, the
links that may touch what the hand handles or holds, the self-collision pairs left out, the
rest posture. A second robot is a second file, not new code."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .spheres import DATA
from .urdf import RobotDescription, read_urdf


def _resolve(ref: str, base: Path) -> Path:
    """A file named in a robot file: ``pybullet_data:PATH`` (the data files PyBullet's wheel
    ships; only their folder is looked up, no engine is loaded), else relative to the file."""
    if ref.startswith("pybullet_data:"):
        import pybullet_data

        return Path(pybullet_data.getDataPath()) / ref.split(":", 1)[1]
    return base / ref


@dataclass(frozen=True)
class RobotSpec:
    name: str
    urdf: Path
    spheres: Path
    arm: tuple[str, ...]  # joint names, in configuration order
    fingers: dict[str, float]  # joint name -> value in every collision check
    tcp: str  # link name of the tool point
    hand: tuple[str, ...]
    holds_with: tuple[str, ...]
    ignored_pairs: tuple[tuple[str, str], ...]
    home: np.ndarray

    @classmethod
    def load(cls, path: str | Path) -> RobotSpec:
        path = Path(path)
        data = json.loads(path.read_text())
        return cls(
            name=data["name"],
            urdf=_resolve(data["urdf"], path.parent),
            spheres=_resolve(data["spheres"], path.parent),
            arm=tuple(data["arm"]),
            fingers=dict(data.get("fingers", {})),
            tcp=data["tcp"],
            hand=tuple(data.get("hand", ())),
            holds_with=tuple(data.get("holds_with", ())),
            ignored_pairs=tuple(tuple(p) for p in data.get("ignored_pairs", ())),
            home=np.array(data["home"], dtype=float),
        )

    def description(self) -> RobotDescription:
        return read_urdf(self.urdf)


def joint_index(description: RobotDescription, name: str) -> int:
    """PyBullet's index of the joint called ``name`` (= the index of the link it moves)."""
    names = [j.name for j in description.joints]
    if name not in names:
        raise ValueError(f"{description.path}: no joint '{name}'")
    return names.index(name)


PANDA = RobotSpec.load(DATA / "panda.json")

__all__ = ["PANDA", "RobotSpec", "joint_index"]

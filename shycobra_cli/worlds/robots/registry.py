"""The registered robots: every robot file in ``data/`` (``<name>.json``, ``name`` the
robot's registry key; the sphere models beside them, ``*_spheres.json``, are not robot
files), each read and checked against its URDF on first use. A robot's metadata lives in its own file; there is no catalogue."""

from __future__ import annotations

from functools import cache
from pathlib import Path

from ...errors import InputError
from .spec import RobotSpec
from .spheres import DATA

DEFAULT = "panda"  # the robot a kitchen world loads unless the problem or --robot names one


def robot_files(folder: Path = DATA) -> list[Path]:
    return sorted(p for p in folder.glob("*.json") if not p.name.endswith("_spheres.json"))


@cache
def _load(path: Path) -> RobotSpec:
    return RobotSpec.load(path)


def robots() -> dict[str, RobotSpec]:
    """Every registered robot by name (a file's name is its robot's: ``robot``)."""
    return {name: robot(name) for name in robot_names()}


def robot_names() -> list[str]:
    """The registered robots' names (the files' names: no file is read)."""
    return [p.stem for p in robot_files()]


def robot(name: str) -> RobotSpec:
    """The registered robot ``name``; an unknown one is a one-line error listing the known."""
    path = DATA / f"{name}.json"
    if name not in robot_names():
        raise InputError(f"unknown robot '{name}' (known: {', '.join(robot_names())})")
    spec = _load(path)
    if spec.name != name:
        raise InputError(f"{path}: its name is '{spec.name}', not the file's '{name}'")
    return spec


__all__ = ["DEFAULT", "robot", "robot_files", "robot_names", "robots"]

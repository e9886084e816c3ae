"""``--robot NAME``: the robot a command's world loads, set in the problem's world section as
its ``(robot NAME)`` entry (replacing one the problem has), so that the world reads it where
it reads the problem's own choice. An unknown name is refused before anything is built."""

from __future__ import annotations

from dataclasses import replace

from ..errors import InputError
from ..task import Task
from .robots.registry import robot_names

ROBOT_ENTRY = "robot"


def is_robot_entry(entry) -> bool:
    return isinstance(entry, list) and bool(entry) and entry[0] == ROBOT_ENTRY


def with_robot(task: Task, name: str | None) -> Task:
    """``task`` with its world's robot ``name`` (None: ``task`` as it is)."""
    if name is None:
        return task
    if name not in robot_names():
        raise InputError(f"unknown robot '{name}' (known: {', '.join(robot_names())})")
    spec = task.problem.world
    if spec is None:
        raise InputError(f"--robot {name}: the problem names no (:world …) to put it in")
    entries = tuple(e for e in spec.entries if not is_robot_entry(e))
    world = replace(spec, entries=(*entries, [ROBOT_ENTRY, name]))
    return replace(task, problem=replace(task.problem, world=world))


__all__ = ["ROBOT_ENTRY", "is_robot_entry", "with_robot"]

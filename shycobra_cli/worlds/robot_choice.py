"""``--robot NAME`` and the problem's ``(robot NAME)``: the robot a command's world loads.
The option is set in the problem's world section as its ``(robot NAME)`` entry (replacing
one the problem has), so that the world reads it where it reads the problem's own choice;
a world with robots of several shapes (``RobotWorld``) then fits the task to the robot (the
kitchen: a configuration's dimension is the robot's DOF). An unknown name is refused before
anything is built: one line listing the known."""

from __future__ import annotations

from dataclasses import replace
from typing import Protocol, runtime_checkable

from ..errors import InputError
from ..task import Task
from .robots.registry import robot, robot_names
from .robots.spec import RobotSpec

ROBOT_ENTRY = "robot"


@runtime_checkable
class RobotWorld(Protocol):
    """A world whose task depends on its robot."""

    @classmethod
    def for_robot(cls, task: Task, spec: RobotSpec) -> Task:
        """``task`` as the robot ``spec`` has it."""
        ...


def is_robot_entry(entry) -> bool:
    return isinstance(entry, list) and bool(entry) and entry[0] == ROBOT_ENTRY


def _unknown(name: str) -> str:
    return f"unknown robot '{name}' (known: {', '.join(robot_names())})"


def with_robot(task: Task, name: str | None, registry=None) -> Task:
    """``task`` with its world's robot ``name`` (None: the problem's own ``(robot NAME)``,
    if any), fitted to it by the problem's world's class in ``registry`` (a plugin
    ``Registry``) if that is a ``RobotWorld``."""
    spec = task.problem.world
    if spec is None:
        if name is None:
            return task
        raise InputError(f"--robot {name}: the problem names no (:world …) to put it in")
    if name is None:
        named = [e for e in spec.entries if is_robot_entry(e)]
        if len(named) != 1 or len(named[0]) != 2 or named[0][1] not in robot_names():
            return task  # none, or one the world refuses where it is written
        name = named[0][1]
    elif name not in robot_names():
        raise InputError(_unknown(name))
    entries = tuple(e for e in spec.entries if not is_robot_entry(e))
    world = replace(spec, entries=(*entries, [ROBOT_ENTRY, name]))
    task = replace(task, problem=replace(task.problem, world=world))
    world_class = None if registry is None else registry.find_world(spec.name)
    if world_class is not None and issubclass(world_class, RobotWorld):
        task = world_class.for_robot(task, robot(name))
    return task


__all__ = ["ROBOT_ENTRY", "RobotWorld", "is_robot_entry", "with_robot"]

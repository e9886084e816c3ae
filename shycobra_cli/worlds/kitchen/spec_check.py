"""The values of a ``(:world kitchen …)`` section and the problem's beliefs that the kitchen
cannot use, refused at their place before any PyBullet body is built.

The section holds ``(object NAME :at (x y z yaw))`` entries: the true pose of a movable (the
robot only has the belief), and at most one ``(robot NAME)``: the registered robot on the
mobile base (``robots/registry.py``; default: the Panda). Refused: a robot not registered, a
second robot entry, an entry of another form or with other keywords, a name
that is not one of the scene's movables, a name given twice, an ``:at`` that is not the four
numbers of a kitchen pose, and poses — there, and every belief over a pose object (a known
value, a Gaussian's mean, a uniform box, each sample) — outside the kitchen: beyond the
footprint of its fixtures, or below the floor (z = 0). Each is an ``InputError`` at the value
(``shycobra_cli.worlds.values``).
"""

from __future__ import annotations

import numpy as np

from ...language.syntax import Problem, WorldSpec
from ..robots.registry import robot_names
from ..values import SpecReader, check_beliefs_inside
from .scene import Scene, default_scene

POSE_DIMENSION = 4  # x y z yaw: the kitchen domain's (pose 4)
_ENTRIES = {"object": (True, ("at",), ()), "robot": (True, (), ())}


def kitchen_extent(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of a pose (x y z yaw) in ``scene``: x and y over the fixtures' footprint, z from
    the floor up, any yaw."""
    corners = [b.xy_bounds() for b in scene.fixtures.values()]
    low_xy = np.min([lo for lo, _ in corners], axis=0)
    high_xy = np.max([hi for _, hi in corners], axis=0)
    return (
        np.array([low_xy[0], low_xy[1], 0.0, -np.inf]),
        np.array([high_xy[0], high_xy[1], np.inf, np.inf]),
    )


def check_kitchen_spec(spec: WorldSpec, problem: Problem, scene: Scene | None = None) -> None:
    """Raise ``InputError`` at the first value of ``spec`` (or belief of ``problem``) the
    kitchen cannot use."""
    scene = scene or default_scene()
    reader = SpecReader("kitchen", spec)
    low, high = kitchen_extent(scene)
    for raw in spec.entries:
        entry = reader.entry(raw, _ENTRIES)
        if entry.kind == "robot":
            reader.once(entry.name, "the robot", key="(robot)")
            if entry.name not in robot_names():
                known = ", ".join(robot_names())
                raise reader.error(f"unknown robot '{entry.name}' (known: {known})", raw[1])
            continue
        if entry.name not in scene.movables:
            raise reader.error(
                f"unknown object '{entry.name}' (the kitchen's movables: "
                f"{', '.join(scene.movables)})",
                raw[1],
            )
        reader.array(
            entry.values["at"],
            POSE_DIMENSION,
            f"(object {entry.name} :at (x y z yaw))",
            entry.at("at"),
        )
        reader.inside(
            entry.values["at"], low, high, f"{entry.name}'s :at", "the kitchen", entry.at("at")
        )
    check_beliefs_inside(reader, problem, {"pose": (low, high, "the kitchen")})

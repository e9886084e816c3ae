"""What lies in the cabinet's drawers moves with them: the problem places a drawer's contents
where they stand with the drawer pulled out, so a closed drawer's contents slide in with it,
drawer_travel into the cabinet, and out again when it is opened. Left out there, they stood
in front of the closed drawer, where the hand reaching for its handle met them (the grip's
guarded approach stopped 63 mm short of the bar on the pear). The executor and the physics
replay keep the drawers so."""

from __future__ import annotations

import numpy as np

from .bullet import pb
from .scene import drawers_holding
from .session import KitchenSession


def in_drawer(world: KitchenSession, obj: str, drawer: str, pulled: bool = True) -> bool:
    """Whether the object stands in the drawer (footprint, floor to rim), the drawer pulled
    out (or ``pulled=False``: closed)."""
    return drawers_holding(world.scene, world.object_pose(obj)[None], pulled)[0] == drawer


def slide_contents(world: KitchenSession, open_drawer: str | None, held: str | None) -> None:
    """Every drawer as ``open_drawer`` says (None: all closed), with what lies in it (but the
    object ``held``): pulled out with the open drawer, slid in with a closed one."""
    travel = np.array([world.scene.drawer_travel, 0.0, 0.0])
    for name in world.scene.drawers:
        opened = name == open_drawer
        for obj in world.scene.movables:
            if obj != held and in_drawer(world, obj, name, pulled=not opened):
                _shift(world, obj, -travel if opened else travel)
    world.set_open_drawer(open_drawer)


def _shift(world: KitchenSession, obj: str, by: np.ndarray) -> None:
    body, client = world.bodies.movables[obj], world.client
    position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
    pb.resetBasePositionAndOrientation(
        body, (np.asarray(position) + by).tolist(), orientation, physicsClientId=client
    )


__all__ = ["in_drawer", "slide_contents"]

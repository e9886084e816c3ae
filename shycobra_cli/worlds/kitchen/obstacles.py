"""The kitchen's fixed parts as the boxes they are built from (``builder.py`` builds the same
boxes in PyBullet), for the batched collision checks: fixtures, the counter around the basin,
the containers' floors and walls, the buttons, the floor, and the cabinet's drawers in the
state a check needs (all closed, one or all pulled out). Engine-free."""

from __future__ import annotations

import numpy as np

from ..robots.collision import Boxes
from .scene import BASE_HEIGHT, Block, Scene, Station, container_parts, counter_ring, handle_bar

# box groups: which parts of the robot may touch what (``arm.KitchenArm``): the hand may
# touch a drawer's handle bar (it grasps it), not the drawer's floor and walls
FIXED, DRAWER, BASE, HANDLE = 0, 1, 2, 3
FLOOR_DEPTH = 0.1  # the floor as a box this thick below z = 0
BASE_HALF = (0.25, 0.25, BASE_HEIGHT / 2)  # the mobile base (``robot.BulletArm.load``)


def _boxes(parts: list[tuple[tuple, tuple]], group: int) -> Boxes:
    """Axis-aligned boxes from (centre, full size) pairs."""
    n = len(parts)
    return Boxes(
        np.array([c for c, _ in parts], dtype=float).reshape(n, 3),
        np.broadcast_to(np.eye(3), (n, 3, 3)).copy(),
        np.array([s for _, s in parts], dtype=float).reshape(n, 3) / 2,
        np.full(n, group, dtype=np.int64),
    )


def _block(b: Block) -> tuple[tuple, tuple]:
    return b.center, b.size


def fixed_boxes(scene: Scene) -> Boxes:
    """Everything that never moves, world frame."""
    parts = [((0.0, 0.0, -FLOOR_DEPTH / 2), (20.0, 20.0, FLOOR_DEPTH))]
    parts += [_block(b) for b in scene.fixtures.values()]
    parts += [_block(b) for b in counter_ring(scene)]
    for c in scene.containers.values():
        parts += container_parts(c)
    parts += [_block(b) for b in scene.buttons.values()]
    return _boxes(parts, FIXED)


def drawer_boxes(scene: Scene, drawer: str | None) -> Boxes:
    """The drawers' floors, walls (group DRAWER) and handle bars (HANDLE), world frame, with
    ``drawer`` pulled out by the travel (None: all closed; "*": all out) — as
    ``KitchenSession.set_open_drawer``."""
    parts = []
    for name, d in scene.drawers.items():
        out = scene.drawer_travel if drawer in (name, "*") else 0.0
        for (x, y, z), size in container_parts(d):
            parts.append(((x - out, y, z), size))
    return Boxes.concat([_boxes(parts, DRAWER), handle_boxes(scene, drawer)])


def handle_boxes(scene: Scene, drawer: str | None) -> Boxes:
    """The drawers' handle bars, as ``drawer_boxes`` places them."""
    parts = []
    for name, d in scene.drawers.items():
        out = scene.drawer_travel if drawer in (name, "*") else 0.0
        offset, bar = handle_bar(d)
        x, y, z = np.add(d.floor, offset)
        parts.append(((x - out, y, z), bar))
    return _boxes(parts, HANDLE)


def base_box(mount: np.ndarray) -> Boxes:
    """The mobile base under the arm, in the arm's root frame: the root stands ``mount``
    (m, the base's frame) from the base's top centre (``RobotSpec.mount``)."""
    centre = tuple(np.array([0.0, 0.0, -BASE_HALF[2]]) - mount)
    return _boxes([(centre, tuple(2 * h for h in BASE_HALF))], BASE)


def root_frame(station: Station, mount: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rotation, translation) taking world points into the arm's root frame at the
    station: the base's top centre BASE_HEIGHT up, turned by the yaw, the root ``mount``
    from it in the base's frame (``RobotSpec.mount``)."""
    c, s = np.cos(station.yaw), np.sin(station.yaw)
    to_world = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    origin = np.array([station.x, station.y, BASE_HEIGHT])
    if mount.any():
        origin = origin + to_world @ mount
    return to_world.T, -to_world.T @ origin


__all__ = [
    "BASE",
    "DRAWER",
    "FIXED",
    "HANDLE",
    "base_box",
    "drawer_boxes",
    "fixed_boxes",
    "handle_boxes",
    "root_frame",
]

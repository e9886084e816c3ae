"""Build the kitchen scene in a PyBullet client from the scene description.

Fixtures are static boxes; open containers (basin, saucepan) are compounds of a floor and four
walls; the grocery cabinet is a generated URDF whose three drawers slide on prismatic joints.
Generated files go to a temporary directory, never the working directory.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .bullet import pb
from .scene import (
    Block,
    Container,
    Movable,
    Scene,
    container_parts,
    counter_ring,
    handle_bar,
)
from .shapes import carrier_boxes


@dataclass
class Bodies:
    fixtures: dict[str, int]
    containers: dict[str, int]
    cabinet: int
    drawer_joints: dict[str, int]  # drawer name -> joint index in the cabinet
    movables: dict[str, int]
    buttons: dict[str, int]


def _box(client: int, block: Block, mass: float = 0.0) -> int:
    half = [s / 2 for s in block.size]
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = pb.createVisualShape(
        pb.GEOM_BOX, halfExtents=half, rgbaColor=block.color, physicsClientId=client
    )
    return pb.createMultiBody(mass, col, vis, basePosition=block.center, physicsClientId=client)


def _container(client: int, c: Container) -> int:
    parts = container_parts(c)
    center = np.array(c.floor)
    half = [[s / 2 for s in size] for _, size in parts]
    offsets = [list(np.array(pos) - center) for pos, _ in parts]
    col = pb.createCollisionShapeArray(
        [pb.GEOM_BOX] * len(parts),
        halfExtents=half,
        collisionFramePositions=offsets,
        physicsClientId=client,
    )
    vis = pb.createVisualShapeArray(
        [pb.GEOM_BOX] * len(parts),
        halfExtents=half,
        visualFramePositions=offsets,
        rgbaColors=[c.color] * len(parts),
        physicsClientId=client,
    )
    return pb.createMultiBody(0, col, vis, basePosition=list(center), physicsClientId=client)


def _cabinet_urdf(scene: Scene) -> str:
    body = scene.fixtures["cabinet"]
    links, joints = [], []
    for name, d in scene.drawers.items():
        visuals = []
        for pos, size in container_parts(d):
            rel = np.array(pos) - np.array(d.floor)
            origin = " ".join(f"{v:.4f}" for v in rel)
            dims = " ".join(f"{v:.4f}" for v in size)
            geom = f'<geometry><box size="{dims}"/></geometry>'
            visuals.append(
                f'<visual><origin xyz="{origin}"/>{geom}<material name="wood"><color rgba="{" ".join(map(str, d.color))}"/></material></visual>'
                f'<collision><origin xyz="{origin}"/>{geom}</collision>'
            )
        (hx, hy, hz), bar_size = handle_bar(d)
        dims = " ".join(f"{v:.4f}" for v in bar_size)
        bar = f'<origin xyz="{hx:.4f} {hy:.4f} {hz:.4f}"/><geometry><box size="{dims}"/></geometry>'
        visuals.append(f"<visual>{bar}</visual><collision>{bar}</collision>")
        links.append(
            f'<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>{"".join(visuals)}</link>'
        )
        rel = np.array(d.floor) - np.array(body.center)
        joints.append(
            f'<joint name="{name}-slide" type="prismatic"><parent link="body"/><child link="{name}"/>'
            f'<origin xyz="{rel[0]:.4f} {rel[1]:.4f} {rel[2]:.4f}"/><axis xyz="-1 0 0"/>'
            f'<limit lower="0" upper="{scene.drawer_travel}" effort="100" velocity="1"/></joint>'
        )
    size = " ".join(f"{v:.4f}" for v in body.size)
    base = (
        f'<link name="body"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
        f'<visual><geometry><box size="{size}"/></geometry><material name="cab"><color rgba="{" ".join(map(str, body.color))}"/></material></visual>'
        f'<collision><geometry><box size="{size}"/></geometry></collision></link>'
    )
    return f'<?xml version="1.0"?><robot name="grocery-cabinet">{base}{"".join(links)}{"".join(joints)}</robot>'


def build(
    client: int, scene: Scene, object_poses: dict[str, tuple[float, float, float]], workdir: Path
) -> Bodies:
    """Create every body of ``scene`` in ``client``; movables at ``object_poses`` (bottom centre
    x, y, z and optionally yaw)."""
    plane = pb.createMultiBody(
        0, pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=client), physicsClientId=client
    )
    fixtures = {"floor": plane}
    for name, block in scene.fixtures.items():
        if name.startswith("cabinet"):
            continue
        fixtures[name] = _box(client, block)
    for i, block in enumerate(counter_ring(scene)):
        fixtures[f"sink-top-{i}"] = _box(client, block)
    fixtures["cabinet-top"] = _box(client, scene.fixtures["cabinet-top"])
    containers = {name: _container(client, c) for name, c in scene.containers.items()}
    urdf = workdir / "cabinet.urdf"
    urdf.write_text(_cabinet_urdf(scene))
    cabinet = pb.loadURDF(
        str(urdf), scene.fixtures["cabinet"].center, useFixedBase=True, physicsClientId=client
    )
    drawer_joints = {}
    for j in range(pb.getNumJoints(cabinet, physicsClientId=client)):
        name = pb.getJointInfo(cabinet, j, physicsClientId=client)[12].decode()
        drawer_joints[name] = j
    buttons = {name: _box(client, b) for name, b in scene.buttons.items()}
    movables = {}
    for name, m in scene.movables.items():
        col, vis = _movable_shapes(client, m)
        x, y, z, *yaw = object_poses.get(name, (0.0, 0.0, -5.0))
        movables[name] = pb.createMultiBody(
            m.mass,
            col,
            vis,
            basePosition=[x, y, z + m.height / 2],
            baseOrientation=pb.getQuaternionFromEuler([0, 0, yaw[0] if yaw else 0.0]),
            physicsClientId=client,
        )
        pb.changeDynamics(movables[name], -1, lateralFriction=m.friction, physicsClientId=client)
    return Bodies(fixtures, containers, cabinet, drawer_joints, movables, buttons)


def _carrier_parts(m: Movable) -> tuple[dict, list, list]:
    """Shape arguments, frame positions and orientations of a floor disc, a rim and a handle."""
    boxes = carrier_boxes(m)
    shape = {
        "shapeTypes": [pb.GEOM_CYLINDER] + [pb.GEOM_BOX] * len(boxes),
        "radii": [m.radius - m.rim / 2] + [0.0] * len(boxes),
        "lengths": [m.floor] + [0.0] * len(boxes),
        "halfExtents": [[0.0, 0.0, 0.0]] + [[s / 2 for s in size] for _, size, _ in boxes],
    }
    positions = [[0.0, 0.0, (m.floor - m.height) / 2]] + [list(at) for at, _, _ in boxes]
    turns = [[0.0, 0.0, 0.0, 1.0]] + [pb.getQuaternionFromEuler([0, 0, a]) for *_, a in boxes]
    return shape, positions, turns


def _movable_shapes(client: int, m: Movable) -> tuple[int, int]:
    """Collision and visual shapes of a movable, centred at its body's centre (half its
    height above its bottom): a cylinder, or for a carrier with a rim a compound of a floor
    disc, the rim's boxes and the handle."""
    if not m.rim:
        col = pb.createCollisionShape(
            pb.GEOM_CYLINDER, radius=m.radius, height=m.height, physicsClientId=client
        )
        vis = pb.createVisualShape(
            pb.GEOM_CYLINDER,
            radius=m.radius,
            length=m.height,
            rgbaColor=m.color,
            physicsClientId=client,
        )
        return col, vis
    shape, positions, turns = _carrier_parts(m)
    col = pb.createCollisionShapeArray(
        **shape,
        collisionFramePositions=positions,
        collisionFrameOrientations=turns,
        physicsClientId=client,
    )
    vis = pb.createVisualShapeArray(
        **shape,
        visualFramePositions=positions,
        visualFrameOrientations=turns,
        rgbaColors=[m.color] * len(positions),
        physicsClientId=client,
    )
    return col, vis


def new_workdir() -> tempfile.TemporaryDirectory:
    return tempfile.TemporaryDirectory(prefix="shycobra-kitchen-")


__all__ = ["Bodies", "build", "new_workdir"]

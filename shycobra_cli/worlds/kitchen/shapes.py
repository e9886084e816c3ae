"""The movables' outer surfaces as clouds of points (their bottom centre the origin, z up), for
the batched collision checks of a held object: a cylinder's side, bottom and top; a carrier's
polygonal rim, floor and handle (``carrier_boxes``: the boxes ``builder`` builds it of in PyBullet).
Points are about SPACING apart: a box edge or corner poking into the surface between points is
missed by at most about half that (docs/kitchen.md: the agreement with PyBullet)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .scene import Movable, Scene

# m between neighbouring points: less than the thinnest wall a point cloud must not let slip
# between its points (the saucepan's 8 mm; at 1 cm, with faces 3 cm apart inside, a held pear
# passed 4.3 mm deep over the saucepan's rim where the model saw 1.1 mm)
SPACING = 0.007


INTERIOR = 1.0  # a flat face's inside is sampled this many times coarser than its edges


def _disc(radius: float, z: float, spacing: float) -> list[np.ndarray]:
    """Points filling a disc: its edge ``spacing`` apart, concentric rings inside it
    INTERIOR × coarser (a flat face meets a box's face at its edge first), the centre."""
    out = [np.array([[0.0, 0.0, z]])]
    inner = INTERIOR * spacing
    for r in [*np.arange(inner, radius - spacing / 2, inner).tolist(), radius]:
        step = spacing if r == radius else inner
        k = max(6, int(np.ceil(2 * np.pi * r / step)))
        a = np.arange(k) * 2 * np.pi / k
        out.append(np.stack([r * np.cos(a), r * np.sin(a), np.full(k, z)], axis=1))
    return out


def _heights(height: float, spacing: float) -> np.ndarray:
    return np.linspace(0.0, height, max(2, int(np.ceil(height / spacing)) + 1))


def _polygon(radius: float, sides: int, spacing: float) -> np.ndarray:
    """(x, y) points along a regular polygon whose sides' middles are ``radius`` out (a
    side's middle at angle 0), corners included."""
    corner = radius / np.cos(np.pi / sides)
    angles = (np.arange(sides) + 0.5) * 2 * np.pi / sides
    corners = corner * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    out = []
    for a, b in zip(corners, np.roll(corners, -1, axis=0)):
        k = max(2, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        t = np.arange(k)[:, None] / k
        out.append(a + t * (b - a))
    return np.concatenate(out)


def _box_surface(centre, size, spacing: float) -> np.ndarray:
    """Points on the surface of an axis-aligned box."""
    axes = [np.linspace(-s / 2, s / 2, max(2, int(np.ceil(s / spacing)) + 1)) for s in size]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    half = np.asarray(size) / 2
    on = np.any(np.isclose(np.abs(grid), half), axis=1)
    return grid[on] + np.asarray(centre)


MAX_SHAPES = 16  # parts of one PyBullet compound shape: more are dropped without a word


Box = tuple[tuple[float, float, float], tuple[float, float, float], float]


def carrier_boxes(m: Movable) -> list[Box]:
    """(centre relative to the body's centre, full size, yaw) of the boxes that make a
    carrier's rim, one a side as wide as the rim and as high as the carrier, and its handle."""
    parts = 1 + m.sides + (m.handle is not None)  # the floor is a cylinder
    if m.sides < 3 or parts > MAX_SHAPES:
        raise ValueError(
            f"a carrier is at most {MAX_SHAPES} parts (the floor, 3 or more sides, the "
            f"handle), not {parts}"
        )
    r = m.radius - m.rim / 2
    chord = 2 * m.radius * np.tan(np.pi / m.sides)
    boxes = [
        ((r * np.cos(a), r * np.sin(a), 0.0), (m.rim, chord, m.height), float(a))
        for a in np.arange(m.sides) * 2 * np.pi / m.sides
    ]
    if m.handle is not None:
        length, thickness, top = m.handle
        boxes.append(((0.0, 0.0, (top - m.height) / 2), (length, thickness, top), 0.0))
    return boxes


def load_envelope(scene: Scene, carrier: str) -> tuple[np.ndarray, np.ndarray] | None:
    """Where a carrier's load may be, as points (its frame) and their depths: the solid
    cylinder over its load disc (``Movable.load_disc``, where OnTray keeps a load's
    footprint) as tall as the tallest movable that fits in it, standing on its floor; None
    for an object that carries nothing. The collision checks of a carried tray do not know
    what rides on it, nor where: this holds whatever does (the pear on the tray, carried,
    was 54.6 mm into the kitchen where the tray alone was clear: serve-meal seed 4,
    SS-Replan*)."""
    m = scene.movables[carrier]
    envelope = _envelope_disc(scene, carrier) if m.rim else None
    if envelope is None:
        return None
    (x, y, radius), height = envelope
    stand_in = replace(m, radius=radius, height=height, rim=0.0, handle=None)
    points, depth = cloud(stand_in)
    return points + np.array([x, y, m.floor]), depth


def carrier_part_boxes(m: Movable) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The boxes of a carrier's rim and handle (``carrier_boxes``) in its frame (origin at
    its bottom centre): centres (B, 3), rotations (B, 3, 3), half extents (B, 3)."""
    parts = carrier_boxes(m)
    centre = np.array([at for at, _, _ in parts]) + np.array([0.0, 0.0, m.height / 2])
    half = np.array([size for _, size, _ in parts]) / 2
    yaw = np.array([a for _, _, a in parts])
    c, s = np.cos(yaw), np.sin(yaw)
    rotation = np.zeros((len(parts), 3, 3))
    rotation[:, 0, 0], rotation[:, 0, 1], rotation[:, 1, 0], rotation[:, 1, 1] = c, -s, s, c
    rotation[:, 2, 2] = 1.0
    return centre, rotation, half


def convex_cylinders(scene: Scene, name: str) -> np.ndarray:
    """(C, 5) the solid cylinders (radius, height, bottom centre x, y, z; axes along z) among
    the convex parts of the movable as the arm holds it: a solid body itself; a carrier's
    floor, and its load's envelope (``load_envelope``)."""
    m = scene.movables[name]
    if not m.rim:
        return np.array([[m.radius, m.height, 0.0, 0.0, 0.0]])
    out = [[m.radius - m.rim / 2, m.floor, 0.0, 0.0, 0.0]]
    envelope = _envelope_disc(scene, name)
    if envelope is not None:
        (x, y, radius), height = envelope
        out.append([radius, height, x, y, m.floor])
    return np.array(out)


def _envelope_disc(scene: Scene, carrier: str):
    """((x, y, radius), height) of a carrier's load envelope, None if nothing fits on it."""
    m = scene.movables[carrier]
    x, y, radius = m.load_disc()
    riders = [o for n, o in scene.movables.items() if n != carrier and o.radius <= radius]
    if not riders:
        return None
    return (x, y, radius), max(o.height for o in riders)


def surface_points(m: Movable, spacing: float = SPACING) -> np.ndarray:
    """(H, 3) points on the object's outer surface, in its frame (origin at its bottom
    centre)."""
    h = _heights(m.height, spacing)
    if m.rim:
        ring = _polygon(m.radius, m.sides, spacing)
        side = [np.column_stack([ring, np.full(len(ring), z)]) for z in h]
        parts = side + _disc(m.radius, 0.0, spacing)
        if m.handle is not None:
            length, thickness, top = m.handle
            parts.append(_box_surface((0.0, 0.0, top / 2), (length, thickness, top), spacing))
        return np.concatenate(parts)
    k = max(8, int(np.ceil(2 * np.pi * m.radius / spacing)))
    a = np.arange(k) * 2 * np.pi / k
    ring = m.radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    side = [np.column_stack([ring, np.full(k, z)]) for z in h]
    caps = _disc(m.radius, 0.0, spacing) + _disc(m.radius, m.height, spacing)
    return np.concatenate(side + caps)


def interior_points(m: Movable, spacing: float = SPACING) -> tuple[np.ndarray, np.ndarray]:
    """Points filling a solid cylinder (not a carrier: its parts are thin), ``spacing`` apart,
    and each one's depth below the surface (m). A box that reaches a point is that deep into
    the object at least: a thin wall cutting 2 cm into the pear holds none of its surface
    points deeper than half its thickness, but interior points 2 cm deep."""
    if m.rim:
        return np.zeros((0, 3)), np.zeros(0)
    axis = np.arange(-m.radius + spacing / 2, m.radius, spacing)
    z = np.arange(spacing / 2, m.height, spacing)
    x, y, zz = np.meshgrid(axis, axis, z, indexing="ij")
    grid = np.stack([x.ravel(), y.ravel(), zz.ravel()], axis=1)
    depth = np.minimum.reduce(
        [m.radius - np.hypot(grid[:, 0], grid[:, 1]), grid[:, 2], m.height - grid[:, 2]]
    )
    keep = depth > 0
    return grid[keep], depth[keep]


def cloud(m: Movable, spacing: float = SPACING) -> tuple[np.ndarray, np.ndarray]:
    """The object's points for collision checks — its surface, then (a solid) its inside —
    and each one's depth below its surface (0 on it)."""
    surface = surface_points(m, spacing)
    inside, depth = interior_points(m, spacing)
    return np.concatenate([surface, inside]), np.concatenate([np.zeros(len(surface)), depth])


__all__ = [
    "INTERIOR",
    "MAX_SHAPES",
    "SPACING",
    "carrier_boxes",
    "cloud",
    "interior_points",
    "surface_points",
]

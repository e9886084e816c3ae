"""Each link's collision geometry from a URDF, for ``fit_spheres.py``: meshes (OBJ, binary or
ASCII STL) and box, cylinder and sphere primitives, placed by ``<collision><origin>`` in the
URDF link frame and reduced to the convex hull PyBullet collides."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from sphere_hull import Hull, convex_hull

# A cylinder or sphere primitive is covered as a polytope that holds it: a prism on a regular
# polygon of this many sides circumscribing the circle, a subdivided icosahedron grown until
# its faces clear the sphere.
ROUND_SIDES = 32


@dataclass(frozen=True)
class LinkGeometry:
    """A link's collision geometry: its vertices and hull in the URDF link frame. ``source``
    names what it was made from (mesh files and scales, or primitives), so that links colliding
    the same single mesh can share a fit; ``rotation``/``translation`` place that mesh."""

    name: str
    source: tuple
    rotation: np.ndarray  # collision origin: link frame <- geometry frame (single shape)
    translation: np.ndarray
    vertices: np.ndarray  # (n, 3), link frame: every vertex PyBullet collides
    hull: Hull

    @property
    def extents(self) -> np.ndarray:
        """The hull's extents along its principal axes, longest first."""
        centred = self.hull.points - self.hull.points.mean(axis=0)
        axes = np.linalg.svd(centred, full_matrices=False)[2]
        spans = np.ptp(centred @ axes.T, axis=0)
        return np.sort(spans)[::-1]


def rpy_matrix(rpy: tuple[float, ...]) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr = math.cos(r), math.sin(r)
    cp, sp = math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def read_obj_vertices(path: Path) -> np.ndarray:
    """Every ``v`` line of a Wavefront OBJ (all its objects: PyBullet's hull holds them all)."""
    rows = [line.split()[1:4] for line in path.read_text().splitlines() if line.startswith("v ")]
    return np.array(rows, dtype=float)


def read_stl_vertices(path: Path) -> np.ndarray:
    """The triangle corners of a binary or ASCII STL. Binary STLs may begin with ``solid`` too,
    so the format is told by the size: 84 header bytes and 50 bytes per triangle."""
    data = path.read_bytes()
    if len(data) >= 84:
        count = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
        if len(data) == 84 + 50 * count:
            record = np.dtype([("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
            triangles = np.frombuffer(data, dtype=record, count=count, offset=84)
            return triangles["corners"].reshape(-1, 3).astype(float)
    rows = [line.split()[1:4] for line in data.decode("ascii", errors="replace").splitlines()
            if line.strip().startswith("vertex")]  # fmt: skip
    if not rows:
        raise ValueError(f"{path}: neither a binary nor an ASCII STL")
    return np.array(rows, dtype=float)


def read_mesh_vertices(path: Path) -> np.ndarray:
    suffix = path.suffix.lower()
    if suffix == ".obj":
        return read_obj_vertices(path)
    if suffix == ".stl":
        return read_stl_vertices(path)
    raise ValueError(f"{path}: mesh format {suffix!r} not read (OBJ and STL are)")


def box_vertices(size: tuple[float, ...]) -> np.ndarray:
    half = 0.5 * np.array(size)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    return corners * half


def cylinder_vertices(radius: float, length: float) -> np.ndarray:
    """A prism along z whose polygon circumscribes the circle (holds the cylinder)."""
    angles = 2 * np.pi * np.arange(ROUND_SIDES) / ROUND_SIDES
    ring = (
        radius / math.cos(math.pi / ROUND_SIDES) * np.column_stack([np.cos(angles), np.sin(angles)])
    )
    return np.concatenate([np.column_stack([ring, np.full(ROUND_SIDES, z)])
                           for z in (-0.5 * length, 0.5 * length)])  # fmt: skip


def sphere_vertices(radius: float) -> np.ndarray:
    """A subdivided icosahedron scaled so that every face plane clears the sphere."""
    t = (1 + math.sqrt(5)) / 2
    base = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                     [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]],
                    dtype=float)  # fmt: skip
    unit = base / np.linalg.norm(base, axis=1, keepdims=True)
    edges = {(i, j) for i in range(12) for j in range(i + 1, 12)
             if np.linalg.norm(unit[i] - unit[j]) < 1.1}  # fmt: skip
    mids = np.array([unit[i] + unit[j] for i, j in edges])
    points = np.concatenate([unit, mids / np.linalg.norm(mids, axis=1, keepdims=True)])
    return points * radius / convex_hull(points, np.random.default_rng(0)).offsets.min()


def _floats(text: str | None, default: str) -> tuple[float, ...]:
    return tuple(float(v) for v in (text or default).split())


def resolve_mesh(urdf: Path, filename: str) -> Path:
    """``package://P/...`` is looked up beside the URDF (pybullet_data's layout), then relative
    to it as a path."""
    return urdf.parent / filename.removeprefix("package://")


def _shape(urdf: Path, link: str, geometry: ET.Element) -> tuple[tuple, np.ndarray]:
    """(source, vertices) of one ``<geometry>`` in its own frame."""
    mesh, box = geometry.find("mesh"), geometry.find("box")
    cylinder, sphere = geometry.find("cylinder"), geometry.find("sphere")
    if mesh is not None:
        scale = _floats(mesh.get("scale"), "1 1 1")
        path = resolve_mesh(urdf, mesh.get("filename", ""))
        return ("mesh", path, scale), read_mesh_vertices(path) * scale
    if box is not None:
        size = _floats(box.get("size"), "0 0 0")
        return ("box", size), box_vertices(size)
    if cylinder is not None:
        r, length = float(cylinder.get("radius", 0)), float(cylinder.get("length", 0))
        return ("cylinder", r, length), cylinder_vertices(r, length)
    if sphere is not None:
        r = float(sphere.get("radius", 0))
        return ("sphere", r), sphere_vertices(r)
    raise ValueError(
        f"{urdf}: link {link}: collision geometry is not a mesh, box, cylinder or sphere"
    )


def read_links(urdf: Path, rng: np.random.Generator) -> dict[str, LinkGeometry]:
    """Each link with collision geometry, its vertices in its URDF link frame (origins and
    scales applied); a link with several ``<collision>`` elements gets the hull of them all."""
    links: dict[str, LinkGeometry] = {}
    for link in ET.parse(urdf).getroot().iter("link"):
        name = link.get("name", "")
        sources, parts = [], []
        rotation, translation = np.eye(3), np.zeros(3)
        for collision in link.findall("collision"):
            geometry = collision.find("geometry")
            if geometry is None:
                raise ValueError(f"{urdf}: link {name}: <collision> without <geometry>")
            source, vertices = _shape(urdf, name, geometry)
            origin = collision.find("origin")
            xyz = _floats(None if origin is None else origin.get("xyz"), "0 0 0")
            rpy = _floats(None if origin is None else origin.get("rpy"), "0 0 0")
            rotation, translation = rpy_matrix(rpy), np.array(xyz)
            sources.append(source)
            parts.append(vertices @ rotation.T + translation)
        if not parts:
            continue
        vertices = np.concatenate(parts)
        links[name] = LinkGeometry(
            name, tuple(sources), rotation, translation, vertices, convex_hull(vertices, rng)
        )
    return links

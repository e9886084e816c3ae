"""Convex hulls of collision meshes for ``fit_spheres.py``: an incremental 3-D hull, uniform
samples on and in it, and Euclidean distances to it (numpy only)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Hull:
    """A convex polytope: outward triangles and their planes (n . x <= d inside)."""

    points: np.ndarray  # (v, 3), the hull's vertices
    triangles: np.ndarray  # (f, 3) indices into points, counter-clockwise seen from outside
    normals: np.ndarray  # (f, 3) unit outward normals
    offsets: np.ndarray  # (f,)

    @property
    def corners(self) -> np.ndarray:
        """(f, 3, 3): the corners of each triangle."""
        return self.points[self.triangles]

    def plane_distance(self, x: np.ndarray) -> np.ndarray:
        """Max over face planes of the signed distance: -depth inside, a lower bound outside."""
        return (x @ self.normals.T - self.offsets).max(axis=-1)

    def depth(self, x: np.ndarray) -> np.ndarray:
        """Distance to the boundary of points inside (negative outside)."""
        return -self.plane_distance(x)


def _plane(points: np.ndarray, tri: tuple[int, int, int]) -> tuple[np.ndarray, float]:
    a, b, c = points[list(tri)]
    n = np.cross(b - a, c - a)
    norm = float(np.linalg.norm(n))
    if norm < 1e-14:
        raise ValueError("degenerate hull face")
    n = n / norm
    return n, float(n @ a)


def _initial_simplex(points: np.ndarray) -> list[int]:
    i0 = int(np.argmin(points[:, 0]))
    i1 = int(np.argmax(np.linalg.norm(points - points[i0], axis=1)))
    axis = (points[i1] - points[i0]) / np.linalg.norm(points[i1] - points[i0])
    rel = points - points[i0]
    i2 = int(np.argmax(np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)))
    n = np.cross(points[i1] - points[i0], points[i2] - points[i0])
    i3 = int(np.argmax(np.abs(rel @ n)))
    return [i0, i1, i2, i3]


JOGGLE_M = (
    1e-8  # CAD meshes have many coplanar points; jiggled by this they are in general position
)


def convex_hull(points: np.ndarray, rng: np.random.Generator, eps: float = 1e-12) -> Hull:
    """Incremental 3-D convex hull, adding the farthest outside point first, of the points each
    moved by up to JOGGLE_M (Qhull's joggle: coplanar points on a CAD mesh's flat faces
    otherwise make the visible faces ragged and the hull fold); the points lie within
    2 JOGGLE_M of the result (checked)."""
    unique = np.unique(points, axis=0)
    pts = unique + rng.uniform(-JOGGLE_M, JOGGLE_M, unique.shape)
    simplex = _initial_simplex(pts)
    centre = pts[simplex].mean(axis=0)
    faces: list[tuple[int, int, int]] = []
    for skip in range(4):
        a, b, c = (simplex[i] for i in range(4) if i != skip)
        n, d = _plane(pts, (a, b, c))
        faces.append((a, b, c) if n @ centre < d else (a, c, b))
    planes = [_plane(pts, f) for f in faces]
    outside = np.setdiff1d(np.arange(len(pts)), simplex)
    while outside.size:
        normals = np.array([n for n, _ in planes])
        offsets = np.array([d for _, d in planes])
        dist = pts[outside] @ normals.T - offsets
        keep = dist.max(axis=1) > eps
        outside, dist = outside[keep], dist[keep]
        if not outside.size:
            break
        row = int(np.argmax(dist.max(axis=1)))
        apex = int(outside[row])
        visible = _visible_region(faces, dist[row], eps)
        edges = {e for i in visible for e in _edges(faces[i])}
        horizon = [(a, b) for a, b in edges if (b, a) not in edges]
        faces = [f for i, f in enumerate(faces) if i not in visible]
        planes = [p for i, p in enumerate(planes) if i not in visible]
        for a, b in horizon:
            faces.append((a, b, apex))
            planes.append(_plane(pts, (a, b, apex)))
        outside = outside[outside != apex]
    return _compact_hull(pts, faces, planes, points)


def _visible_region(faces: list[tuple[int, int, int]], dist: np.ndarray, eps: float) -> set[int]:
    """The faces the apex sees, grown by adjacency from the one it is farthest above: near-flat
    CAD meshes have faces the apex sees by a rounding error on the far side of the hull, and a
    visible set that is not one connected patch breaks the horizon into several loops."""
    owner = {e: i for i, f in enumerate(faces) for e in _edges(f)}
    start = int(np.argmax(dist))
    visible, todo = {start}, [start]
    while todo:
        for a, b in _edges(faces[todo.pop()]):
            neighbour = owner[(b, a)]
            if neighbour not in visible and dist[neighbour] > eps:
                visible.add(neighbour)
                todo.append(neighbour)
    return visible


def _edges(face: tuple[int, int, int]) -> tuple[tuple[int, int], ...]:
    a, b, c = face
    return ((a, b), (b, c), (c, a))


def _compact_hull(
    pts: np.ndarray,
    faces: list[tuple[int, int, int]],
    planes: list[tuple[np.ndarray, float]],
    inputs: np.ndarray,
) -> Hull:
    used, triangles = np.unique(np.array(faces), return_inverse=True)
    hull = Hull(
        points=pts[used],
        triangles=triangles.reshape(-1, 3),
        normals=np.array([n for n, _ in planes]),
        offsets=np.array([d for _, d in planes]),
    )
    directed = {e for f in faces for e in _edges(f)}
    if len(directed) != 3 * len(faces) or any((b, a) not in directed for a, b in directed):
        raise ValueError("convex hull is not a closed 2-manifold")
    if len(used) - len(directed) // 2 + len(faces) != 2:
        raise ValueError("convex hull is not a sphere (Euler characteristic)")
    out = hull.plane_distance(inputs).max()
    if out > 2 * JOGGLE_M * np.sqrt(3):
        raise ValueError(f"an input point lies {out:.3g} m outside its convex hull")
    return hull


# --------------------------------------------------------------------------- sampling


def triangle_areas(corners: np.ndarray) -> np.ndarray:
    return 0.5 * np.linalg.norm(
        np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1
    )


def sample_surface(hull: Hull, n: int, rng: np.random.Generator) -> np.ndarray:
    """n points uniform on the hull's surface."""
    corners = hull.corners
    areas = triangle_areas(corners)
    tri = rng.choice(len(corners), size=n, p=areas / areas.sum())
    u, v = rng.random((2, n))
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    a, b, c = corners[tri, 0], corners[tri, 1], corners[tri, 2]
    return a + u[:, None] * (b - a) + v[:, None] * (c - a)


def sample_edges(hull: Hull, spacing: float) -> np.ndarray:
    """Points every `spacing` (or closer) along the hull's edges."""
    edges = np.sort(np.concatenate([hull.triangles[:, [i, (i + 1) % 3]] for i in range(3)]), 1)
    out = []
    for i, j in np.unique(edges, axis=0):
        a, b = hull.points[i], hull.points[j]
        m = max(1, math.ceil(np.linalg.norm(b - a) / spacing))
        out.append(a + np.linspace(0, 1, m + 1)[1:-1, None] * (b - a))
    return np.concatenate(out)


def sample_volume(hull: Hull, n: int, rng: np.random.Generator) -> np.ndarray:
    """n points uniform inside the hull (rejection from its bounding box)."""
    lo, hi = hull.points.min(axis=0), hull.points.max(axis=0)
    found: list[np.ndarray] = []
    count = 0
    while count < n:
        x = lo + (hi - lo) * rng.random((4 * n, 3))
        x = x[hull.plane_distance(x) <= 0]
        found.append(x)
        count += len(x)
    return np.concatenate(found)[:n]


def sample_sphere(n: int, rng: np.random.Generator) -> np.ndarray:
    x = rng.normal(size=(n, 3))
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def subdivide(hull: Hull, edge: float) -> np.ndarray:
    """(t, 3, 3): the hull's triangles bisected at their longest edges until no edge exceeds
    `edge`."""
    done = []
    todo = hull.corners
    while len(todo):
        lengths = np.linalg.norm(todo - np.roll(todo, -1, axis=1), axis=2)  # edge i: i -> i + 1
        split = lengths.max(axis=1) > edge
        done.append(todo[~split])
        todo, lengths = todo[split], lengths[split]
        i = lengths.argmax(axis=1)  # rotate so that the longest edge is corner 0 -> corner 1
        rows = np.arange(len(todo))[:, None]
        tri = todo[rows, (i[:, None] + np.arange(3)) % 3]
        mid = 0.5 * (tri[:, 0] + tri[:, 1])
        todo = np.concatenate(
            [np.stack([tri[:, 0], mid, tri[:, 2]], 1), np.stack([mid, tri[:, 1], tri[:, 2]], 1)]
        )
    return np.concatenate(done)


# --------------------------------------------------------------------------- distances


def _segment_distance(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((x - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    return np.linalg.norm(x - (a + t[..., None] * ab), axis=-1)


def surface_distance(x: np.ndarray, hull: Hull, chunk: int = 1000) -> np.ndarray:
    """Euclidean distance of points to the hull's surface (to the hull, for points outside)."""
    corners = hull.corners
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    out = np.empty(len(x))
    for s in range(0, len(x), chunk):
        p = x[s : s + chunk, None, :]
        signed = ((p - a) * hull.normals).sum(-1)
        q = p - signed[..., None] * hull.normals
        inside = np.ones(q.shape[:2], dtype=bool)
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= (np.cross(v - u, q - u) * hull.normals).sum(-1) >= 0
        d_edge = np.minimum.reduce(
            [_segment_distance(p, a, b), _segment_distance(p, b, c), _segment_distance(p, c, a)]
        )
        out[s : s + chunk] = np.where(inside, np.abs(signed), d_edge).min(axis=1)
    return out


def hull_distance(x: np.ndarray, hull: Hull) -> np.ndarray:
    """Euclidean distance of points to the hull (0 inside)."""
    out = np.zeros(len(x))
    outside = hull.plane_distance(x) > 0
    if outside.any():
        out[outside] = surface_distance(x[outside], hull)
    return out


def pairwise(x: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(len(x), len(centres)) Euclidean distances (via |x|^2 + |c|^2 - 2 x.c: error < 1e-8 m)."""
    sq = (x * x).sum(axis=1)[:, None] + (centres * centres).sum(axis=1) - 2 * x @ centres.T
    return np.sqrt(np.maximum(sq, 0.0))

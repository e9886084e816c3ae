"""Fit a conservative, tight sphere model of the Franka Panda's collision geometry.

Usage::

    python scripts/fit_spheres.py [--urdf PATH] [--out PATH] [--seed N] [--margin M]
                                  [--check-pybullet]

Input is the Panda URDF that PyBullet ships (``franka_panda/panda.urdf`` under
``pybullet_data.getDataPath()``). PyBullet collides each collision OBJ as the convex hull of its
vertices, so the geometry to cover is, per link, that hull placed by the ``<collision><origin>``
in the URDF link frame (the frame ``getLinkState(...)[4:6]`` reports, not the inertial frame).
PyBullet also grows mesh shapes by a 1 mm collision margin; the radii are grown by ``--margin``
(default that 1 mm) so that the spheres hold PyBullet's geometry, not just the hull.

Output (JSON, numbers rounded to 5 decimals, radii rounded up) maps each link to a list of
``[x, y, z, r]`` spheres in its link frame, plus per-link fit statistics.

Method (numpy only, deterministic from ``--seed``):

1. Hull. The convex hull of the mesh vertices, by an incremental algorithm (farthest point
   first). Most of these OBJs are nearly but not exactly convex (``link6.obj`` is not convex at
   all), so their faces are not used.
2. Overshoot. For a ball with centre ``c`` inside a convex hull ``H`` at depth ``d(c)`` (distance
   to the nearest face plane), the farthest its points get from ``H`` is exactly ``r - d(c)``
   (along the nearest face's normal), and the farthest a union of balls gets is the max over its
   balls. So a surface point ``p`` costs sphere ``j`` the overshoot ``|p - c_j| - d(c_j)``, and
   the model's overshoot is the max over points of their least cost.
3. Fit, for each sphere count ``k`` in the link's range (``BUDGETS``). Fit points: the hull's
   vertices, points on its edges and faces and inside it; candidate centres: points inside it.
   A greedy set cover (a candidate covers the points within ``d(c) + delta``), bisected on
   ``delta``, gives at most ``k`` starting centres; Adam descent then minimises the max over
   points of the least cost (plus a fraction of its mean), with max, min and ``d`` smoothed by
   log-sum-exp at an annealed temperature. Each point goes to the sphere of least cost and each
   radius is the farthest point it got.
4. Sphere count: the fewest within the link's target overshoot, else the fewest within
   ``MIN_GAIN_M`` of the best count's. The chosen centres are refined on denser points. A link
   colliding the same mesh as an earlier one (the right finger) gets that link's centres, moved.
5. Certified coverage. The hull surface is bisected into triangles with edges of at most
   ``CERT_EDGE_M``; a ball holding a triangle's three corners holds the triangle, so each
   triangle (and each of 5,000 interior points) goes to the sphere of least cost for its corners
   and each radius is the farthest corner it got. This covers every surface point, not just
   samples. Then the margin is added; centres are rounded to 5 decimals and radii rounded up
   past the centre's rounding shift, and the certificate is re-checked.
6. Verification (asserted): 0 points farther than 1e-6 m outside the spheres among 20,000 fresh
   points on the hull surface, 20,000 inside it, the hull's vertices and the mesh's vertices.
   Reported overshoot (from the hull, margin included): max is the exact ``max_j r_j - d(c_j)``
   (cross-checked by sampling); mean is the mean Euclidean distance to the hull of points sampled
   uniformly on the surface of the union of the spheres.

``--check-pybullet`` checks the spheres in ``--out`` (fitting them first if the file is missing)
in a PyBullet DIRECT client over 200 random joint configurations: spheres placed by each link's
``getLinkState(...)[4:6]`` must hold every collision mesh vertex placed independently by
PyBullet's own inertial frame and ``getCollisionShapeData`` frame (the same test with spheres
wrongly placed by the inertial frame must fail), and no point on the union's surface may be
inside the link by PyBullet's ``getClosestPoints`` (a 0.1 mm probe sphere).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # small matrices: threads only cost CPU

import numpy as np

LINKS = (
    "panda_link0",
    "panda_link1",
    "panda_link2",
    "panda_link3",
    "panda_link4",
    "panda_link5",
    "panda_link6",
    "panda_link7",
    "panda_hand",
    "panda_leftfinger",
    "panda_rightfinger",
)
# Per link: (fewest spheres, most spheres, overshoot target in m, before the margin).
ARM = (4, 8, 0.015)
BUDGETS: dict[str, tuple[int, int, float]] = {
    **{name: ARM for name in LINKS[:8]},
    "panda_hand": (5, 10, 0.010),
    "panda_leftfinger": (2, 10, 0.005),
    "panda_rightfinger": (2, 10, 0.005),
}
MIN_GAIN_M = 0.0015  # short of the target: fewest spheres within this of the best count's fit
CERT_EDGE_M = 0.0015  # edge length of the triangles that certify surface coverage
TOL_M = 1e-6  # coverage tolerance
# PyBullet collides a URDF mesh as its convex hull grown by a collision margin of 1 mm (measured:
# a point 5 mm below link0's base face is 4 mm from it), so radii are grown by this much.
PYBULLET_MARGIN_M = 0.001
N_VERIFY = 20_000  # verification points per link, on the surface and inside
DECIMALS = 5
REPO = Path(__file__).resolve().parent.parent
DEFAULT_OUT = REPO / "shycobra_cli/worlds/robots/data/panda_spheres.json"
URDF_NAME = "franka_panda/panda.urdf"


# --------------------------------------------------------------------------- URDF and meshes


@dataclass(frozen=True)
class LinkGeometry:
    """A link's collision mesh: its vertices and hull in the URDF link frame."""

    name: str
    mesh_path: Path
    scale: tuple[float, ...]
    rotation: np.ndarray  # collision origin: link frame <- mesh frame
    translation: np.ndarray
    mesh_vertices: np.ndarray  # (n, 3), link frame
    hull: Hull

    @property
    def mesh_key(self) -> tuple[Path, tuple[float, ...]]:
        return self.mesh_path, self.scale


def default_urdf() -> Path:
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / URDF_NAME


def rpy_matrix(rpy: tuple[float, float, float]) -> np.ndarray:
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
    rows = [line.split()[1:4] for line in path.read_text().splitlines() if line.startswith("v ")]
    return np.array(rows, dtype=float)


def resolve_mesh(urdf: Path, filename: str) -> Path:
    return urdf.parent / filename.removeprefix("package://")


def _floats(text: str | None, default: str) -> tuple[float, ...]:
    return tuple(float(v) for v in (text or default).split())


def read_links(urdf: Path) -> dict[str, LinkGeometry]:
    """Each link's collision mesh vertices in its URDF link frame (origin and scale applied)."""
    links: dict[str, LinkGeometry] = {}
    for link in ET.parse(urdf).getroot().iter("link"):
        collisions = link.findall("collision")
        if not collisions:
            continue
        if len(collisions) > 1:
            raise ValueError(f"{link.get('name')}: more than one <collision>")
        collision = collisions[0]
        mesh = collision.find("geometry/mesh")
        if mesh is None:
            raise ValueError(f"{link.get('name')}: collision geometry is not a mesh")
        origin = collision.find("origin")
        xyz = _floats(None if origin is None else origin.get("xyz"), "0 0 0")
        rpy = _floats(None if origin is None else origin.get("rpy"), "0 0 0")
        scale = _floats(mesh.get("scale"), "1 1 1")
        path = resolve_mesh(urdf, mesh.get("filename", ""))
        rotation, translation = rpy_matrix(rpy), np.array(xyz)
        vertices = (read_obj_vertices(path) * scale) @ rotation.T + translation
        name = link.get("name", "")
        hull = convex_hull(vertices)
        links[name] = LinkGeometry(name, path, scale, rotation, translation, vertices, hull)
    return links


# --------------------------------------------------------------------------- convex hull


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


def convex_hull(points: np.ndarray, eps: float = 1e-10) -> Hull:
    """Incremental 3-D convex hull, adding the farthest outside point first."""
    pts = np.unique(points, axis=0)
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
        visible = set(np.flatnonzero(dist[row] > eps).tolist())
        edges = {e for i in visible for e in _edges(faces[i])}
        horizon = [(a, b) for a, b in edges if (b, a) not in edges]
        faces = [f for i, f in enumerate(faces) if i not in visible]
        planes = [p for i, p in enumerate(planes) if i not in visible]
        for a, b in horizon:
            faces.append((a, b, apex))
            planes.append(_plane(pts, (a, b, apex)))
        outside = outside[outside != apex]
    return _compact_hull(pts, faces, planes, points)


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
    if hull.plane_distance(inputs).max() > 1e-9:
        raise ValueError("an input point lies outside its convex hull")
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


# --------------------------------------------------------------------------- fitting


@dataclass(frozen=True)
class Spheres:
    centres: np.ndarray  # (k, 3)
    radii: np.ndarray  # (k,)

    def __len__(self) -> int:
        return len(self.radii)

    def gap(self, x: np.ndarray) -> np.ndarray:
        """How far each point lies outside the union (<= 0 inside)."""
        return (pairwise(x, self.centres) - self.radii).min(axis=1)

    def overshoot(self, hull: Hull) -> np.ndarray:
        """Exact per-sphere overshoot r - depth(c) (centres inside the hull)."""
        return self.radii - hull.depth(self.centres)

    def as_rows(self) -> list[list[float]]:
        rows = np.column_stack([self.centres, self.radii]) + 0.0  # no -0.0
        return rows.tolist()


@dataclass(frozen=True)
class Schedule:
    """Annealing of the smooth minimax: temperatures and Adam step sizes, in m."""

    iterations: int = 300
    tau: tuple[float, float] = (0.004, 0.0002)
    step: tuple[float, float] = (0.002, 0.0001)
    mean_weight: float = 0.3  # weight of the mean least overshoot next to the (soft) max


def fit_points(hull: Hull, rng: np.random.Generator) -> np.ndarray:
    """Points the spheres must cover while fitting: vertices, edges, faces, inside."""
    size = float(np.linalg.norm(hull.points.max(axis=0) - hull.points.min(axis=0)))
    return np.concatenate(
        [
            hull.points,
            sample_edges(hull, size / 50),
            sample_surface(hull, 2000, rng),
            sample_volume(hull, 200, rng),
        ]
    )


def greedy_cover(cost: np.ndarray, delta: float, k_max: int) -> list[int] | None:
    """Candidates (rows) covering all points (columns) at cost <= delta, or None if > k_max."""
    covers = (cost <= delta).astype(np.float32)
    uncovered = np.ones(cost.shape[1], dtype=np.float32)
    chosen: list[int] = []
    while uncovered.any():
        gain = covers @ uncovered
        best = int(np.argmax(gain))
        if len(chosen) == k_max or gain[best] == 0:
            return None
        chosen.append(best)
        uncovered *= 1 - covers[best]
    return chosen


def initial_centres(points: np.ndarray, hull: Hull, candidates: np.ndarray, k: int) -> np.ndarray:
    """At most k centres from a greedy set cover, bisecting on the overshoot allowed."""
    cost = pairwise(candidates, points) - hull.depth(candidates)[:, None]
    lo, hi = 0.0, float(cost.max(axis=1).min())
    best = [int(np.argmin(cost.max(axis=1)))]
    for _ in range(25):
        mid = 0.5 * (lo + hi)
        chosen = greedy_cover(cost, mid, k)
        if chosen is None:
            lo = mid
        else:
            hi, best = mid, chosen
    return candidates[best]


def _soft_max(x: np.ndarray, tau: float, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """tau * log-sum-exp(x / tau) along axis, and its gradient (softmax weights)."""
    top = x.max(axis=axis, keepdims=True)
    e = np.exp((x - top) / tau)
    total = e.sum(axis=axis, keepdims=True)
    return (top + tau * np.log(total)).squeeze(axis), e / total


def _pull_inside(centres: np.ndarray, hull: Hull, depth: float) -> np.ndarray:
    """Move centres shallower than `depth` towards the hull's vertex centroid."""
    centroid = hull.points.mean(axis=0)
    out = centres.copy()
    for j in np.flatnonzero(hull.depth(centres) < depth):
        while hull.depth(out[j : j + 1])[0] < depth:
            out[j] = centroid + 0.9 * (out[j] - centroid)
    return out


def minimax_centres(
    points: np.ndarray, hull: Hull, centres: np.ndarray, schedule: Schedule
) -> np.ndarray:
    """Adam descent of a smoothed  max_p min_j (|p - c_j| - depth(c_j))  (+ its mean over p).

    Max, min and depth (a min over face planes) are replaced by log-sum-exp at a temperature
    annealed from schedule.tau[0] to schedule.tau[1]."""
    c = centres.copy()
    m1, m2 = np.zeros_like(c), np.zeros_like(c)
    sq_points = (points * points).sum(axis=1)
    for it in range(schedule.iterations):
        f = it / max(1, schedule.iterations - 1)
        tau = schedule.tau[0] * (schedule.tau[1] / schedule.tau[0]) ** f
        step = schedule.step[0] * (schedule.step[1] / schedule.step[0]) ** f
        neg_depth, face_w = _soft_max(c @ hull.normals.T - hull.offsets, tau, axis=1)
        dist = np.sqrt(np.maximum(sq_points[:, None] + (c * c).sum(1) - 2 * points @ c.T, 1e-24))
        neg_least, sphere_w = _soft_max(-(dist + neg_depth), tau, axis=1)
        _, point_w = _soft_max(-neg_least, tau, axis=0)
        weight = (point_w + schedule.mean_weight / len(points))[:, None] * sphere_w
        per_dist = weight / dist
        # d/dc_j of |p - c_j| is (c_j - p) / |p - c_j|; of -depth(c_j), the mean face normal
        grad = per_dist.sum(0)[:, None] * c - per_dist.T @ points
        grad += weight.sum(axis=0)[:, None] * (face_w @ hull.normals)
        m1 = 0.9 * m1 + 0.1 * grad
        m2 = 0.999 * m2 + 0.001 * grad**2
        c -= step * (m1 / (1 - 0.9 ** (it + 1))) / (np.sqrt(m2 / (1 - 0.999 ** (it + 1))) + 1e-12)
        c = _pull_inside(c, hull, 1e-4)
    return c


def assign_radii(points: np.ndarray, hull: Hull, centres: np.ndarray) -> Spheres:
    """Each point to the sphere needing least overshoot; radius = farthest assigned point."""
    dist = pairwise(points, centres)
    owner = (dist - hull.depth(centres)).argmin(axis=1)
    keep = np.unique(owner)
    radii = np.array([dist[owner == j, j].max() for j in keep])
    return Spheres(centres[keep], radii)


def fit_k(
    points: np.ndarray, hull: Hull, candidates: np.ndarray, k: int, schedule: Schedule
) -> Spheres:
    start = initial_centres(points, hull, candidates, k)
    return assign_radii(points, hull, minimax_centres(points, hull, start, schedule))


def choose_count(worst: dict[int, float], target: float) -> int:
    """Fewest spheres within the target overshoot, else fewest within MIN_GAIN_M of the best."""
    within = [k for k, w in worst.items() if w <= target]
    if within:
        return min(within)
    best = min(worst.values())
    return min(k for k, w in worst.items() if w <= best + MIN_GAIN_M)


# --------------------------------------------------------------------------- coverage


def _farthest_corner(triangles: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """(t, k): distance from each centre to the farthest corner of each triangle."""
    return np.linalg.norm(triangles[:, :, None, :] - centres, axis=3).max(axis=1)


def certified_radii(
    centres: np.ndarray, hull: Hull, triangles: np.ndarray, chunk: int = 20_000
) -> Spheres:
    """Radii such that one sphere holds all corners, hence all points, of each triangle: each
    triangle goes to the sphere that needs least overshoot for it. Spheres given none go."""
    depth = hull.depth(centres)
    radii = np.zeros(len(centres))
    for s in range(0, len(triangles), chunk):
        far = _farthest_corner(triangles[s : s + chunk], centres)
        owner = (far - depth).argmin(axis=1)
        np.maximum.at(radii, owner, far[np.arange(len(far)), owner])
    keep = radii > 0
    return Spheres(centres[keep], radii[keep])


def uncovered_triangles(spheres: Spheres, triangles: np.ndarray, chunk: int = 20_000) -> int:
    """Triangles no single sphere holds all corners of."""
    count = 0
    for s in range(0, len(triangles), chunk):
        far = _farthest_corner(triangles[s : s + chunk], spheres.centres)
        count += int(((far - spheres.radii).min(axis=1) > 0).sum())
    return count


def round_up(spheres: Spheres) -> Spheres:
    """Centres to DECIMALS; radii grown by the centre's rounding shift, then rounded up."""
    scale = 10.0**DECIMALS
    centres = np.round(spheres.centres, DECIMALS)
    shift = np.linalg.norm(centres - spheres.centres, axis=1)
    radii = np.ceil((spheres.radii + shift + 1e-9) * scale) / scale
    return Spheres(centres, np.round(radii, DECIMALS))


def verify_coverage(
    spheres: Spheres, geom: LinkGeometry, rng: np.random.Generator
) -> dict[str, int]:
    """Uncovered (beyond TOL_M) fresh surface and interior samples and hull / mesh vertices."""
    sets = {
        "surface": sample_surface(geom.hull, N_VERIFY, rng),
        "interior": sample_volume(geom.hull, N_VERIFY, rng),
        "hull_vertices": geom.hull.points,
        "mesh_vertices": geom.mesh_vertices,
    }
    return {name: int((spheres.gap(x) > TOL_M).sum()) for name, x in sets.items()}


def union_surface(spheres: Spheres, n: int, rng: np.random.Generator) -> np.ndarray:
    """About n points on the surface of the union of the spheres, uniform by area."""
    counts = np.ceil(n * spheres.radii**2 / (spheres.radii**2).sum()).astype(int)
    out = []
    for j, (c, r) in enumerate(zip(spheres.centres, spheres.radii, strict=True)):
        x = c + r * sample_sphere(int(counts[j]), rng)
        others = np.delete(np.arange(len(spheres)), j)
        inside = (pairwise(x, spheres.centres[others]) < spheres.radii[others]).any(axis=1)
        out.append(x[~inside])
    return np.concatenate(out)


def overshoot_stats(
    spheres: Spheres, hull: Hull, rng: np.random.Generator, n: int = 20_000
) -> dict[str, float]:
    """Exact max overshoot, and the max and mean distance to the hull of union surface samples."""
    outside = hull_distance(union_surface(spheres, n, rng), hull)
    return {
        "max_outside_m": float(spheres.overshoot(hull).max()),
        "sampled_max_outside_m": float(outside.max()),
        "mean_outside_m": float(outside.mean()),
    }


# --------------------------------------------------------------------------- per link


COARSE = Schedule()
FINE = Schedule(iterations=150, tau=(0.0005, 0.0001), step=(0.0005, 0.00005))


@dataclass(frozen=True)
class LinkFit:
    spheres: Spheres  # rounded
    tried: dict[int, float]  # sphere count -> max overshoot of the coarse fit (no margin)
    stats: dict[str, float]


def dense_points(hull: Hull, rng: np.random.Generator) -> np.ndarray:
    size = float(np.linalg.norm(hull.points.max(axis=0) - hull.points.min(axis=0)))
    return np.concatenate(
        [hull.points, sample_edges(hull, size / 200), sample_surface(hull, 10_000, rng)]
    )


def fit_centres(
    geom: LinkGeometry, rng: np.random.Generator
) -> tuple[np.ndarray, dict[int, float]]:
    """Centres for the chosen sphere count, and the max overshoot of each count tried."""
    hull = geom.hull
    lo, hi, target = BUDGETS[geom.name]
    points, candidates = fit_points(hull, rng), sample_volume(hull, 1000, rng)
    fits = {k: fit_k(points, hull, candidates, k, COARSE) for k in range(lo, hi + 1)}
    tried = {k: float(s.overshoot(hull).max()) for k, s in fits.items()}
    chosen = fits[choose_count(tried, target)]
    return minimax_centres(dense_points(hull, rng), hull, chosen.centres, FINE), tried


def transfer(centres: np.ndarray, source: LinkGeometry, target: LinkGeometry) -> np.ndarray:
    """Centres fitted to `source`'s mesh, moved to `target`, which collides the same mesh."""
    rot = target.rotation @ source.rotation.T
    return (centres - source.translation) @ rot.T + target.translation


def fit_link(
    geom: LinkGeometry, rng: np.random.Generator, margin: float, centres: np.ndarray | None = None
) -> tuple[LinkFit, np.ndarray]:
    """Fit (or, given centres, only size), certify, grow by the margin, round and verify one
    link's spheres."""
    tried: dict[int, float] = {}
    if centres is None:
        centres, tried = fit_centres(geom, rng)
    inside = sample_volume(geom.hull, 5000, rng)
    triangles = np.concatenate(
        [subdivide(geom.hull, CERT_EDGE_M), np.repeat(inside[:, None], 3, 1)]
    )
    certified = certified_radii(centres, geom.hull, triangles)
    spheres = round_up(Spheres(certified.centres, certified.radii + margin))
    if uncovered_triangles(spheres, triangles):
        raise AssertionError(f"{geom.name}: rounded spheres leave triangles uncovered")
    uncovered = verify_coverage(spheres, geom, rng)
    if any(uncovered.values()):
        raise AssertionError(f"{geom.name}: uncovered points {uncovered}")
    return LinkFit(spheres, tried, overshoot_stats(spheres, geom.hull, rng)), centres


def fit_all(links: dict[str, LinkGeometry], seed: int, margin: float) -> dict[str, LinkFit]:
    """Fit every link; a link colliding the same mesh as an earlier one reuses its centres."""
    fits: dict[str, LinkFit] = {}
    fitted: dict[tuple[Path, tuple[float, ...]], tuple[LinkGeometry, np.ndarray]] = {}
    for i, name in enumerate(LINKS):
        geom = links[name]
        rng = np.random.default_rng([seed, i])
        start = time.perf_counter()
        source = fitted.get(geom.mesh_key)
        centres = None if source is None else transfer(source[1], source[0], geom)
        fits[name], centres = fit_link(geom, rng, margin, centres)
        fitted.setdefault(geom.mesh_key, (geom, centres))
        print(f"{_summary(name, fits[name])}  ({time.perf_counter() - start:.1f} s)", flush=True)
    return fits


def _summary(name: str, fit: LinkFit) -> str:
    tried = " ".join(f"{k}:{1000 * w:.1f}" for k, w in fit.tried.items()) or "(mirrors)"
    st = fit.stats
    return (
        f"{name:18s} {len(fit.spheres):2d} spheres  max {1000 * st['max_outside_m']:5.1f} mm "
        f"(sampled {1000 * st['sampled_max_outside_m']:5.1f})  mean "
        f"{1000 * st['mean_outside_m']:4.1f} mm  tried [{tried}]"
    )


def to_json(fits: dict[str, LinkFit], urdf: Path, seed: int, margin: float) -> dict:
    command = f"scripts/fit_spheres.py --seed {seed}"
    if margin != PYBULLET_MARGIN_M:
        command += f" --margin {margin}"
    return {
        "urdf": _urdf_label(urdf),
        "generated_by": command,
        "units": "m, URDF link frames",
        "collision_margin_m": margin,
        "links": {name: fit.spheres.as_rows() for name, fit in fits.items()},
        "fit": {
            name: {
                "spheres": len(fit.spheres),
                "max_outside_m": round(fit.stats["max_outside_m"], DECIMALS),
                "mean_outside_m": round(fit.stats["mean_outside_m"], DECIMALS),
            }
            for name, fit in fits.items()
        },
    }


def dumps(data: dict) -> str:
    """JSON with one line per sphere and per link's fit statistics."""
    lines = ["{"]
    for i, (key, value) in enumerate(data.items()):
        comma = "," if i < len(data) - 1 else ""
        if isinstance(value, dict):
            lines.append(f" {json.dumps(key)}: {{")
            for j, (name, entry) in enumerate(value.items()):
                inner = "," if j < len(value) - 1 else ""
                if isinstance(entry, list):
                    rows = ",\n".join(f"   {json.dumps(row)}" for row in entry)
                    lines.append(f"  {json.dumps(name)}: [\n{rows}\n  ]{inner}")
                else:
                    lines.append(f"  {json.dumps(name)}: {json.dumps(entry)}{inner}")
            lines.append(f" }}{comma}")
        else:
            lines.append(f" {json.dumps(key)}: {json.dumps(value)}{comma}")
    return "\n".join(lines + ["}"]) + "\n"


def _urdf_label(urdf: Path) -> str:
    try:
        return urdf.resolve().relative_to(default_urdf().resolve().parents[1]).as_posix()
    except ValueError:
        return str(urdf)


def load_model(path: Path) -> dict[str, Spheres]:
    data = json.loads(path.read_text())
    model = {}
    for name, rows in data["links"].items():
        arr = np.array(rows, dtype=float).reshape(-1, 4)
        model[name] = Spheres(arr[:, :3], arr[:, 3])
    return model


# --------------------------------------------------------------------------- PyBullet check

CHECK_CONFIGS = 200
CHECK_TOL_M = 1e-5  # getLinkState's link frame comes in single precision
PROBES_PER_LINK = 10  # union-surface points probed per link and configuration


def _quat_matrix(q: tuple[float, ...]) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _place(points: np.ndarray, pose: tuple) -> np.ndarray:
    return points @ _quat_matrix(pose[1]).T + np.array(pose[0])


def check_pybullet(urdf: Path, model: dict[str, Spheres], seed: int) -> dict[str, float]:
    """Place spheres by getLinkState[4:6] and the collision meshes by PyBullet's own inertial
    frame and collision-shape frame in random configurations; count mesh vertices outside the
    spheres, the same with spheres wrongly placed by the inertial frame (a control that must
    fail), and probe the union's surface for points PyBullet finds inside the link."""
    import pybullet as pb

    rng = np.random.default_rng(seed)
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=cid)
        index = {pb.getBodyInfo(body, physicsClientId=cid)[0].decode(): -1}
        joints = []
        for j in range(pb.getNumJoints(body, physicsClientId=cid)):
            info = pb.getJointInfo(body, j, physicsClientId=cid)
            index[info[12].decode()] = j
            if info[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC):
                joints.append((j, info[8], info[9]))
        meshes = {name: _pybullet_mesh(pb, body, index[name], cid) for name in model}
        surfaces = {name: union_surface(s, 2000, rng) for name, s in model.items()}
        probe_shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=1e-4, physicsClientId=cid)
        probe = pb.createMultiBody(0, probe_shape, physicsClientId=cid)
        worst_gap, outside, wrong_frame, probes_in, probe_dist = -np.inf, 0, 0, 0, []
        vertices_checked = 0
        for _ in range(CHECK_CONFIGS):
            for j, lo, hi in joints:
                pb.resetJointState(body, j, rng.uniform(lo, hi), physicsClientId=cid)
            for name, spheres in model.items():
                frame, inertial = _link_frames(pb, body, index[name], cid)
                verts = np.concatenate(
                    [_place(_place(v, local), inertial) for v, local in meshes[name]]
                )
                vertices_checked += len(verts)
                placed = Spheres(_place(spheres.centres, frame), spheres.radii)
                gap = placed.gap(verts)
                worst_gap = max(worst_gap, float(gap.max()))
                outside += int((gap > CHECK_TOL_M).sum())
                wrong = Spheres(_place(spheres.centres, inertial), spheres.radii)
                wrong_frame += int((wrong.gap(verts) > CHECK_TOL_M).sum())
                pick = rng.choice(len(surfaces[name]), PROBES_PER_LINK, replace=False)
                for x in _place(surfaces[name][pick], frame):
                    d = _probe_distance(pb, body, index[name], probe, x, cid)
                    probe_dist.append(d)
                    probes_in += int(d < -CHECK_TOL_M)
    finally:
        pb.disconnect(cid)
    dist = np.array(probe_dist)
    return {
        "configurations": CHECK_CONFIGS,
        "vertices_checked": vertices_checked,
        "max_vertex_gap_m": worst_gap,
        "vertices_outside": outside,
        "vertices_outside_if_inertial_frame": wrong_frame,
        "probes": len(dist),
        "probes_inside_link": probes_in,
        "probe_min_distance_m": float(dist.min()),
        "probe_mean_distance_m": float(dist.mean()),
    }


def _pybullet_mesh(pb, body: int, link: int, cid: int) -> list[tuple[np.ndarray, tuple]]:
    """Each collision mesh's scaled vertices with its frame relative to the inertial frame."""
    out = []
    for shape in pb.getCollisionShapeData(body, link, physicsClientId=cid):
        if shape[2] != pb.GEOM_MESH:
            raise ValueError(f"link {link}: collision shape {shape[2]} is not a mesh")
        vertices = read_obj_vertices(Path(shape[4].decode())) * np.array(shape[3])
        out.append((vertices, (shape[5], shape[6])))
    return out


def _link_frames(pb, body: int, link: int, cid: int) -> tuple[tuple, tuple]:
    """The URDF link frame and the inertial frame, in the world."""
    if link >= 0:
        state = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=cid)
        return (state[4], state[5]), (state[0], state[1])
    inertial = pb.getBasePositionAndOrientation(body, physicsClientId=cid)
    local = pb.getDynamicsInfo(body, -1, physicsClientId=cid)[3:5]
    frame = pb.multiplyTransforms(*inertial, *pb.invertTransform(*local))
    return frame, inertial


def _probe_distance(pb, body: int, link: int, probe: int, x: np.ndarray, cid: int) -> float:
    """PyBullet's distance from point x to the link (negative: inside), up to 5 cm."""
    pb.resetBasePositionAndOrientation(probe, x.tolist(), (0, 0, 0, 1), physicsClientId=cid)
    hits = pb.getClosestPoints(probe, body, 0.05, linkIndexB=link, physicsClientId=cid)
    return min((h[8] for h in hits), default=0.05) + 1e-4


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--urdf", type=Path, default=None, help="default: pybullet_data's Panda")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--margin",
        type=float,
        default=PYBULLET_MARGIN_M,
        help="grow the radii by this (default: PyBullet's mesh collision margin, 0.001 m)",
    )
    parser.add_argument(
        "--check-pybullet",
        action="store_true",
        help="check the spheres in --out against PyBullet (fitting them first if it is missing)",
    )
    args = parser.parse_args(argv)
    urdf = args.urdf or default_urdf()
    start = time.perf_counter()
    if not (args.check_pybullet and args.out.exists()):
        fits = fit_all(read_links(urdf), args.seed, args.margin)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        data = to_json(fits, urdf, args.seed, args.margin)
        args.out.write_text(dumps(data))
        total = sum(len(f.spheres) for f in fits.values())
        print(f"{total} spheres -> {args.out}  ({time.perf_counter() - start:.1f} s)")
    if args.check_pybullet:
        report = check_pybullet(urdf, load_model(args.out), args.seed)
        print(json.dumps(report, indent=1))
        if report["vertices_outside"] or report["probes_inside_link"]:
            return 1
        if not report["vertices_outside_if_inertial_frame"]:
            print("control failed: spheres placed by the inertial frame also cover the meshes")
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

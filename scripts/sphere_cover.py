"""Sphere covers of a convex hull for ``fit_spheres.py``: a greedy set cover and a smoothed
minimax descent place the centres, certified radii cover every surface point, and the
overshoot (how far the spheres stick out of the hull) is measured."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from sphere_hull import (
    Hull,
    hull_distance,
    pairwise,
    sample_edges,
    sample_sphere,
    sample_surface,
    sample_volume,
)

MIN_GAIN_M = 0.0015  # short of the target: fewest spheres within this of the best count's fit
TOL_M = 1e-6  # coverage tolerance
N_VERIFY = 20_000  # verification points per link, on the surface and inside
DECIMALS = 5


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
    spheres: Spheres, hull: Hull, vertices: np.ndarray, rng: np.random.Generator
) -> dict[str, int]:
    """Uncovered (beyond TOL_M) fresh surface and interior samples and hull / mesh vertices."""
    sets = {
        "surface": sample_surface(hull, N_VERIFY, rng),
        "interior": sample_volume(hull, N_VERIFY, rng),
        "hull_vertices": hull.points,
        "mesh_vertices": vertices,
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

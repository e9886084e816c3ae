"""Fit a conservative, tight sphere model of a robot's collision geometry from its URDF.

Usage::

    python scripts/fit_spheres.py [--urdf PATH] [--out PATH] [--seed N] [--margin M]
                                  [--check-pybullet]

``--urdf`` is a path or ``pybullet_data:PATH`` (a file of PyBullet's data wheel); the default
is the Panda (``pybullet_data:franka_panda/panda.urdf``), and ``--out`` defaults to
``shycobra_cli/worlds/robots/data/<URDF stem>_spheres.json``. Every link with a
``<collision>`` is fitted (``link_geometry.py``): meshes (OBJ, binary or ASCII STL) and box,
cylinder and sphere primitives. PyBullet collides each collision mesh as the convex hull of its
vertices, so the geometry to cover is, per link, that hull placed by the ``<collision><origin>``
in the URDF link frame (the frame ``getLinkState(...)[4:6]`` reports, not the inertial frame);
a link with several collision shapes is covered as the hull of them all. PyBullet also grows
mesh shapes by a 1 mm collision margin; the radii are grown by ``--margin`` (default that 1 mm)
so that the spheres hold PyBullet's geometry, not just the hull.

Output (JSON, numbers rounded to 5 decimals, radii rounded up) maps each link to a list of
``[x, y, z, r]`` spheres in its link frame, plus per-link fit statistics.

Method (numpy only, deterministic from ``--seed``):

1. Hull (``sphere_hull.py``). The convex hull of the mesh vertices, by an incremental algorithm
   (farthest point first) on the points joggled by 10 nm (CAD meshes are full of coplanar
   points). Many meshes are nearly but not exactly convex, so their faces are not used.
2. Overshoot. For a ball with centre ``c`` inside a convex hull ``H`` at depth ``d(c)`` (distance
   to the nearest face plane), the farthest its points get from ``H`` is exactly ``r - d(c)``
   (along the nearest face's normal), and the farthest a union of balls gets is the max over its
   balls. So a surface point ``p`` costs sphere ``j`` the overshoot ``|p - c_j| - d(c_j)``, and
   the model's overshoot is the max over points of their least cost.
3. Budget, from the link's size: the target overshoot is a sixth of the hull's thinnest
   principal extent, at most 15 mm (``target_overshoot``): a sphere sticking out of a link
   by more than that is a large error against what the link is, and a thin finger needs a
   tighter fit than a forearm. Sphere counts 1, 2, ... up to ``MAX_SPHERES`` are fitted in turn
   until one is within the target.
4. Fit, for each sphere count ``k`` (``sphere_cover.py``). Fit points: the hull's vertices,
   points on its edges and faces and inside it; candidate centres: points inside it. A greedy
   set cover (a candidate covers the points within ``d(c) + delta``), bisected on ``delta``,
   gives at most ``k`` starting centres; Adam descent then minimises the max over points of the
   least cost (plus a fraction of its mean), with max, min and ``d`` smoothed by log-sum-exp at
   an annealed temperature. Each point goes to the sphere of least cost and each radius is the
   farthest point it got. The count: the fewest within the target, else the fewest within
   ``MIN_GAIN_M`` of the best count's. The chosen centres are refined on denser points. A link
   colliding the same single mesh as an earlier one gets that link's centres, moved.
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

``--check-pybullet`` (``sphere_check.py``) checks the spheres in ``--out`` (fitting them first
if the file is missing) in a PyBullet DIRECT client over 200 random joint configurations:
spheres placed by each link's ``getLinkState(...)[4:6]`` must hold every collision mesh vertex
placed independently by PyBullet's own inertial frame and ``getCollisionShapeData`` frame (the
same test with spheres wrongly placed by the inertial frame must fail), and no point on the
union's surface may be inside the link by PyBullet's ``getClosestPoints`` (a 0.1 mm probe).
Exit codes: 0 fitted (and checked), 1 the check failed, 2 bad input (a one-line message).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # small matrices: threads only cost CPU

import numpy as np
from link_geometry import LinkGeometry, read_links
from sphere_check import check_pybullet
from sphere_cover import (
    DECIMALS,
    Schedule,
    Spheres,
    certified_radii,
    choose_count,
    fit_k,
    fit_points,
    minimax_centres,
    overshoot_stats,
    round_up,
    uncovered_triangles,
    verify_coverage,
)
from sphere_hull import Hull, sample_edges, sample_surface, sample_volume, subdivide

MAX_SPHERES = 10
TARGET_MAX_M = 0.015  # the target overshoot of a thick link (before the margin)
TARGET_FRACTION = 1 / 6  # ... of a thin one: this fraction of its thinnest principal extent
CERT_EDGE_M = 0.0015  # edge length of the triangles that certify surface coverage
# PyBullet collides a URDF mesh as its convex hull grown by a collision margin of 1 mm (measured:
# a point 5 mm below link0's base face is 4 mm from it), so radii are grown by this much.
PYBULLET_MARGIN_M = 0.001
REPO = Path(__file__).resolve().parent.parent
DATA = REPO / "shycobra_cli/worlds/robots/data"
DEFAULT_URDF = "pybullet_data:franka_panda/panda.urdf"
PYBULLET_DATA = "pybullet_data:"


def resolve_urdf(ref: str) -> Path:
    """A path, or ``pybullet_data:PATH`` inside PyBullet's data folder."""
    if ref.startswith(PYBULLET_DATA):
        import pybullet_data

        return Path(pybullet_data.getDataPath()) / ref.removeprefix(PYBULLET_DATA)
    return Path(ref)


def target_overshoot(geom: LinkGeometry) -> float:
    """The overshoot a link's fit aims at (step 3 of the method)."""
    return min(TARGET_MAX_M, TARGET_FRACTION * float(geom.extents[-1]))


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
    """Centres for the chosen sphere count, and the max overshoot of each count tried: counts
    1, 2, ... until one is within the link's target (at most MAX_SPHERES)."""
    hull, target = geom.hull, target_overshoot(geom)
    points, candidates = fit_points(hull, rng), sample_volume(hull, 1000, rng)
    fits: dict[int, Spheres] = {}
    for k in range(1, MAX_SPHERES + 1):
        fits[k] = fit_k(points, hull, candidates, k, COARSE)
        if fits[k].overshoot(hull).max() <= target:
            break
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
    uncovered = verify_coverage(spheres, geom.hull, geom.vertices, rng)
    if any(uncovered.values()):
        raise AssertionError(f"{geom.name}: uncovered points {uncovered}")
    return LinkFit(spheres, tried, overshoot_stats(spheres, geom.hull, rng)), centres


def fit_all(links: dict[str, LinkGeometry], seed: int, margin: float) -> dict[str, LinkFit]:
    """Fit every link; a link colliding the same single mesh as an earlier one reuses its
    centres (the fit is the mesh's, wherever the link's origin puts it)."""
    fits: dict[str, LinkFit] = {}
    fitted: dict[tuple, tuple[LinkGeometry, np.ndarray]] = {}
    for i, (name, geom) in enumerate(links.items()):
        rng = np.random.default_rng([seed, i])
        start = time.perf_counter()
        key = geom.source if len(geom.source) == 1 else None
        source = fitted.get(key) if key else None
        centres = None if source is None else transfer(source[1], source[0], geom)
        fits[name], centres = fit_link(geom, rng, margin, centres)
        if key:
            fitted.setdefault(key, (geom, centres))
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


def to_json(fits: dict[str, LinkFit], args: argparse.Namespace) -> dict:
    command = f"scripts/fit_spheres.py --urdf {args.urdf} --seed {args.seed}"
    if args.out.resolve() != default_out(args.urdf).resolve():
        out = args.out.resolve()
        command += f" --out {out.relative_to(REPO) if out.is_relative_to(REPO) else out}"
    if args.margin != PYBULLET_MARGIN_M:
        command += f" --margin {args.margin}"
    return {
        "urdf": args.urdf.removeprefix(PYBULLET_DATA),
        "generated_by": command,
        "units": "m, URDF link frames",
        "collision_margin_m": args.margin,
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


def default_out(urdf: str) -> Path:
    return DATA / f"{Path(urdf.removeprefix(PYBULLET_DATA)).stem}_spheres.json"


def load_model(path: Path) -> dict[str, Spheres]:
    data = json.loads(path.read_text())
    model = {}
    for name, rows in data["links"].items():
        arr = np.array(rows, dtype=float).reshape(-1, 4)
        model[name] = Spheres(arr[:, :3], arr[:, 3])
    return model


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--urdf", default=DEFAULT_URDF, help="a path or pybullet_data:PATH")
    parser.add_argument("--out", type=Path, default=None, help="default: data/<stem>_spheres.json")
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
    args.out = args.out or default_out(args.urdf)
    urdf = resolve_urdf(args.urdf)
    if not urdf.is_file():
        print(f"fit_spheres.py: no URDF file {urdf}", file=sys.stderr)
        return 2
    if args.margin < 0:
        print(f"fit_spheres.py: --margin {args.margin} is negative", file=sys.stderr)
        return 2
    start = time.perf_counter()
    if not (args.check_pybullet and args.out.exists()):
        try:
            links = read_links(urdf, np.random.default_rng([args.seed, 1 << 20]))
        except (OSError, ValueError) as error:  # unreadable URDF or mesh: one line, exit 2
            print(f"fit_spheres.py: {error}", file=sys.stderr)
            return 2
        fits = fit_all(links, args.seed, args.margin)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(dumps(to_json(fits, args)))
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

"""scripts/fit_spheres.py fits any URDF: a link with a binary STL mesh (whose header begins
with ``solid``, as CAD exports' do) and a link with a sphere primitive, read from the URDF
itself; the output loads as a SphereModel and holds the geometry; bad input exits 2."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

from shycobra_cli.worlds.robots.spheres import SphereModel
from shycobra_cli.worlds.robots.urdf import read_urdf

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "fit_spheres.py"


def icosahedron(radius: float) -> np.ndarray:
    """(20, 3, 3) triangle corners of an icosahedron with vertices at ``radius``."""
    t = (1 + math.sqrt(5)) / 2
    v = np.array([[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t],
                  [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]],
                 dtype=float)  # fmt: skip
    v *= radius / np.linalg.norm(v[0])
    edge = np.linalg.norm(v[0] - v[1])
    faces = [(i, j, k) for i in range(12) for j in range(i + 1, 12) for k in range(j + 1, 12)
             if max(np.linalg.norm(v[a] - v[b]) for a, b in ((i, j), (j, k), (i, k))) < 1.01 * edge]  # fmt: skip
    return v[np.array(faces)]


def write_binary_stl(path: Path, triangles: np.ndarray) -> None:
    record = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rows = np.zeros(len(triangles), dtype=record)
    rows["v"] = triangles
    header = b"solid but binary".ljust(80, b" ")
    path.write_bytes(header + np.uint32(len(rows)).tobytes() + rows.tobytes())


URDF = """<robot name="two">
  <link name="root">
    <collision><origin xyz="0 0 0.1"/><geometry><mesh filename="ball.stl"/></geometry></collision>
  </link>
  <link name="tip">
    <collision><origin xyz="0.02 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="j" type="revolute">
    <parent link="root"/><child link="tip"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_fits_a_urdf_read_from_the_file(tmp_path: Path) -> None:
    triangles = icosahedron(0.04)
    write_binary_stl(tmp_path / "ball.stl", triangles)
    (tmp_path / "two.urdf").write_text(URDF)
    out = tmp_path / "two_spheres.json"
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--urdf", str(tmp_path / "two.urdf"), "--out", str(out)],
        capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert set(data["links"]) == {"root", "tip"}
    model = SphereModel.load(read_urdf(tmp_path / "two.urdf"), out)
    root = model.link == -1
    vertices = triangles.reshape(-1, 3) + [0.0, 0.0, 0.1]  # the collision origin applied
    gap = np.linalg.norm(vertices[:, None] - model.centre[root], axis=2) - model.radius[root]
    assert gap.min(axis=1).max() <= 0.0  # every vertex of the STL inside a sphere
    # the sphere primitive: its whole surface inside the spheres, not far outside them
    surface = np.random.default_rng(0).normal(size=(2000, 3))
    surface = 0.03 * surface / np.linalg.norm(surface, axis=1, keepdims=True) + [0.02, 0, 0]
    tip = model.link == 0
    gap = np.linalg.norm(surface[:, None] - model.centre[tip], axis=2) - model.radius[tip]
    assert gap.min(axis=1).max() <= 0.0
    assert data["fit"]["tip"]["max_outside_m"] <= 0.03 / 6 + 0.001  # the budget's target


def test_a_missing_urdf_is_one_line_and_exit_2(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--urdf", str(tmp_path / "none.urdf"),
         "--out", str(tmp_path / "x.json")],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "none.urdf" in proc.stderr
    assert not (tmp_path / "x.json").exists()

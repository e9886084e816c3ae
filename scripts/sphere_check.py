"""Check a sphere model against PyBullet (``fit_spheres.py --check-pybullet``): spheres
placed by each link's URDF frame must hold the collision geometry PyBullet places itself, and
no point of their surface may be inside the link by PyBullet's own distance query."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from link_geometry import read_mesh_vertices
from sphere_cover import Spheres, union_surface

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
                    [np.empty((0, 3))]
                    + [_place(_place(v, local), inertial) for v, local in meshes[name]]
                )
                vertices_checked += len(verts)
                placed = Spheres(_place(spheres.centres, frame), spheres.radii)
                gap = placed.gap(verts)
                worst_gap = max(worst_gap, float(gap.max(initial=-np.inf)))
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
    """Each collision mesh's scaled vertices with its frame relative to the inertial frame
    (primitive shapes have no vertices to check)."""
    out = []
    for shape in pb.getCollisionShapeData(body, link, physicsClientId=cid):
        if shape[2] != pb.GEOM_MESH:
            continue  # a primitive: only the surface probes check it
        vertices = np.unique(read_mesh_vertices(Path(shape[4].decode())), axis=0) * shape[3]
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

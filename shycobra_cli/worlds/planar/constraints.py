"""Constraint functions of the planar world: analytic, vectorized over samples.

Each returns a violation in metres (Motion: radians of detour); 0 means satisfied.
"""

from __future__ import annotations

import numpy as np

from ...plugins import constraint
from ..via_points import dense_path, knots, path_length
from . import kinematics as kin
from .world import PlanarWorld

PATH_STATES = 6  # states per trajectory segment checked for collisions
CLEARANCE = 0.01  # metres kept between the arm (or a carried disc) and a pillar


@constraint(
    "Kin", world="planar", args=("disc", "conf", "pose", "grasp"), scale=0.002, tolerance=0.005
)
def kinematic(world: PlanarWorld, disc: str, q, p, g) -> np.ndarray:
    """The hand at configuration q holds the disc at pose p with grasp g: |fk(q) + g - p|."""
    _, hand = kin.forward(world.arm, q)
    return np.linalg.norm(hand + g - p, axis=-1)


@constraint("GraspH", world="planar", args=("disc", "grasp"), scale=0.001, tolerance=0.001)
def stable_grasp(world: PlanarWorld, disc: str, g) -> np.ndarray:
    """The gripper closes within the inner half of the disc: max(0, |g| - r/2)."""
    return np.maximum(0.0, np.linalg.norm(g, axis=-1) - 0.5 * world.radius(disc))


@constraint("Stable", world="planar", args=("disc", "pose", "region"), scale=0.001, tolerance=0.001)
def stable_placement(world: PlanarWorld, disc: str, p, region: str) -> np.ndarray:
    """The whole disc lies inside the region: distance of p outside the region shrunk by r."""
    box, r = world.region(region), world.radius(disc)
    below = np.maximum(0.0, box.low + r - p)
    above = np.maximum(0.0, p - (box.high - r))
    return np.linalg.norm(below + above, axis=-1)


@constraint(
    "NoOverlap", world="planar", args=("disc", "pose", "disc", "pose"), scale=0.001, tolerance=0.001
)
def no_overlap(world: PlanarWorld, disc: str, p, other: str, po) -> np.ndarray:
    """Two discs on the table do not overlap: max(0, r1 + r2 - |p - po|)."""
    gap = np.linalg.norm(p - po, axis=-1)
    return np.maximum(0.0, world.radius(disc) + world.radius(other) - gap)


def _arm_penetration(world: PlanarWorld, q0, t, q1) -> tuple[np.ndarray, np.ndarray]:
    """Deepest pillar penetration of either link along the path, and the hand positions."""
    points = dense_path(q0, t, q1, PATH_STATES)
    elbow, hand = kin.forward(world.arm, points)
    if not world.pillars:
        return np.zeros(points.shape[0]), hand
    centers, radii = world.pillar_centers, world.pillar_radii + CLEARANCE
    base = np.broadcast_to(world.arm.base, elbow.shape)
    d1 = kin.segment_point_distance(base, elbow, centers)
    d2 = kin.segment_point_distance(elbow, hand, centers)
    depth = np.maximum(0.0, radii - np.minimum(d1, d2))
    return depth.max(axis=(1, 2)), hand


@constraint("CFree", world="planar", args=("conf", "traj", "conf"), scale=0.002, tolerance=0.001)
def collision_free(world: PlanarWorld, q0, t, q1) -> np.ndarray:
    """The arm moving q0 → t → q1 keeps clear of every pillar: deepest penetration (m)."""
    depth, _ = _arm_penetration(world, q0, t, q1)
    return depth


@constraint(
    "CFreeH",
    world="planar",
    args=("disc", "grasp", "conf", "traj", "conf"),
    scale=0.002,
    tolerance=0.001,
)
def collision_free_holding(world: PlanarWorld, disc: str, g, q0, t, q1) -> np.ndarray:
    """As CFree, and the carried disc (at hand + g) keeps clear of every pillar too."""
    depth, hand = _arm_penetration(world, q0, t, q1)
    if not world.pillars:
        return depth
    held = hand + g[:, None, :]
    gap = np.linalg.norm(held[:, :, None, :] - world.pillar_centers, axis=-1)
    held_depth = np.maximum(0.0, world.pillar_radii + world.radius(disc) + CLEARANCE - gap)
    return np.maximum(depth, held_depth.max(axis=(1, 2)))


@constraint("Motion", world="planar", args=("conf", "traj", "conf"), scale=0.5, tolerance=np.inf)
def shortest_motion(world: PlanarWorld, q0, t, q1) -> np.ndarray:
    """Prefer short trajectories: joint-space length beyond the straight line (rad); soft."""
    detour = path_length(knots(q0, t, q1)) - np.linalg.norm(q1 - q0, axis=-1)
    return np.maximum(detour, 0.0)

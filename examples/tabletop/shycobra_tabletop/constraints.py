"""The tabletop's constraint functions: each takes the world, then its atom's arguments (a
``str`` for a block or region, an ``(M, d)`` array for a continuous one) and returns an
``(M,)`` violation in metres (Motion: radians of detour), 0 where the constraint holds.

``scale`` is the violation at which a factor's weight has fallen to e^-1/2, ``tolerance``
the violation up to which it holds; both come from the geometry below, in metres.
"""

from __future__ import annotations

import numpy as np

from shycobra_cli.plugins import constraint
from shycobra_cli.worlds.via_points import knots, path_length

from .geometry import CUP_RADIUS, CUP_TRAVEL, forward
from .world import TabletopWorld

CLEARANCE = 0.01  # m kept between the arm (or a carried block) and an obstacle
# states checked on each of a motion's four segments: a segment turning the shoulder 0.3 rad
# then moves a point of the arm at most 16 mm between two of them, which adds 8 mm to the
# clearance it is checked with (``Tabletop.motion_depth``)
PATH_STATES = 16


@constraint(
    "Kin",
    world="tabletop",
    args=("block", "conf", "pose", "grasp"),
    scale=0.002,
    tolerance=CUP_TRAVEL / 2,
)
def kinematic(world: TabletopWorld, block: str, q, p, g) -> np.ndarray:
    """The cup at configuration q touches the top of the block standing at p, g along it:
    |tip(q) - (p + g, height)| (m); it holds within half the cup's spring travel."""
    _, tip = forward(world.arm, q)
    top = np.stack([p[:, 0] + g[:, 0], np.full(len(p), world.block(block).height)], axis=-1)
    return np.linalg.norm(tip - top, axis=-1)


@constraint("TopGrasp", world="tabletop", args=("block", "grasp"), scale=0.001, tolerance=0.001)
def top_grasp(world: TabletopWorld, block: str, g) -> np.ndarray:
    """The cup sits in the middle half of where it seals on the top face, so noise of up to
    as much again still seals: max(0, |g| - (width / 2 - cup radius) / 2) (m)."""
    seals = world.block(block).width / 2 - CUP_RADIUS
    return np.maximum(np.abs(g[:, 0]) - seals / 2, 0.0)


@constraint(
    "Inside", world="tabletop", args=("block", "pose", "region"), scale=0.001, tolerance=0.001
)
def inside(world: TabletopWorld, block: str, p, region: str) -> np.ndarray:
    """The whole block stands inside the region: how far it sticks out (m)."""
    return world.region(region).overhang(world.block(block), p[:, 0])


@constraint(
    "CFree",
    world="tabletop",
    args=("conf", "traj", "conf"),
    scale=0.002,
    tolerance=0.001,
    expensive=True,  # a check along a path: evaluated on the best-ranked samples only
)
def collision_free(world: TabletopWorld, q0, t, q1) -> np.ndarray:
    """The arm moving q0 → t → q1 stays CLEARANCE clear of every obstacle and of the table
    all along: how deep it goes into them, grown by CLEARANCE (m)."""
    return world.motion_depth(q0, t, q1, PATH_STATES, CLEARANCE)


@constraint(
    "CFreeH",
    world="tabletop",
    args=("block", "grasp", "conf", "traj", "conf"),
    scale=0.002,
    tolerance=0.001,
    expensive=True,
)
def collision_free_holding(world: TabletopWorld, block: str, g, q0, t, q1) -> np.ndarray:
    """As CFree, and the block hanging from the cup (held g from its centre) keeps
    CLEARANCE from every obstacle too (m)."""
    held = (world.block(block), g[:, 0])
    return world.motion_depth(q0, t, q1, PATH_STATES, CLEARANCE, held)


@constraint("Motion", world="tabletop", args=("conf", "traj", "conf"), scale=0.5, tolerance=np.inf)
def short_motion(world: TabletopWorld, q0, t, q1) -> np.ndarray:
    """Prefer short motions: joint-space length beyond the straight line (rad); soft (an
    infinite tolerance: weighed, never violated)."""
    detour = path_length(knots(q0, t, q1)) - np.linalg.norm(q1 - q0, axis=-1)
    return np.maximum(detour, 0.0)

"""Sample generators of the planar world (paper §IV-F): poses in regions, grasps per disc,
IK per grasp, trajectories per pair of configurations."""

from __future__ import annotations

import numpy as np

from ...plugins import GeneratorContext, generator
from . import kinematics as kin
from .world import PlanarWorld


def _uniform(rng: np.random.Generator, low, high, n: int) -> np.ndarray:
    return rng.uniform(low, high, size=(n, len(low)))


@generator("conf", world="planar")
def any_conf(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the joint limits."""
    low, high = world.bounds("conf")
    return _uniform(rng, low, high, n)


@generator("conf", world="planar", via="Kin")
def ik_conf(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Analytic IK to each (pose, grasp) sample, elbow up or down at random."""
    _, _, p, g = ctx.args
    signs = rng.choice([-1.0, 1.0], size=n)
    q, reachable = kin.inverse(world.arm, p - g, signs)
    low, high = world.bounds("conf")
    q[~reachable] = _uniform(rng, low, high, int((~reachable).sum()))
    return np.clip(q, low, high)


@generator("grasp", world="planar")
def any_grasp(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Offsets within 2 cm of the hand."""
    return _disc_points(rng, n, 0.02)


@generator("grasp", world="planar", via="GraspH")
def disc_grasp(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Offsets uniform over the inner half of the disc."""
    return _disc_points(rng, n, 0.5 * world.radius(ctx.args[0]))


def _disc_points(rng, n: int, radius: float) -> np.ndarray:
    r = radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    a = rng.uniform(-np.pi, np.pi, n)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=-1)


@generator("pose", world="planar")
def any_pose(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the table."""
    return _uniform(rng, world.table.low, world.table.high, n)


@generator("pose", world="planar", via="Stable")
def region_pose(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the placements that keep the disc inside the region."""
    disc, _, region = ctx.args
    box, r = world.region(region), world.radius(disc)
    low, high = box.low + r, np.maximum(box.high - r, box.low + r)
    return _uniform(rng, low, high, n)


@generator("traj", world="planar")
def any_traj(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Via-point offsets from the straight line: a third none, the rest bent by N(0, 0.3²) or
    N(0, 1) radians, so that some go around obstacles."""
    size = rng.choice([0.0, 0.3, 1.0], size=(n, 1))
    return size * rng.normal(size=(n, 2 * world.via_points))


@generator("traj", world="planar", via="Motion")
def motion_traj(world: PlanarWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """As for any trajectory: offsets do not depend on the end configurations."""
    return any_traj(world, rng, n, ctx)

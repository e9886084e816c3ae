"""The tabletop's generators: the first samples of a continuous variable, from its type alone
or ``via`` a constraint from that constraint's other arguments (IK from a pose and a grasp, a
placement from a region). Each returns ``(n, d)`` and draws only from ``rng``, the run's
generator, so that a ``--seed`` reproduces a run."""

from __future__ import annotations

import numpy as np

from shycobra_cli.plugins import GeneratorContext, generator
from shycobra_cli.worlds.via_points import straight_line

from .constraints import CLEARANCE
from .geometry import CUP_RADIUS, forward, inverse
from .world import VIA_POINTS, TabletopWorld


def _uniform(rng: np.random.Generator, low, high, n: int) -> np.ndarray:
    return rng.uniform(low, high, size=(n, len(low)))


@generator("conf", world="tabletop")
def any_conf(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the joint limits."""
    return _uniform(rng, *world.bounds("conf"), n)


@generator("conf", world="tabletop", via="Kin")
def ik_conf(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Analytic IK to the top of the block at each (pose, grasp) sample, the elbow up or down
    at random (CFree tells which misses the table and the wall)."""
    block, _, p, g = ctx.args
    top = np.stack([p[:, 0] + g[:, 0], np.full(n, world.block(block).height)], axis=-1)
    q = inverse(world.arm, top, rng.uniform(size=n) < 0.5)
    return np.clip(q, *world.bounds("conf"))


@generator("grasp", world="tabletop")
def any_grasp(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the widest block's top."""
    return _uniform(rng, *world.bounds("grasp"), n)


@generator("grasp", world="tabletop", via="TopGrasp")
def top_grasp(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the middle half of where the cup seals on the block's top."""
    half = (world.block(ctx.args[0]).width / 2 - CUP_RADIUS) / 2
    return rng.uniform(-half, half, size=(n, 1))


@generator("pose", world="tabletop")
def any_pose(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the table."""
    return _uniform(rng, *world.bounds("pose"), n)


@generator("pose", world="tabletop", via="Inside")
def region_pose(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Uniform over the placements that keep the whole block inside the region."""
    block, _, region = ctx.args
    half, r = world.block(block).width / 2, world.region(region)
    return rng.uniform(r.low + half, max(r.high - half, r.low + half), size=(n, 1))


@generator("traj", world="tabletop")
def any_traj(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Via-point offsets from the straight joint-space line: a third none, the rest bent by
    N(0, 0.3²) or N(0, 1) rad, so that some arc over the wall."""
    size = rng.choice([0.0, 0.3, 1.0], size=(n, 1))
    low, _ = world.bounds("traj")
    return size * rng.normal(size=(n, len(low)))


@generator("traj", world="tabletop", via="CFree", uses=(0, 2))
def over_obstacles(world: TabletopWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Via points that lift the tip straight up from where it starts, carry it over the
    tallest obstacle and lower it onto where it ends: above the obstacle by CLEARANCE and a
    random 0-10 cm, the elbow up. The straight joint-space line from a pick to the tray
    drags the tip along the table, and random bends clear the wall rarely."""
    q0, _, q1 = ctx.args
    return _lifted(world, rng, q0, q1, 0.0)


@generator("traj", world="tabletop", via="CFreeH", uses=(2, 4))
def over_obstacles_holding(world: TabletopWorld, rng, n: int, ctx: GeneratorContext):
    """As over_obstacles, lifted by the height of the block hanging from the cup too."""
    block, _, q0, _, q1 = ctx.args
    return _lifted(world, rng, q0, q1, world.block(block).height)


def _lifted(world: TabletopWorld, rng, q0: np.ndarray, q1: np.ndarray, hanging: float):
    _, start = forward(world.arm, q0)
    _, end = forward(world.arm, q1)
    s = np.linspace(0.0, 1.0, VIA_POINTS)[None, :, None]  # above the start, …, above the end
    via = start[:, None] + s * (end - start)[:, None]  # (n, VIA_POINTS, 2)
    tallest = world.obstacles_high[:, 1].max(initial=0.0)
    lift = tallest + hanging + CLEARANCE + rng.uniform(0.0, 0.1, size=(len(q0), 1))
    via[..., 1] = np.maximum(via[..., 1], lift)
    up = np.ones(via.shape[0] * VIA_POINTS, bool)
    q = inverse(world.arm, via.reshape(-1, 2), up).reshape(via.shape)
    return (q - straight_line(q0, q1, VIA_POINTS)).reshape(len(q0), -1)

"""Generators of the kitchen world (paper §IV-F): grasps per object, IK per (pose, grasp),
handle and button configurations, placements in containers and on surfaces, trajectories."""

from __future__ import annotations

import numpy as np

from ...plugins import GeneratorContext, generator
from .geometry import container_floor, surface_top
from .robot import HOME
from .world import VIA_POINTS, KitchenWorld


@generator("conf", world="kitchen")
def near_home(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Postures around the folded home posture."""
    return np.clip(HOME + 0.3 * rng.standard_normal((n, 7)), world.robot.lower, world.robot.upper)


def _ik_rows(world: KitchenWorld, rng, targets) -> np.ndarray:
    return np.array([world.robot.inverse(pos, orn, rng)[0] for pos, orn in targets])


def _ik_fixed(world: KitchenWorld, rng, target, n: int, distinct: int = 6) -> np.ndarray:
    """n configurations reaching one fixed target: a few IK solutions (from different rest
    postures), drawn with replacement — the target does not change, so neither do they."""
    solutions = _ik_rows(world, rng, [target] * min(n, distinct))
    return solutions[rng.integers(0, len(solutions), n)]


@generator("conf", world="kitchen", via="Kin")
def ik_for_grasp(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to hold the object at each (pose, grasp) sample."""
    station, obj, _, p, g = ctx.args
    world.at_station(station)
    return _ik_rows(world, rng, [world.tcp_target(obj, p[i], g[i]) for i in range(n)])


@generator("conf", world="kitchen", via="Handle")
def ik_for_handle(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to the drawer's handle, closed or pulled out."""
    drawer = ctx.args[0]
    world.at_station("cabinet")
    target = world.handle_targets(drawer)[0 if ctx.target == 1 else 1]
    return _ik_fixed(world, rng, target, n)


@generator("conf", world="kitchen", via="Press")
def ik_for_button(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """IK to the top of the button."""
    station, button, _ = ctx.args
    world.at_station(station)
    return _ik_fixed(world, rng, world.button_target(button), n)


@generator("grasp", world="kitchen")
def any_grasp(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Top grasps: yaw uniform, height 5 cm."""
    return np.stack([rng.uniform(-np.pi, np.pi, n), np.full(n, 0.05)], axis=-1)


@generator("grasp", world="kitchen", via="GraspH")
def top_grasp(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Top grasps of this object: yaw uniform, height uniform in its graspable band."""
    lo, hi = world.movable(ctx.args[0]).grasp_band
    return np.stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(lo, hi, n)], axis=-1)


def _uniform_on(world, rng, n, obj, low, high, z) -> np.ndarray:
    r = world.movable(obj).radius
    lo, hi = low + r, np.maximum(high - r, low + r)
    xy = rng.uniform(lo, hi, size=(n, 2))
    return np.concatenate([xy, np.full((n, 1), z)], axis=1)


@generator("pose", world="kitchen", via="InBasin")
def basin_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the basin's floor."""
    return _uniform_on(world, rng, n, ctx.args[0], *container_floor(world.scene.containers["basin"]))


@generator("pose", world="kitchen", via="InSaucepan")
def saucepan_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the saucepan's floor."""
    return _uniform_on(world, rng, n, ctx.args[0], *container_floor(world.scene.containers["saucepan"]))


@generator("pose", world="kitchen", via="Stable")
def surface_pose(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Placements on the named surface."""
    obj, _, surface = ctx.args
    return _uniform_on(world, rng, n, obj, *surface_top(world.scene.surfaces[surface]))


@generator("traj", world="kitchen")
def any_traj(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """Via-point offsets from the straight joint-space line: half straight, half bent by
    N(0, 0.3²) rad."""
    size = rng.choice([0.0, 0.3], size=(n, 1))
    return size * rng.standard_normal((n, 7 * VIA_POINTS))


@generator("traj", world="kitchen", via="Motion")
def motion_traj(world: KitchenWorld, rng, n: int, ctx: GeneratorContext) -> np.ndarray:
    """As any trajectory: the offsets do not depend on the end configurations."""
    return any_traj(world, rng, n, ctx)

"""Initial samples of every variable (paper §IV-F): from the belief where the problem gives
one, otherwise from a generator — one registered via a constraint whose other arguments are
already initialised if there is one (grasps per pose, IK per grasp, trajectories per pair of
configurations), else one for the type alone."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..network.graph import ConstraintNetwork
from ..plugins import GeneratorContext, Registry
from .priors import sample_belief


def initial_samples(
    net: ConstraintNetwork,
    registry: Registry,
    world,
    world_name: str,
    rng: np.random.Generator,
    m: int,
) -> list[np.ndarray]:
    samples: list[np.ndarray | None] = [None] * len(net.variables)
    for i, v in enumerate(net.variables):
        if v.belief is not None:
            samples[i] = sample_belief(v.belief, rng, m, v.dimension)
    while any(s is None for s in samples):
        progress = False
        for i, v in enumerate(net.variables):
            if samples[i] is not None:
                continue
            for j in net.factors_of(i):
                f = net.factors[j]
                spec = registry.find_generator(
                    v.type, world_name, f.constraint, f.arguments.index(i)
                )
                if spec is None or any(samples[a] is None for a in f.variables if a != i):
                    continue
                args = tuple(
                    None if a == i else (samples[a] if isinstance(a, int) else a)
                    for a in f.arguments
                )
                samples[i] = _checked(
                    spec.function(world, rng, m, GeneratorContext(args, f.arguments.index(i))), v, m
                )
                progress = True
                break
        if not progress:
            i = next(k for k, s in enumerate(samples) if s is None)
            v = net.variables[i]
            spec = registry.find_generator(v.type, world_name, None)
            if spec is None:
                raise InputError(
                    f"no generator for continuous type '{v.type}' in world '{world_name}' "
                    f"(variable {v.name}); register one with @generator('{v.type}', world=…)"
                )
            samples[i] = _checked(spec.function(world, rng, m, GeneratorContext()), v, m)
    return [np.asarray(s, float) for s in samples]


def _checked(arr, v, m: int) -> np.ndarray:
    arr = np.asarray(arr, float)
    if arr.shape != (m, v.dimension):
        raise InputError(
            f"generator for '{v.type}' returned shape {arr.shape}, expected {(m, v.dimension)}"
        )
    return arr

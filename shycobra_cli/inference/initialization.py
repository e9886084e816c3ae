"""Initial samples of every variable (paper §IV-F): from the belief where the problem gives
one, otherwise from a generator — one registered via a constraint whose other arguments are
already initialised if there is one (grasps per pose, IK per grasp, trajectories per pair of
configurations), else one for the type alone.

Once ``deadline`` has passed, the variables still to initialise get one generator draw
(repeated M times): what follows — the warm start, the iterations, the decoding — stops at
the deadline too, so only the first sample of each is ever used."""

from __future__ import annotations

import numpy as np

from ..deadline import Deadline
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
    deadline: Deadline | None = None,
) -> list[np.ndarray]:
    deadline = deadline or Deadline()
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
                n = 1 if deadline.expired() else m
                args = tuple(
                    None if a == i else (samples[a][:n] if isinstance(a, int) else a)
                    for a in f.arguments
                )
                samples[i] = _checked(
                    spec.function(world, rng, n, GeneratorContext(args, f.arguments.index(i))), v, n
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
            n = 1 if deadline.expired() else m
            samples[i] = _checked(spec.function(world, rng, n, GeneratorContext()), v, n)
    return [np.asarray(s if len(s) == m else np.repeat(s, m, axis=0), float) for s in samples]


def _checked(arr, v, m: int) -> np.ndarray:
    arr = np.asarray(arr, float)
    if arr.shape != (m, v.dimension):
        raise InputError(
            f"generator for '{v.type}' returned shape {arr.shape}, expected {(m, v.dimension)}"
        )
    return arr

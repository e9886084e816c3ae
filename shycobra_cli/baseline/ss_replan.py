"""SS-Replan*: the sampling baseline of the paper's §VI, on the same skeleton and world.

SS-Replan (Garrett et al.) binds a plan skeleton the PDDLStream way: it *samples* the streams
(a pose, a grasp, an IK solution, an RRT-Connect path), *tests* the constraints on the
samples, *commits* the first binding that satisfies them, and samples more when none does.
SS-Replan* here keeps exactly that on shycobra's constraint network, step by step:

1. every value the belief describes is fixed at its most likely value (the particle of
   highest weight, a Gaussian's mean) — uncertainty about poses lives only in the belief,
   and execution noise on the arm is ignored;
2. for each skeleton step in order, a batch of candidate values for the variables the step
   chooses is drawn from the registered generators (streams), each variable from the first
   of its factors whose other arguments are bound, planners preferred for trajectories;
3. the step's constraints are tested on the batch — cheap ones first, collision checks only
   on the survivors, at the validation's fine resolution — and the first candidate that
   satisfies every one within tolerance is committed;
4. when ``attempts`` batches bring none, the previous step's commitment is undone and
   re-sampled (chronological backtracking), within a total budget of batches.

What it simplifies from SS-Replan: no focused/optimistic stream evaluation and no
re-planning of the skeleton from stream failures (the skeleton is Fast Downward's, as for
SHY-COBRA), and no deferred (cost-aware) streams. See docs/baseline.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..inference.pmpnbp import InferenceResult, PMPNBPConfig, factor_reports, refined
from ..inference.priors import most_likely
from ..inference.windowed import choice_steps
from ..network.graph import ConstraintNetwork
from ..plugins import GeneratorContext, Registry


@dataclass(frozen=True)
class SSReplanConfig:
    batch: int = 10  # candidates drawn per attempt at a step
    attempts: int = 4  # batches at a step before backtracking
    budget: int = 300  # batches in all before giving up


class _Sampler:
    def __init__(self, net, registry, world, world_name, rng, config: SSReplanConfig):
        self.net, self.registry, self.world, self.rng = net, registry, world, rng
        self.world_name, self.cfg = world_name, config
        self.specs = []
        for f in net.factors:
            spec = registry.find_constraint(f.constraint, world_name)
            if spec is None:
                raise InputError(f"unknown constraint '{f.constraint}' in world '{world_name}'")
            self.specs.append(spec)
        self.chosen = choice_steps(net)
        self.batches = 0

    def _source(self, i: int, bound: dict[int, np.ndarray]):
        """(factor, generator) proposing variable i from bound arguments; planners first."""
        v = self.net.variables[i]
        options = []
        for j in self.net.factors_of(i):
            f = self.net.factors[j]
            gen = self.registry.find_generator(
                v.type, self.world_name, f.constraint, f.arguments.index(i)
            )
            if gen is not None and gen.ready(f.arguments, f.arguments.index(i), bound):
                options.append((not gen.expensive, j, gen))
        if options:
            _, j, gen = min(options, key=lambda o: (o[0], o[1]))
            return j, gen
        return None, self.registry.find_generator(v.type, self.world_name, None)

    def _draw(self, step_vars: list[int], bound: dict[int, np.ndarray], n: int):
        """n candidate rows for the step's variables, in generator order."""
        rows = {a: np.tile(x, (n, 1)) for a, x in bound.items()}
        pending = list(step_vars)
        while pending:
            sources = [(i, *self._source(i, rows)) for i in pending]
            i, j, gen = next((src for src in sources if src[1] is not None), sources[0])
            if gen is None:
                v = self.net.variables[i]
                raise InputError(f"no generator for continuous type '{v.type}' ({v.name})")
            if j is None:
                ctx = GeneratorContext()
            else:
                f = self.net.factors[j]
                args = tuple(
                    (rows.get(a) if a != i else None) if isinstance(a, int) else a
                    for a in f.arguments
                )
                ctx = GeneratorContext(args, f.arguments.index(i))
            rows[i] = np.asarray(gen.function(self.world, self.rng, n, ctx), float)
            pending.remove(i)
        return rows

    def _first_satisfying(self, factors: list[int], rows: dict[int, np.ndarray], n: int):
        """Index of the first candidate row that satisfies every factor, or None."""
        alive = np.arange(n)
        order = sorted(factors, key=lambda j: self.specs[j].expensive)
        for j in order:
            spec, f = self.specs[j], self.net.factors[j]
            if np.isinf(spec.tolerance):
                continue
            args = [rows[a][alive] if isinstance(a, int) else a for a in f.arguments]
            v = np.asarray(spec.function(self.world, *args), float)
            alive = alive[np.nan_to_num(v, nan=np.inf) <= spec.tolerance]
            if not len(alive):
                return None
        return int(alive[0])

    def run(self) -> tuple[dict[int, np.ndarray], bool]:
        net = self.net
        bound: dict[int, np.ndarray] = {}
        for i, v in enumerate(net.variables):
            if v.belief is not None:
                bound[i] = most_likely(v.belief, v.dimension)
        steps = 1 + max([f.step for f in net.factors] + [v.step for v in net.variables])
        per_step = [
            [i for i in range(len(net.variables)) if self.chosen[i] == s and i not in bound]
            for s in range(steps)
        ]
        factors = [[j for j, f in enumerate(net.factors) if f.step == s] for s in range(steps)]
        tries = [0] * steps
        s = 0
        while s < steps:
            if not per_step[s]:
                s += 1
                continue
            if self.batches >= self.cfg.budget:
                return bound, False
            self.batches += 1
            tries[s] += 1
            rows = self._draw(per_step[s], bound, self.cfg.batch)
            k = self._first_satisfying(factors[s], rows, self.cfg.batch)
            if k is not None:
                for i in per_step[s]:
                    bound[i] = rows[i][k]
                s += 1
                continue
            if tries[s] >= self.cfg.attempts:  # backtrack to the last step that chose values
                tries[s] = 0
                back = next((b for b in range(s - 1, -1, -1) if per_step[b]), None)
                if back is not None:
                    for b in range(back, s):
                        for i in per_step[b]:
                            bound.pop(i, None)
                    s = back
        return bound, True


def bind(
    net: ConstraintNetwork,
    registry: Registry,
    world,
    world_name: str,
    rng: np.random.Generator,
    config: PMPNBPConfig | None = None,
    noise: dict[str, np.ndarray] | None = None,
    sampling: SSReplanConfig | None = None,
) -> InferenceResult:
    """Bind every variable of ``net`` by SS-Replan*'s sample-test-commit (module docstring).
    ``config`` and ``noise`` are accepted for a common signature with ``infer``; the baseline
    ignores execution noise by design."""
    del config, noise
    t0 = time.perf_counter()
    sampler = _Sampler(net, registry, world, world_name, rng, sampling or SSReplanConfig())
    with refined(world):
        bound, _ = sampler.run()
        # a variable left unbound (budget spent) keeps a generator sample, reported violated
        for i in range(len(net.variables)):
            if i not in bound:
                rows = sampler._draw([i], bound, 1)
                bound[i] = rows[i][0]
        assignment = {v.name: bound[i] for i, v in enumerate(net.variables)}
        reports = factor_reports(net, registry, world, world_name, assignment)
    return InferenceResult(
        assignment, reports, sampler.batches, [], {"sampling": time.perf_counter() - t0}
    )

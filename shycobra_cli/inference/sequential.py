"""Sequential sample-test-commit binding of a constraint network, step by step.

For each skeleton step in order, a batch of candidates for the variables the step decides
(``windowed.choice_steps``) is drawn from the registered generators — each variable from the
first of its factors whose arguments the generator reads are bound, planners preferred — the
step's constraints are tested on the batch (cheap ones first, expensive ones only on the
survivors), and the first candidate that satisfies every one within tolerance is committed.
After ``attempts`` batches without one, the previous step is undone and re-sampled
(chronological backtracking), within ``budget`` batches in all. Values the problem's belief
describes are fixed at their most likely value. At the ``deadline`` it stops before the next
batch, with the steps committed so far (``timed_out``).

It is the SS-Replan* baseline's binder (baseline/ss_replan.py) and PMPNBP's warm start
(pmpnbp.py: its elite sample starts from this binding).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..deadline import Deadline
from ..errors import InputError
from ..plugins import GeneratorContext
from .priors import most_likely
from .specs import factor_specs
from .windowed import choice_steps


@dataclass(frozen=True)
class SequentialConfig:
    batch: int = 10  # candidates drawn per attempt at a step
    attempts: int = 4  # batches at a step before backtracking
    budget: int = 300  # batches in all before giving up


class SequentialSampler:
    """Sample-test-commit, step by step, with chronological backtracking."""

    def __init__(
        self,
        net,
        registry,
        world,
        world_name,
        rng,
        config: SequentialConfig,
        deadline: Deadline | None = None,
    ):
        self.net, self.registry, self.world, self.rng = net, registry, world, rng
        self.world_name, self.cfg = world_name, config
        self.deadline = deadline or Deadline()
        self.specs = factor_specs(net, registry, world_name)
        self.chosen = choice_steps(net)
        self.batches = 0
        self.timed_out = False  # run() stopped at the deadline

    def _clip(self, i: int, x: np.ndarray) -> np.ndarray:
        """Inside the variable's bounds, where the world gives them (as PMPNBP clips)."""
        b = self.world.bounds(self.net.variables[i].type)
        return x if b is None else np.clip(x, b[0], b[1])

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

    def draw(self, step_vars: list[int], bound: dict[int, np.ndarray], n: int):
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
            rows[i] = self._clip(i, np.asarray(gen.function(self.world, self.rng, n, ctx), float))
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
        """Values for the variables (index -> value) and whether every step's constraints
        were satisfied; values the belief describes are fixed at their most likely. At the
        deadline: the values committed so far, and False."""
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
            if self.deadline.expired():
                self.timed_out = True
                return bound, False
            self.batches += 1
            tries[s] += 1
            rows = self.draw(per_step[s], bound, self.cfg.batch)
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

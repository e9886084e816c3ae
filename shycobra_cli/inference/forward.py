"""The forward pass: PMPNBP's initial sample sets (paper §IV-F) as M particles swept along the
skeleton once, in step order — the first, forward half of a chain's message schedule.

Each particle is a whole binding. For each skeleton step in order, the variables the step
chooses (``windowed.choice_steps``) are drawn for all M particles at once, row k from row k of
the values before it (a generator's proposals conditioned on its incoming values: IK for the
grasp and pose already drawn, a path between the postures already drawn), and the step's
factors are evaluated on the M rows as planned (sub-sample 0), cheap ones first, the expensive
ones only on the rows that hold so far. A particle that leaves a hard factor of its step beyond
tolerance draws that step again, ``RETRIES`` times — ``PLANNED_ROWS`` of them (of distinct
values) each time from the planners where a path has one, one particle at a time. Then the
particles that still fail are replaced by copies of those that hold, the short paths (the
soft factors' weight) copied more often; those that hold stay as they are. A step that no
particle satisfies is drawn again with the step before it, ``LOOKBACK`` times at most, while
some particle has held every step before it. No single binding is searched for, and nothing backtracks further: a step that no particle
satisfies even then leaves them all as they are, ranked by their log weights, for the
iterations and the decoding to resolve.

At the end each variable's M samples are the particles' values, with the particle of highest
joint log weight among those that hold first: PMPNBP's elite. A value the problem's belief
describes is drawn from it as ``initialization.initial_samples`` draws it, and the particles
are swept with the values the inference holds it at (its most likely, ``robust_beliefs``).

Where the sample-test-commit baseline (inference/sequential.py) commits the first candidate
of a batch of 10 that holds and backtracks when none does, the forward pass keeps M bindings
alive in parallel and weights them (cuTAMP's particles, NVlabs/cuTAMP, are the model); what
the iterations then maximise is the robust joint weight of the whole network, which the
forward pass does not see (it checks each binding as planned, without the noise).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..deadline import Deadline
from ..errors import InputError
from ..plugins import GeneratorContext
from .priors import most_likely, sample_belief
from .weights import LOG_FLOOR, systematic
from .windowed import choice_steps, steps_of

RETRIES = 3  # draws of a step again for the particles it leaves violated
PLANNED_ROWS = 4  # particles (of distinct values) a draw again plans paths for, one by one
LOOKBACK = 2  # rounds of drawing the step before again with a step no particle satisfies
FAILED = -1e3  # log weight of a factor a row was not evaluated on (an earlier one failed)


@dataclass(frozen=True)
class ForwardResult:
    samples: list[np.ndarray]  # per variable (M, d): the particles' values, the elite first
    holding: int  # particles that satisfy every factor as planned at the end (0: none)
    redrawn: int  # rows drawn again over all steps
    unheld: int | None = None  # the first step no particle satisfied (``quit_unheld``), or None


def forward_pass(
    engine, registry, world_name: str, m: int, deadline: Deadline, quit_unheld: bool = False
) -> ForwardResult:
    """The M particles of ``engine``'s network (a ``pmpnbp._Inference``: its network, world,
    random generator, specs, fixed values and bounds). Past ``deadline``, each step still to
    draw gets one generator draw, repeated M times (what follows stops at the deadline too).
    ``quit_unheld``: so too after the first step that no particle satisfies (``unheld``), for
    a caller that gives up there (a replan's kept values, inference/run.py)."""
    sweep = _Sweep(engine, registry, world_name, m, deadline)
    return sweep.run(quit_unheld)


class _Sweep:
    def __init__(self, engine, registry, world_name, m, deadline):
        self.engine, self.registry, self.world_name = engine, registry, world_name
        self.net, self.world, self.rng = engine.net, engine.world, engine.rng
        self.m, self.deadline = m, deadline

    # ------------------------------------------------------------ drawing
    def _source(self, i: int, bound, planners: bool):
        """(factor, generator) proposing variable i from bound values: a cheap one first
        (IK, placements), a planner only when ``planners`` or when nothing else proposes
        it; (None, type generator) when no via-generator is ready."""
        cheap, planned = [], []
        for j, gen in self.engine.proposers[i]:
            f = self.net.factors[j]
            if gen.ready(f.arguments, f.arguments.index(i), bound):
                (planned if gen.expensive else cheap).append((j, gen))
        own = self.engine.type_generators[i]
        if planners and planned:
            return planned[0]
        if cheap:
            return cheap[0]
        if own is not None:
            return None, own
        return planned[0] if planned else (None, None)

    def _draw(self, step_vars, rows, at: np.ndarray, planners: bool) -> None:
        """Draw the step's variables for the particles ``at``, in generator order, into
        ``rows`` (each (M, d))."""
        pending = list(step_vars)
        drawn = {a for a in rows if a not in step_vars}
        n = len(at)
        while pending:
            sources = [(i, *self._source(i, drawn, planners)) for i in pending]
            i, j, gen = next((s for s in sources if s[1] is not None), sources[0])
            v = self.net.variables[i]
            if gen is None:
                raise InputError(
                    f"no generator for continuous type '{v.type}' in world '{self.world_name}' "
                    f"(variable {v.name}); register one with @generator('{v.type}', world=…)"
                )
            if j is None:
                ctx = GeneratorContext()
            else:
                f = self.net.factors[j]
                args = tuple(
                    (rows[a][at] if a in drawn else None) if isinstance(a, int) else a
                    for a in f.arguments
                )
                ctx = GeneratorContext(args, f.arguments.index(i))
            x = np.asarray(gen.function(self.world, self.rng, n, ctx), float)
            if x.shape != (n, v.dimension):
                raise InputError(
                    f"generator for '{v.type}' returned shape {x.shape}, "
                    f"expected {(n, v.dimension)}"
                )
            if i not in rows:
                rows[i] = np.zeros((self.m, v.dimension))
            rows[i][at] = self.engine._clip(i, x)
            drawn.add(i)
            pending.remove(i)

    # ------------------------------------------------------------ weighing
    def _weigh(self, factors, rows, at: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Whether each particle of ``at`` satisfies every hard factor of ``factors`` as
        planned, its log weight under them all and under the soft ones alone; expensive
        factors only where the cheap ones hold."""
        specs = self.engine.specs
        holds = np.ones(len(at), dtype=bool)
        logw, soft = np.zeros(len(at)), np.zeros(len(at))
        for j in sorted(factors, key=lambda j: specs[j].expensive):
            spec, f = specs[j], self.net.factors[j]
            where = np.flatnonzero(holds) if spec.expensive else np.arange(len(at))
            if not len(where):
                logw += FAILED
                continue
            args = [rows[a][at[where]] if isinstance(a, int) else a for a in f.arguments]
            v = self._violation(spec, args, len(where))
            lw = np.full(len(at), FAILED)
            lw[where] = np.maximum(spec.log_weight(v), LOG_FLOOR)
            logw += lw
            if np.isfinite(spec.tolerance):
                ok = np.zeros(len(at), dtype=bool)
                ok[where] = v <= spec.tolerance
                holds &= ok
            else:
                soft += lw
        return holds, logw, soft

    def _violation(self, spec, args, n: int) -> np.ndarray:
        """A factor's violations (n,) as the replay checks them. An expensive one (a path)
        is checked coarsely first and finely only where that holds: the coarse states are
        among the fine ones (the kitchen's 3 a segment of 12), so a coarse collision is a fine
        one too (but for the approach a contact check cuts by the hand's travel, which the
        coarse states measure a little shorter)."""
        v = np.asarray(spec.function(self.world, *args), float)
        v = np.where(np.isnan(v), np.inf, v)
        if not spec.expensive:
            return v
        fine = np.flatnonzero(v <= spec.tolerance)
        if len(fine):
            sub = [a[fine] if isinstance(a, np.ndarray) and len(a) == n else a for a in args]
            with self.engine.finely():
                w = np.asarray(spec.function(self.world, *sub), float)
            v[fine] = np.where(np.isnan(w), np.inf, w)
        return v

    def _step(self, s: int, rows, at: np.ndarray, out) -> int:
        """Draw step s for the particles ``at`` and again, ``RETRIES`` times, for those it
        leaves violated, the last time from the planners; ``out`` = (holds, log weight, soft
        log weight), each (M,), filled in at ``at``. Returns the rows drawn again."""
        ok, logw, soft = out
        todo, redrawn = at, 0
        for attempt in range(RETRIES + 1):
            planned = self._distinct(todo, rows, self.per_step[s])[:PLANNED_ROWS] if attempt else []
            self._draw(self.per_step[s], rows, np.setdiff1d(todo, planned), planners=False)
            for k in planned:  # a path planned for each of these particles on its own
                self._draw(self.per_step[s], rows, np.array([k]), planners=True)
            ok[todo], logw[todo], soft[todo] = self._weigh(self.factors[s], rows, todo)
            todo = todo[~ok[todo]]
            if not len(todo):
                break
            redrawn += len(todo) if attempt < RETRIES else 0
        return redrawn

    def _distinct(self, at: np.ndarray, rows, drawing) -> np.ndarray:
        """The particles of ``at`` with distinct values before the step ``drawing`` its
        variables (resampling copies particles: a planner asked twice from the same values
        plans alike), in random order."""
        before = [rows[a][at] for a in sorted(rows) if a not in drawing]
        if not before:  # nothing drawn before: the particles differ only by chance
            return self.rng.permutation(at)
        keys = np.concatenate(before, axis=1)
        _, first = np.unique(keys, axis=0, return_index=True)
        return self.rng.permutation(at[first])

    # ------------------------------------------------------------ the sweep
    def run(self, quit_unheld: bool = False) -> ForwardResult:
        net, m, rng, engine = self.net, self.m, self.rng, self.engine
        samples: list[np.ndarray | None] = [None] * len(net.variables)
        rows: dict[int, np.ndarray] = {}
        for i, v in enumerate(net.variables):
            if v.belief is not None:
                samples[i] = sample_belief(v.belief, rng, m, v.dimension)
                held = engine.fixed[i]  # the value the inference holds it at
                rows[i] = (
                    np.tile(most_likely(v.belief, v.dimension), (m, 1)) if held else samples[i]
                )
        chosen = choice_steps(net)
        steps = steps_of(net)
        self.per_step = [
            [i for i, c in enumerate(chosen) if c == s and i not in rows] for s in range(steps)
        ]
        self.factors = [[j for j, f in enumerate(net.factors) if f.step == s] for s in range(steps)]
        logw, holding, redrawn = np.zeros(m), np.ones(m, dtype=bool), 0
        everyone = np.arange(m)
        previous, previous_lw = None, np.zeros(m)  # the last step that chose values
        unheld = None
        for s in range(steps):
            if not self.per_step[s]:
                if self.factors[s]:  # a step that chooses nothing may still check fixed values
                    ok, lw, _ = self._weigh(self.factors[s], rows, everyone)
                    logw += lw
                    holding &= ok
                continue
            if self.deadline.expired() or unheld is not None:  # one draw for the rest, M times
                self._draw(self.per_step[s], rows, everyone[:1], planners=False)
                for i in self.per_step[s]:
                    rows[i][:] = rows[i][0]
                holding[:] = False
                continue
            out = (np.zeros(m, dtype=bool), np.zeros(m), np.zeros(m))
            redrawn += self._step(s, rows, everyone, out)
            before = previous_lw  # the log weight the step before counts in ``logw``
            for _ in range(LOOKBACK if previous is not None else 0):
                if np.any(out[0] & holding) or not np.any(holding):
                    # ... or no particle held every step before: drawing the step before
                    # again cannot mend an earlier one (a replan's kept values leaving the
                    # first step no binding had every later step drawn 3-5 times, 12 s of
                    # a cook plan's 29)
                    break
                # no particle holds: the step before is drawn again with it (where the
                # posture an earlier step left the arm in admits no next move)
                back = (np.zeros(m, dtype=bool), np.zeros(m), np.zeros(m))
                redrawn += self._step(previous, rows, everyone, back)
                redrawn += self._step(s, rows, everyone, out)
                out[0][:] &= back[0]
                out[1][:] += back[1] - before
            ok, step_lw, soft = out
            if quit_unheld and not np.any(ok & holding):
                unheld = s
            logw += step_lw
            # resampling: the particles that fail are replaced by copies of those that hold
            # (or, where none has held every step so far, of those that hold this one), the
            # short paths copied more often; those that hold stay as they are (copies of a
            # few would leave the next step a few postures to start from)
            good = np.flatnonzero(ok & holding)
            if not len(good):
                good = np.flatnonzero(ok)
            src = everyone.copy()
            bad = np.setdiff1d(everyone, good)
            if len(good) and len(bad):
                src[bad] = good[systematic(rng, soft[good], len(bad))]
            for a in rows:  # (a held value's rows are all alike)
                rows[a] = rows[a][src]
            logw, holding = logw[src], holding[src] & ok[src]
            previous, previous_lw = s, step_lw[src]
        order = np.lexsort((-logw, ~holding))  # those that hold first, heaviest first
        elite = int(order[0])
        for i in range(len(net.variables)):
            if samples[i] is None or not engine.fixed[i]:
                values = rows[i].copy()
                values[[0, elite]] = values[[elite, 0]]
                samples[i] = values
        return ForwardResult(samples, int(holding.sum()), redrawn, unheld)

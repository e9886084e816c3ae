"""Decoding (paper §IV-D, our reading): after the iterations, coordinate ascent from the best
assignment seen over the final sample sets, generator proposals and local perturbations, with
block moves of a variable and its generator-derived followers; and the factor reports of a
binding. A part of the PMPNBP engine (``pmpnbp._Inference`` inherits it), split off by
concern: these methods use the engine's factors, samples and messages."""

from __future__ import annotations

import numpy as np

from .. import progress
from ..plugins import GeneratorContext
from .priors import is_discrete
from .result import FactorReport
from .weights import LOG_FLOOR

FOLLOW_TOP = 12  # decoding candidates also tried with their followers moved along
# ... and, for a variable on a violated factor or with a follower on one, this many more by
# the score without the factors tying it to its followers: new (grasp, posture) or (placement,
# posture) pairs where the current ones collide
WIDE_FOLLOW = 24
FOLLOW_DEPTH = 3  # levels of followers of followers a block move moves along
PATH_OPTIONS = 3  # draws of a path's generator a wide block move weighs against its current one


class Decoding:
    def _local(self, i: int, x: np.ndarray, pool: np.ndarray) -> np.ndarray:
        """Perturbations of x at a few scales, from a thousandth of the variable's range (or of
        its samples' spread) up to a twentieth: the decoder's local refinement."""
        if is_discrete(self.net.variables[i].belief):
            return np.empty((0, x.shape[0]))
        b = self.bounds[i]
        span = (b[1] - b[0]) if b is not None else np.maximum(np.ptp(pool, axis=0), 1e-3)
        per = max(1, self.cfg.samples // 8)
        scales = np.repeat([0.001, 0.005, 0.02, 0.05], per)[:, None] * span
        return self._clip(i, x + scales * self.rng.standard_normal((len(scales), x.shape[0])))

    def feasible(self, assign: list[np.ndarray]) -> bool:
        return all(r.satisfied for r in self.reports(assign))

    def decode(
        self,
        start,
        candidates,
        sweeps: int | None = None,
        refine: bool = True,
        lazy: int | None = None,
    ):
        """Coordinate ascent over the sample sets ``candidates`` from ``start``; with ``refine``
        also over generator proposals from the neighbours' current values and local
        perturbations, and moving each variable's followers with it (block moves). After the
        first sweep a variable is revisited only when it or a variable it shares a factor with
        changed in the sweep before (with ``active_set``): the others' scores are what they
        were, but for fresh proposals."""
        self.memo = {}
        try:
            return self._ascend(start, candidates, sweeps, refine, lazy)
        finally:
            self.memo = None

    def _ascend(self, start, candidates, sweeps, refine, lazy):
        assign = [x.copy() for x in start]
        dirty = set(self.free)
        hot = self._hot(assign) if refine else set()
        for _ in range(self.cfg.decode_sweeps if sweeps is None else sweeps):
            if self.out_of_time():  # the deadline: the best assignment so far
                break
            progress.decode_sweep(refine, self.cfg.decode_sweeps if sweeps is None else sweeps)
            changed, gain, moved = False, 0.0, set()
            for i in self.free:
                if self.out_of_time():
                    break
                if self.cfg.active_set and i not in dirty:
                    continue
                parts = [assign[i][None], candidates[i]]
                planned = None
                if refine:
                    parts.append(self._local(i, assign[i], candidates[i]))
                if refine and self.net.variables[i].belief is None:
                    proposed = self._propose(
                        i, max(4, self.cfg.samples // 4), lambda j, a: assign[a]
                    )
                    if proposed is not None:
                        parts.append(proposed)
                    # planned proposals (e.g. collision-free paths) are always checked: the
                    # cheap factors alone would rank their detours last
                    planned = self._propose(
                        i, self.cfg.lazy_top, lambda j, a: assign[a], expensive=True
                    )
                cand = np.concatenate([*parts, *([planned] if planned is not None else [])])
                must = np.arange(len(cand) - (0 if planned is None else len(planned)), len(cand))
                score, rows = self._score(
                    i, cand, assign, self.cfg.lazy_top if lazy is None else lazy, must, refine,
                    wide=i in hot,
                )  # fmt: skip
                k = int(np.argmax(score))
                if k != 0 and score[k] > score[0] + 1e-12:
                    changed, gain = True, gain + float(score[k] - score[0])
                    for v, values in rows.items():
                        assign[v] = values[k].copy()
                        moved.add(v)
            dirty = {n for v in moved for n in self._neighbours(v)}
            hot = self._hot(assign) if refine else set()
            if hot:  # a factor beyond tolerance: the next sweep tries fresh candidates there
                dirty |= hot
                continue
            if not changed or (refine and gain < self.cfg.decode_min_gain):
                break
            if refine and gain < self.cfg.decode_settled_gain:
                break  # every factor within tolerance: later sweeps only polish
        return assign

    def _hot(self, assign) -> set[int]:
        """The free variables on a factor beyond tolerance at ``assign``, and those with a
        follower (``_followers``) among them."""
        on = {
            a
            for r, f in zip(self.reports(assign), self.net.factors)
            if not r.satisfied
            for a in f.variables
        }
        return {i for i in self.free if i in on or any(k in on for _, k, _ in self._chain(i))}

    def _neighbours(self, i: int) -> set[int]:
        """i and the variables it shares a factor with."""
        return {i} | {v for j in self.factors_of[i] for v in self.net.factors[j].variables}

    def _followers(self, i: int) -> list[tuple[int, int, object]]:
        """(factor j, variable k, generator) for each free variable k without a belief that a
        cheap generator derives through factor j from variables including i (IK through Kin):
        when i moves in decoding, k moves with it."""
        out = []
        for j in self.factors_of[i]:
            for k in self.net.factors[j].variables:
                if k == i or self.fixed[k] or self.net.variables[k].belief is not None:
                    continue
                for jj, gen in self.proposers[k]:
                    if jj == j and not gen.expensive and all(f[1] != k for f in out):
                        out.append((j, k, gen))
        return out

    def _chain(self, i: int) -> list[tuple[int, int, object]]:
        """i's followers (``_followers``), then theirs, ``FOLLOW_DEPTH`` levels deep, each
        variable once, in the order they are derived: a tray placed elsewhere moves the pear
        on it (Moved) and the posture that picks the pear up there (Grip)."""
        out, seen, level = [], {i}, [i]
        for _ in range(FOLLOW_DEPTH):
            nxt = []
            for v in level:
                for j, k, gen in self._followers(v):
                    if k not in seen:
                        seen.add(k)
                        out.append((j, k, gen))
                        nxt.append(k)
            level = nxt
        return out

    def _follow(self, j: int, k: int, gen, moved: dict[int, np.ndarray], assign) -> np.ndarray:
        """Values of follower k for each row of ``moved`` (values by variable, row-aligned),
        the others at ``assign`` (row 0 keeps k's current value)."""
        f = self.net.factors[j]
        n = len(next(iter(moved.values())))
        args = tuple(
            None
            if a == k
            else (
                (moved[a] if a in moved else np.tile(assign[a], (n, 1)))
                if isinstance(a, int)
                else a
            )
            for a in f.arguments
        )
        ctx = GeneratorContext(args, f.arguments.index(k))
        values = self._clip(k, np.asarray(gen.function(self.world, self.rng, n, ctx), float))
        values[0] = assign[k]
        return values

    def _score(
        self,
        i: int,
        cand: np.ndarray,
        assign: list[np.ndarray],
        lazy: int,
        must=(),
        follow=True,
        wide: bool = False,
    ) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """Joint log weight of each candidate value of variable i, the others fixed. With
        ``follow``, the ``FOLLOW_TOP`` best candidates are tried once more with i's followers
        moved along (block moves). Returns the scores and the scored rows of every variable
        that changes (i, and its followers in the extra rows)."""
        score = self._score_rows({i: cand}, assign, lazy, must)
        followers = self._chain(i) if follow else []
        paths = self._paths_near(i, followers) if follow and wide else []
        if not followers and not paths:
            return score, {i: cand}
        # the block moves try the best candidates by the joint score and, as many, the best by
        # the score without the factors that tie i to its followers: those are re-satisfied by
        # moving the followers along, and ranked with them a candidate far from the current
        # value never gets tried (a cup placement whose IK posture collides is left only for
        # placements next to it, whose postures collide too)
        tied = {j for j, _, _ in self._followers(i)}
        loose = self._cheap_rows(i, cand, assign, tied)
        half = FOLLOW_TOP // 2
        top = np.unique(
            np.concatenate(
                [
                    [0],
                    np.argsort(-score)[:half],
                    self._ranked(loose)[: WIDE_FOLLOW if wide else half],
                ]
            )
        ).astype(int)
        moved = {i: cand[top]}
        for j, k, gen in followers:
            moved[k] = self._follow(j, k, gen, moved, assign)
        for k in paths:
            moved[k] = self._best_path(k, moved, assign)
        extra = self._score_rows(moved, assign, lazy, np.arange(len(top)))
        rows = {i: np.concatenate([cand, cand[top]])}
        for k in moved:
            if k != i:
                rows[k] = np.concatenate([np.tile(assign[k], (len(cand), 1)), moved[k]])
        return np.concatenate([score, extra]), rows

    def _paths_near(self, i: int, followers) -> list[int]:
        """The free variables a planner proposes (an expensive generator: paths) that share a
        factor with i or one of its followers: a block move that moves their ends re-chooses
        them too (``_best_path``)."""
        ends = {i} | {k for _, k, _ in followers}
        return sorted(
            {
                k
                for e in ends
                for k in self._neighbours(e)
                if k not in ends
                and k in self.free
                and self.type_generators[k] is not None
                and any(g.expensive for _, g in self.proposers[k])
            }
        )

    def _best_path(self, k: int, moved: dict[int, np.ndarray], assign) -> np.ndarray:
        """Per row of a block move (``moved``: values by variable, row-aligned), the best value
        of path k by its own factors among its current one and ``PATH_OPTIONS`` draws of its
        type's generator (for the via-point paths, half of them the straight line): a path
        follows its ends' move as it is encoded, and where that shape no longer clears, a
        straight or another bent one may."""
        n = len(next(iter(moved.values())))
        gen = self.type_generators[k]
        options = [np.tile(assign[k], (n, 1))] + [
            self._clip(
                k, np.asarray(gen.function(self.world, self.rng, n, GeneratorContext()), float)
            )
            for _ in range(PATH_OPTIONS)
        ]
        scores = []
        for option in options:
            rows = {**moved, k: option}
            total = np.zeros(n)
            for j in self.factors_of[k]:
                f = self.net.factors[j]
                values = {a: rows.get(a, assign[a]) for a in f.variables}
                total += self._robust(j, values, None, n)
            scores.append(total)
        pick = np.argmax(np.stack(scores), axis=0)
        return np.stack(options)[pick, np.arange(n)]

    def _cheap_rows(self, i: int, cand: np.ndarray, assign, exclude: set[int]) -> np.ndarray:
        """The hard cheap factors' and the prior's log weight of each candidate of i, the
        others at ``assign``, without the factors ``exclude``: a ranking that the expensive
        factors' lazy evaluation (on the best rows only) does not skew."""
        score = np.zeros(len(cand))
        for j in self.factors_of[i]:
            if j in exclude or self.soft[j] or self.specs[j].expensive:
                continue
            f = self.net.factors[j]
            values = {a: (cand if a == i else assign[a]) for a in f.variables}
            score += self._robust(j, values, None, len(cand))
        p = self._prior(i, cand)
        return score if p is None else score + p

    def _score_rows(self, rows: dict[int, np.ndarray], assign, lazy: int, must=()) -> np.ndarray:
        """Joint log weight of the factors and priors touching the variables in ``rows`` (each
        an (n, d) array of values, row-aligned), the others at ``assign``. Expensive factors
        are evaluated only on row 0, the ``lazy`` best rows by the cheap factors and ``must``;
        the rest score -inf for them."""
        n = len(next(iter(rows.values())))
        factors = sorted({j for v in rows for j in self.factors_of[v]})
        cheap = [j for j in factors if not self.specs[j].expensive]
        costly = [j for j in factors if self.specs[j].expensive]

        def value(a, sub=None):
            if a in rows:
                return rows[a] if sub is None else rows[a][sub]
            return assign[a]

        score, hard = np.zeros(n), np.zeros(n)
        for j in cheap:
            f = self.net.factors[j]
            w = self._robust(j, {a: value(a) for a in f.variables}, None, n)
            score += w
            if not self.soft[j]:
                hard += w
        for v, r in rows.items():
            p = self._prior(v, r)
            if p is not None:
                score += p
                hard += p
        if costly:
            ranked = self._ranked(hard)[:lazy]
            keep = np.unique(np.concatenate([[0], ranked, must])).astype(int)
            extra = np.zeros(len(keep))
            for j in costly:
                f = self.net.factors[j]
                extra += self._robust(j, {a: value(a, keep) for a in f.variables}, None, len(keep))
            full = np.full(n, LOG_FLOOR * 4)
            full[keep] = score[keep] + extra
            score = full
        return score

    def reports(self, assign: list[np.ndarray], robust: bool = False) -> list[FactorReport]:
        """Every factor at the assignment: its violation and weight as planned, and (with
        ``robust``) the robust weight the inference maximises, over the sub-samples."""
        out = []
        for j, f in enumerate(self.net.factors):
            spec = self.specs[j]
            values = {a: assign[a] for a in f.variables}
            args = [values[a][None] if isinstance(a, int) else a for a in f.arguments]
            v = float(np.asarray(spec.function(self.world, *args), float)[0])
            v = np.inf if np.isnan(v) else v
            out.append(
                FactorReport(
                    spec.name,
                    f"{spec.name}("
                    + ", ".join(
                        self.net.variables[a].name if isinstance(a, int) else a for a in f.arguments
                    )
                    + ")",
                    tuple(self.net.variables[a].name for a in f.variables),
                    f.step,
                    v,
                    spec.tolerance,
                    float(max(spec.log_weight(np.array([v]))[0], LOG_FLOOR)),
                    float(self._robust(j, values, None, 1)[0]) if robust else None,
                )
            )
        return out


__all__ = ["FOLLOW_TOP", "Decoding"]

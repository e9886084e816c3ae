"""Max-product Pull Message Passing Nonparametric Belief Propagation (paper §IV-D).

Every belief and message is a set of M weighted samples, weights in log space.

One iteration:

1. **variable → constraint.** For each factor f and each of its variables x, the incoming
   messages of x from every factor but f (and x's prior, where the problem gives a belief) are
   normalised and combined — as their *product* on the shared support (the default), or as
   their literal *union* (``combine="union"``). Only the highest-weighted sample x̂ of that
   message is used downstream (max-product), so the resampling the paper mentions does not
   change it.
2. **constraint → variable.** M samples are drawn from bel(x) — resampled, perturbed by a
   Gaussian kernel whose width follows the spread of the belief (with a coarse-to-fine floor), a
   share replaced by generator proposals from the neighbours' x̂, the best assignment so far kept
   as the first sample — and each is weighted by the constraint function evaluated with the x̂ of
   the factor's other variables. A constraint function is called once per message with the whole
   (M, d) array; an *expensive* one (a collision check along a path) only on the samples the
   cheap messages rank highest plus a few at random. For a variable with execution noise δ, the
   weight of a sample φ is Σ_j p̂(φ^j) σ_f(φ^j, x̂…) over J sub-samples φ^j = φ + δ ε_j, p̂ the
   normalised Gaussian density of the sub-samples (paper §IV-F).
3. **belief.** bel(x) is the normalised product (or union) of all incoming messages, resampled.

After each iteration the max-product assignment (one coordinate-ascent sweep over the current
samples) is scored by its joint log weight Σ_f log σ_f (+ log priors) and the best is kept;
inference stops after K iterations, or once that maximum joint belief has not improved for
``patience`` iterations and satisfies every factor. The final assignment is decoded by
coordinate ascent over the final sample sets, generator proposals and local perturbations,
with block moves of a variable and its generator-derived followers, starting from the best
assignment seen; a world with a ``refine(bool)`` method (the kitchen)
is asked to check finely while decoding and reporting.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError, ShycobraError
from ..language.syntax import Known
from ..network.graph import ConstraintNetwork
from ..plugins import ConstraintSpec, GeneratorContext, Registry
from .initialization import initial_samples
from .priors import is_discrete, log_prior, sample_belief
from .sequential import SequentialConfig, SequentialSampler
from .specs import factor_specs
from .windowed import choice_steps, steps_of, subnetwork, windows

LOG_FLOOR = -1e9  # log weights never go below this (no -inf, no NaN on underflow)
FOLLOW_TOP = 12  # decoding candidates also tried with their followers moved along
WARM_START = SequentialConfig(budget=100)  # batches the warm start may spend (of 10 samples)


@dataclass(frozen=True)
class PMPNBPConfig:
    samples: int = 100  # M
    iterations: int = 10  # K
    combine: str = "product"  # product (PMPNBP belief on the shared support) | union
    noise_subsamples: int = 16  # J
    bandwidth: float = 0.5  # kernel width relative to the belief's spread (× M^(-1/(d+4)))
    # kernel width floor, relative to the variable's range: explore * decay**(iteration - 1),
    # never below min_bandwidth — coarse to fine, so a collapsed belief can still move
    explore: float = 0.05
    decay: float = 0.6
    min_bandwidth: float = 1e-4
    patience: int = 3
    decode_sweeps: int = 6
    # a decoding sweep that raises the joint log weight by less than this is the last one
    # (docs/algorithm.md: late sweeps only shorten paths a little)
    decode_min_gain: float = 0.1
    # coordinate-ascent sweeps over the samples for each iteration's max-product assignment
    iteration_sweeps: int = 1
    proposals: float = 0.25  # share of each draw proposed by generators from the neighbours' x̂
    lazy_top: int = 8  # candidates that expensive factors are evaluated on when decoding
    lazy_messages: int = 20  # samples an expensive factor's message is evaluated on (of M)
    # receding horizon (inference/windowed.py): skeletons longer than ``window`` steps are
    # bound in windows of that many steps, ``window_commit`` apart; 0 binds everything at once
    window: int = 0
    window_commit: int = 4
    # start from a sequential sample-test-commit binding (inference/sequential.py) as the
    # elite sample, where one is found: our addition to the paper's initialisation
    warm_start: bool = True


@dataclass(frozen=True)
class FactorReport:
    constraint: str
    label: str
    variables: tuple[str, ...]
    step: int
    violation: float
    tolerance: float
    log_weight: float

    @property
    def weight(self) -> float:
        return float(np.exp(self.log_weight))

    @property
    def satisfied(self) -> bool:
        return self.violation <= self.tolerance


@dataclass
class InferenceResult:
    assignment: dict[str, np.ndarray]
    factors: list[FactorReport]
    iterations: int
    history: list[float] = field(default_factory=list)  # best joint log weight per iteration
    seconds: dict[str, float] = field(default_factory=dict)

    @property
    def violated(self) -> list[FactorReport]:
        return [f for f in self.factors if not f.satisfied]

    @property
    def solved(self) -> bool:
        return not self.violated


def _logsumexp(a: np.ndarray, axis=None, keepdims=False) -> np.ndarray:
    m = np.max(a, axis=axis, keepdims=True)
    out = m + np.log(np.sum(np.exp(a - m), axis=axis, keepdims=True))
    return out if keepdims else np.squeeze(out, axis=axis)


def _normalise(logw: np.ndarray) -> np.ndarray:
    return logw - _logsumexp(logw)


def _systematic(rng: np.random.Generator, logw: np.ndarray, n: int) -> np.ndarray:
    w = np.exp(_normalise(logw))
    positions = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(np.cumsum(w), positions), len(w) - 1)


class _Inference:
    def __init__(self, net, registry, world, world_name, rng, config, noise):
        self.net, self.world, self.rng, self.cfg = net, world, rng, config
        self.specs: list[ConstraintSpec] = factor_specs(net, registry, world_name)
        # soft factors (infinite tolerance: Motion's preference for short paths) only rank
        # candidates the hard ones leave equal; they do not pick which candidates an
        # expensive factor is evaluated on (else the closest perturbations always win)
        self.soft = [bool(np.isinf(spec.tolerance)) for spec in self.specs]
        n = len(net.variables)
        self.fixed = [isinstance(v.belief, Known) for v in net.variables]
        self.free = [i for i in range(n) if not self.fixed[i]]
        self.factors_of = [net.factors_of(i) for i in range(n)]
        self.bounds = [
            world.bounds(v.type) if hasattr(world, "bounds") else None for v in net.variables
        ]
        self.noise = [noise.get(v.type) for v in net.variables]
        j = config.noise_subsamples
        self.eps = [rng.standard_normal((j, v.dimension)) for v in net.variables]
        self.eps_logp = [_normalise(-0.5 * np.sum(np.square(e), axis=-1)) for e in self.eps]
        # generators that propose a variable from a factor's other arguments
        self.proposers = [
            [
                (j, g)
                for j in self.factors_of[i]
                if (
                    g := registry.find_generator(
                        v.type,
                        world_name,
                        net.factors[j].constraint,
                        net.factors[j].arguments.index(i),
                    )
                )
            ]
            for i, v in enumerate(net.variables)
        ]

    # ------------------------------------------------------------ evaluation
    def _clip(self, i: int, x: np.ndarray) -> np.ndarray:
        b = self.bounds[i]
        return x if b is None else np.clip(x, b[0], b[1])

    def _call(self, j: int, rows: dict[int, np.ndarray], n: int) -> np.ndarray:
        """Log weights (n,) of factor j with each variable's value(s): (n, d) rows or (d,)."""
        f, spec = self.net.factors[j], self.specs[j]
        args = []
        for a in f.arguments:
            if isinstance(a, int):
                x = rows[a]
                args.append(x if x.ndim == 2 else np.broadcast_to(x, (n, x.shape[0])))
            else:
                args.append(a)
        try:
            v = np.asarray(spec.function(self.world, *args), dtype=float)
        except ShycobraError:
            raise
        except Exception as err:
            raise ShycobraError(
                f"constraint {spec.name} ({spec.world}) raised {type(err).__name__}: {err}"
            ) from err
        if v.shape != (n,):
            raise ShycobraError(f"constraint {spec.name} returned shape {v.shape}, expected ({n},)")
        v = np.where(np.isnan(v), np.inf, v)
        return np.maximum(spec.log_weight(v), LOG_FLOOR)

    def _robust(
        self, j: int, values: dict[int, np.ndarray], target: int | None, n: int
    ) -> np.ndarray:
        """Log weights of factor j; noisy variables (the target only, or all when target is
        None) are replaced by their J sub-samples and the weights mixed by p̂ (paper §IV-F)."""
        f = self.net.factors[j]
        noisy = [
            a
            for a in f.variables
            if self.noise[a] is not None and (target is None or a == target) and not self.fixed[a]
        ]
        if not noisy:
            return self._call(j, values, n)
        jj = self.cfg.noise_subsamples
        rows = {}
        for a in f.variables:
            x = (
                values[a]
                if values[a].ndim == 2
                else np.broadcast_to(values[a], (n, values[a].shape[0]))
            )
            if a in noisy:
                sub = x[:, None, :] + self.noise[a] * self.eps[a][None]
                rows[a] = self._clip(a, sub.reshape(n * jj, -1))
            else:
                rows[a] = np.repeat(x, jj, axis=0)
        lw = self._call(j, rows, n * jj).reshape(n, jj)
        logp = _normalise(sum(self.eps_logp[a] for a in noisy))
        return np.maximum(_logsumexp(lw + logp[None], axis=1), LOG_FLOOR)

    def _prior(self, i: int, x: np.ndarray) -> np.ndarray | None:
        b = self.net.variables[i].belief
        if b is None or self.fixed[i]:
            return None
        return np.maximum(log_prior(b, x), LOG_FLOOR)

    def _message(self, j: int, i: int, support, best, xhat, rows=None) -> np.ndarray:
        """Constraint j → variable i on i's samples (or the subset ``rows`` of them)."""
        f = self.net.factors[j]
        target = support[i] if rows is None else support[i][rows]
        values = {
            a: target if a == i else (best[a] if self.fixed[a] else xhat[(j, a)])
            for a in f.variables
        }
        return self._robust(j, values, i, len(target))

    def _lazy_message(self, j: int, i: int, support, best, xhat, cheap: np.ndarray) -> np.ndarray:
        """An expensive constraint's message, evaluated on the samples the cheap messages rank
        highest plus as many drawn at random; the others get the lowest weight evaluated
        (max-product only needs the best samples right)."""
        m, k = self.cfg.samples, self.cfg.lazy_messages
        top = self._ranked(cheap)[: k - k // 3]
        rest = np.setdiff1d(np.arange(m), top)
        rows = np.unique(
            np.concatenate(
                [[0], top, self.rng.choice(rest, size=min(len(rest), k // 3), replace=False)]
            )
        )
        evaluated = self._message(j, i, support, best, xhat, rows)
        out = np.full(m, evaluated.min())
        out[rows] = evaluated
        return out

    def _ranked(self, score: np.ndarray) -> np.ndarray:
        """Indices from the highest score down, ties in random order."""
        return np.lexsort((self.rng.random(len(score)), -score))

    def joint(self, assign: list[np.ndarray]) -> float:
        total = 0.0
        for j, f in enumerate(self.net.factors):
            total += float(self._robust(j, {a: assign[a] for a in f.variables}, None, 1)[0])
        for i in self.free:
            p = self._prior(i, assign[i][None])
            total += 0.0 if p is None else float(p[0])
        return total

    # ------------------------------------------------------------ message passing
    def _combine(self, logws: list[np.ndarray]) -> np.ndarray:
        """Per-sample log weight of the union (or product) of messages on one support."""
        if not logws:
            return None
        if self.cfg.combine == "product":
            return np.sum(logws, axis=0)
        normed = np.stack([_normalise(w) for w in logws])
        return _logsumexp(normed, axis=0) - np.log(len(logws))

    def _best_of_union(self, logws: list[np.ndarray]) -> int:
        if self.cfg.combine == "product":
            return int(np.argmax(np.sum(logws, axis=0)))
        normed = np.stack([_normalise(w) for w in logws])
        return int(np.unravel_index(np.argmax(normed), normed.shape)[1])

    def _propose(self, i: int, n: int, neighbours, expensive: bool = False) -> np.ndarray | None:
        """``n`` generator proposals for variable i, spread over its via-constraints, with
        ``neighbours(j, a)`` giving the value of variable a used for factor j; from the cheap
        generators, or (``expensive``) from the expensive ones (motion planners)."""
        proposers = [(j, g) for j, g in self.proposers[i] if g.expensive == expensive]
        if not proposers or n <= 0:
            return None
        picks = self.rng.integers(0, len(proposers), n)
        out = []
        for k, (j, gen) in enumerate(proposers):
            count = int(np.sum(picks == k))
            if not count:
                continue
            f = self.net.factors[j]
            args = tuple(
                None
                if a == i
                else (np.tile(neighbours(j, a), (count, 1)) if isinstance(a, int) else a)
                for a in f.arguments
            )
            x = np.asarray(
                gen.function(
                    self.world, self.rng, count, GeneratorContext(args, f.arguments.index(i))
                ),
                float,
            )
            out.append(x)
        return self._clip(i, np.concatenate(out))

    def _draw(
        self, i: int, belief: np.ndarray, elite: np.ndarray, neighbours, it: int
    ) -> np.ndarray:
        m = self.cfg.samples
        x = belief[self.rng.integers(0, len(belief), m)]
        if not is_discrete(self.net.variables[i].belief):
            d = x.shape[1]
            spread = np.std(belief, axis=0)
            b = self.bounds[i]
            span = 1.0 if b is None else np.maximum(b[1] - b[0], 1e-9)
            floor = span * max(
                self.cfg.explore * self.cfg.decay ** (it - 1), self.cfg.min_bandwidth
            )
            h = np.maximum(self.cfg.bandwidth * spread * m ** (-1.0 / (d + 4)), floor)
            x = self._clip(i, x + h * self.rng.standard_normal(x.shape))
        proposed = None
        if self.net.variables[i].belief is None:
            proposed = self._propose(i, int(round(self.cfg.proposals * m)), neighbours)
        if proposed is not None:
            x[m - len(proposed) :] = proposed
        x[0] = elite
        return x

    def run(
        self, init: list[np.ndarray]
    ) -> tuple[list[np.ndarray], list[float], int, list[np.ndarray]]:
        cfg, net = self.cfg, self.net
        support = [s.copy() for s in init]
        belief = [s.copy() for s in init]
        msgs = {(j, i): np.zeros(cfg.samples) for i in self.free for j in self.factors_of[i]}
        priors = {i: self._prior(i, support[i]) for i in self.free}
        best = [s[0].copy() for s in init]
        best_joint, history, stall, done = self.joint(best), [], 0, 0
        for it in range(1, cfg.iterations + 1):
            done = it
            # 1. variable -> constraint: the best sample of the combined other messages
            xhat: dict[tuple[int, int], np.ndarray] = {}
            for i in self.free:
                for j in self.factors_of[i]:
                    others = [msgs[(k, i)] for k in self.factors_of[i] if k != j]
                    if priors[i] is not None:
                        others.append(priors[i])
                    idx = self._best_of_union(others) if others else 0
                    xhat[(j, i)] = support[i][idx]

            # 2. constraint -> variable, on fresh samples from each belief
            def neighbour(j, a, best=best, xhat=xhat):
                return best[a] if self.fixed[a] else xhat[(j, a)]

            support = [
                self._draw(i, belief[i], best[i], neighbour, it) if i in self.free else support[i]
                for i in range(len(net.variables))
            ]
            for i in self.free:
                priors[i] = self._prior(i, support[i])
                cheap_total = np.zeros(cfg.samples) if priors[i] is None else priors[i].copy()
                costly = []
                for j in self.factors_of[i]:
                    if self.specs[j].expensive and cfg.lazy_messages < cfg.samples:
                        costly.append(j)
                        continue
                    msgs[(j, i)] = self._message(j, i, support, best, xhat)
                    if not self.soft[j]:
                        cheap_total += msgs[(j, i)]
                for j in costly:
                    msgs[(j, i)] = self._lazy_message(j, i, support, best, xhat, cheap_total)
            # 3. beliefs: combined incoming messages, resampled
            current = [b.copy() for b in best]
            for i in self.free:
                incoming = [msgs[(j, i)] for j in self.factors_of[i]]
                if priors[i] is not None:
                    incoming.append(priors[i])
                if not incoming:
                    belief[i] = support[i]
                    continue
                combined = self._combine(incoming)
                current[i] = support[i][self._best_of_union(incoming)]
                belief[i] = support[i][_systematic(self.rng, combined, cfg.samples)]
            if cfg.iteration_sweeps:
                current = self.decode(
                    current, support, sweeps=cfg.iteration_sweeps, refine=False, lazy=1
                )
            joint = self.joint(current)
            if joint > best_joint + 1e-9:
                best_joint, best, stall = joint, current, 0
            else:
                stall += 1
            history.append(best_joint)
            if stall >= cfg.patience and self.feasible(best):
                break
        return best, history, done, [np.concatenate([s, b]) for s, b in zip(support, belief)]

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
        perturbations, and moving each variable's followers with it (block moves)."""
        assign = [x.copy() for x in start]
        for _ in range(self.cfg.decode_sweeps if sweeps is None else sweeps):
            changed, gain = False, 0.0
            for i in self.free:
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
                    i, cand, assign, self.cfg.lazy_top if lazy is None else lazy, must, refine
                )
                k = int(np.argmax(score))
                if k != 0 and score[k] > score[0] + 1e-12:
                    changed, gain = True, gain + float(score[k] - score[0])
                    for v, values in rows.items():
                        assign[v] = values[k].copy()
            if not changed or (refine and gain < self.cfg.decode_min_gain):
                break
        return assign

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

    def _follow(self, j: int, k: int, gen, i: int, cand: np.ndarray, assign) -> np.ndarray:
        """Values of follower k for each candidate of i (row 0 keeps k's current value)."""
        f = self.net.factors[j]
        n = len(cand)
        args = tuple(
            None
            if a == k
            else ((cand if a == i else np.tile(assign[a], (n, 1))) if isinstance(a, int) else a)
            for a in f.arguments
        )
        ctx = GeneratorContext(args, f.arguments.index(k))
        values = self._clip(k, np.asarray(gen.function(self.world, self.rng, n, ctx), float))
        values[0] = assign[k]
        return values

    def _score(
        self, i: int, cand: np.ndarray, assign: list[np.ndarray], lazy: int, must=(), follow=True
    ) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """Joint log weight of each candidate value of variable i, the others fixed. With
        ``follow``, the ``FOLLOW_TOP`` best candidates are tried once more with i's followers
        moved along (block moves). Returns the scores and the scored rows of every variable
        that changes (i, and its followers in the extra rows)."""
        score = self._score_rows({i: cand}, assign, lazy, must)
        followers = self._followers(i) if follow else []
        if not followers:
            return score, {i: cand}
        top = np.unique(np.concatenate([[0], np.argsort(-score)[:FOLLOW_TOP]])).astype(int)
        moved = {i: cand[top]}
        for j, k, gen in followers:
            moved[k] = self._follow(j, k, gen, i, cand[top], assign)
        extra = self._score_rows(moved, assign, lazy, np.arange(len(top)))
        rows = {i: np.concatenate([cand, cand[top]])}
        for k in moved:
            if k != i:
                rows[k] = np.concatenate([np.tile(assign[k], (len(cand), 1)), moved[k]])
        return np.concatenate([score, extra]), rows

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

    def reports(self, assign: list[np.ndarray]) -> list[FactorReport]:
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
                )
            )
        return out


def _infer_whole(net, registry, world, world_name, rng, config, noise) -> InferenceResult:
    t0 = time.perf_counter()
    engine = _Inference(net, registry, world, world_name, rng, config, noise)
    init = initial_samples(net, registry, world, world_name, rng, config.samples)
    seconds, warm = {}, None
    if config.warm_start:
        t = time.perf_counter()
        with refined(world):
            bound, complete = SequentialSampler(
                net, registry, world, world_name, rng, WARM_START
            ).run()
        for i, x in bound.items():  # the elite sample of each free variable
            if not engine.fixed[i]:
                init[i][0] = x
        if complete:
            warm = [init[i][0].copy() for i in range(len(net.variables))]
        seconds["warm_start"] = time.perf_counter() - t
    t1 = time.perf_counter()
    best, history, iterations, candidates = engine.run(init)
    t2 = time.perf_counter()
    with refined(world):
        assign = engine.decode(best, candidates)
        reports = engine.reports(assign)
        if warm is not None and any(not r.satisfied for r in reports):
            # the maximum joint weight left a factor just beyond tolerance where the warm
            # start satisfied them all: a feasible binding beats a heavier infeasible one
            warm_reports = engine.reports(warm)
            if all(r.satisfied for r in warm_reports):
                assign, reports = warm, warm_reports
    t3 = time.perf_counter()
    return InferenceResult(
        {v.name: assign[i] for i, v in enumerate(net.variables)},
        reports,
        iterations,
        history,
        {
            "generators": t1 - t0 - seconds.get("warm_start", 0.0),
            **seconds,
            "pmpnbp": t2 - t1,
            "decode": t3 - t2,
        },
    )


@contextmanager
def refined(world):
    """A world with ``refine(bool)`` (the kitchen) checks finely while decoding and reporting."""
    refine = getattr(world, "refine", None)
    if refine:
        refine(True)
    try:
        yield
    finally:
        if refine:
            refine(False)


def factor_reports(
    net: ConstraintNetwork, registry: Registry, world, world_name: str, assignment: dict
) -> list[FactorReport]:
    """Every factor of ``net`` evaluated at ``assignment`` (variable name -> value)."""
    engine = _Inference(
        net, registry, world, world_name, np.random.default_rng(0), PMPNBPConfig(), {}
    )
    return engine.reports([np.asarray(assignment[v.name], float) for v in net.variables])


def _infer_windowed(net, registry, world, world_name, rng, config, noise) -> InferenceResult:
    """Bind window after window (inference/windowed.py), then report on the whole network."""
    chosen = choice_steps(net)
    committed: dict[int, np.ndarray] = {}
    history, iterations, seconds = [], 0, {}
    for window in windows(steps_of(net), config.window, config.window_commit):
        attempts = [window]
        if window.start > 0:
            attempts.append(replace(window, start=max(0, window.start - config.window_commit)))
        for attempt in attempts:
            kept = {a: x for a, x in committed.items() if chosen[a] < attempt.start}
            sub, used = subnetwork(net, chosen, attempt, kept)
            result = _infer_whole(sub, registry, world, world_name, rng, config, noise)
            history.extend(result.history)
            iterations += result.iterations
            for key, value in result.seconds.items():
                seconds[key] = seconds.get(key, 0.0) + value
            if result.solved:
                break
        committed = kept
        for k, a in enumerate(used):
            if a not in committed and chosen[a] < attempt.commit:
                committed[a] = np.asarray(result.assignment[sub.variables[k].name], float)
    t0 = time.perf_counter()
    engine = _Inference(net, registry, world, world_name, rng, config, noise)
    for i, v in enumerate(net.variables):
        if i not in committed:  # known values
            committed[i] = sample_belief(v.belief, rng, 1, v.dimension)[0]
    assign = [committed[i] for i in range(len(net.variables))]
    with refined(world):
        reports = engine.reports(assign)
    seconds["decode"] = seconds.get("decode", 0.0) + time.perf_counter() - t0
    return InferenceResult(
        {v.name: assign[i] for i, v in enumerate(net.variables)},
        reports,
        iterations,
        history,
        seconds,
    )


def infer(
    net: ConstraintNetwork,
    registry: Registry,
    world,
    world_name: str,
    rng: np.random.Generator,
    config: PMPNBPConfig | None = None,
    noise: dict[str, np.ndarray] | None = None,
) -> InferenceResult:
    """Bind every variable of ``net`` by max-product PMPNBP (see the module docstring); a
    skeleton longer than ``config.window`` steps window by window (inference/windowed.py)."""
    config = config or PMPNBPConfig()
    if config.combine not in ("union", "product"):
        raise InputError(f"combine must be 'union' or 'product', not {config.combine!r}")
    if config.window and not 0 < config.window_commit <= config.window:
        raise InputError(
            f"window_commit must be between 1 and window ({config.window}), "
            f"not {config.window_commit}"
        )
    if config.window and steps_of(net) > config.window:
        return _infer_windowed(net, registry, world, world_name, rng, config, noise or {})
    return _infer_whole(net, registry, world, world_name, rng, config, noise or {})

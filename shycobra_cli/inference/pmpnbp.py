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
   normalised Gaussian density of the sub-samples (paper §IV-F). A variable whose value the
   problem's belief describes (an object's perceived pose; ``robust_beliefs``) is no choice of
   the plan: it is held at its most likely value and its J sub-samples are drawn from the
   belief itself, in the same weights — every noise source the problem declares at once.
3. **belief.** bel(x) is the normalised product (or union) of all incoming messages, resampled.

The initial samples are the forward pass's particles (inference/forward.py). After each
iteration the max-product assignment (one coordinate-ascent sweep over the current samples) is
scored by its joint log weight Σ_f log σ_f (+ log priors), its paths checked finely, and the
best is kept;
inference stops after K iterations, or once the hard factors' and priors' part of that maximum
joint belief has not passed its best (by ``min_gain``) for ``patience`` iterations and the best
satisfies every factor (or, in the ``warm_start`` ablation, a feasible warm start is there
to fall back on); ``stop`` then says which (STOP_*), and the iteration. The final
assignment is decoded by
coordinate ascent over the final sample sets, generator proposals and local perturbations,
with block moves of a variable and its generator-derived followers, starting from the best
assignment seen; a world with a ``refine(bool)`` method (the kitchen)
is asked to check finely while decoding and reporting.

Anytime: at the ``deadline`` the iterations stop — at the top of an iteration, or between two
messages (that half-done iteration is dropped) — and the decoding at the next sweep
or variable, each keeping the best assignment so far; ``timed_out`` then says so.
"""

from __future__ import annotations

import numpy as np

from .. import progress
from ..deadline import Deadline
from ..language.syntax import Known
from ..plugins import ConstraintSpec, GeneratorContext
from .config import (  # noqa: F401  (the names the package imports from here)
    STOP_CEILING,
    STOP_CONVERGED,
    STOP_DEADLINE,
    STOP_SETTLED,
    SUBSAMPLE_WEIGHTS,
    WARM_START,
    PMPNBPConfig,
)
from .decoding import Decoding
from .priors import is_discrete, log_prior
from .robust import RobustWeights
from .specs import factor_specs
from .weights import LOG_FLOOR, logsumexp, normalise, systematic


class _Inference(RobustWeights, Decoding):
    def __init__(
        self, net, registry, world, world_name, rng, config, noise, deadline: Deadline | None = None
    ):
        self.net, self.world, self.rng, self.cfg = net, world, rng, config
        self.deadline = deadline or Deadline()
        self.timed_out = False  # a loop stopped at the deadline (out_of_time)
        self.stop = STOP_CEILING  # why ``run`` stopped (STOP_*)
        self.specs: list[ConstraintSpec] = factor_specs(net, registry, world_name)
        # each factor's log weight at its tolerance (-inf for a soft one)
        self.edges = [
            float(spec.log_weight(np.array([spec.tolerance]))[0])
            if np.isfinite(spec.tolerance)
            else -np.inf
            for spec in self.specs
        ]
        # soft factors (infinite tolerance: Motion's preference for short paths) only rank
        # candidates the hard ones leave equal; they do not pick which candidates an
        # expensive factor is evaluated on (else the closest perturbations always win)
        self.soft = [bool(np.isinf(spec.tolerance)) for spec in self.specs]
        n = len(net.variables)
        self.fixed = [isinstance(v.belief, Known) for v in net.variables]
        self._draw_believed(net, rng, config)
        self.free = [i for i in range(n) if not self.fixed[i]]
        self.factors_of = [net.factors_of(i) for i in range(n)]
        self.bounds = [world.bounds(v.type) for v in net.variables]
        self._draw_noise(net, rng, config.noise_subsamples, noise)
        # each variable's type's own generator (no via constraint), where there is one
        self.type_generators = [
            registry.find_generator(v.type, world_name, None) for v in net.variables
        ]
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

    def out_of_time(self) -> bool:
        """Whether the deadline has passed (and, once it has, ``timed_out``): the check at
        the loop boundaries of the iterations and the decoding."""
        if not self.timed_out and self.deadline.expired():
            self.timed_out = True
        return self.timed_out

    # ------------------------------------------------------------ evaluation
    def _clip(self, i: int, x: np.ndarray) -> np.ndarray:
        b = self.bounds[i]
        return x if b is None else np.clip(x, b[0], b[1])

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

    def joint_parts(self, assign: list[np.ndarray]) -> tuple[float, float]:
        """The joint log weight of an assignment in two parts: the hard factors' and the
        priors' (how well it holds and how likely it is), and the soft factors' (preferences:
        Motion's short paths)."""
        hard = soft = 0.0
        for j, f in enumerate(self.net.factors):
            w = float(self._robust(j, {a: assign[a] for a in f.variables}, None, 1)[0])
            if self.soft[j]:
                soft += w
            else:
                hard += w
        for i in self.free:
            p = self._prior(i, assign[i][None])
            hard += 0.0 if p is None else float(p[0])
        return hard, soft

    # ------------------------------------------------------------ message passing
    def _combine(self, logws: list[np.ndarray]) -> np.ndarray:
        """Per-sample log weight of the union (or product) of messages on one support."""
        if not logws:
            return None
        if self.cfg.combine == "product":
            return np.sum(logws, axis=0)
        normed = np.stack([normalise(w) for w in logws])
        return logsumexp(normed, axis=0) - np.log(len(logws))

    def _best_of_union(self, logws: list[np.ndarray]) -> int:
        if self.cfg.combine == "product":
            return int(np.argmax(np.sum(logws, axis=0)))
        normed = np.stack([normalise(w) for w in logws])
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
        self, init: list[np.ndarray], settle: bool = False
    ) -> tuple[list[np.ndarray], list[float], int, list[np.ndarray]]:
        """Message passing from the samples ``init`` (each variable's first its elite): the
        best assignment, the best joint log weight per iteration, the iterations run and each
        variable's candidates for decoding. It stops once the best has not improved for
        ``patience`` iterations and satisfies every factor — or, with ``settle`` (a feasible
        binding to fall back on: the warm start), whether or not it does: the decoding's
        refined proposals resolve what is left, else the fallback is returned."""
        cfg, net = self.cfg, self.net
        support = [s.copy() for s in init]
        belief = [s.copy() for s in init]
        msgs = {(j, i): np.zeros(cfg.samples) for i in self.free for j in self.factors_of[i]}
        priors = {i: self._prior(i, support[i]) for i in self.free}
        best = [s[0].copy() for s in init]
        with self.finely():
            best_hard, best_soft = self.joint_parts(best)
        best_joint, history, stall, done = best_hard + best_soft, [], 0, 0
        self.stop = STOP_CEILING
        for it in range(1, cfg.iterations + 1):
            if self.out_of_time():
                self.stop = STOP_DEADLINE
                break
            progress.iteration(it, cfg.iterations, best_joint)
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
                if self.out_of_time():
                    break
                priors[i] = self._prior(i, support[i])
                cheap_total = np.zeros(cfg.samples) if priors[i] is None else priors[i].copy()
                costly = []
                for j in self.factors_of[i]:
                    if self.out_of_time():  # a message of M x J rows can take long
                        break
                    if self.specs[j].expensive and cfg.lazy_messages < cfg.samples:
                        costly.append(j)
                        continue
                    msgs[(j, i)] = self._message(j, i, support, best, xhat)
                    if not self.soft[j]:
                        cheap_total += msgs[(j, i)]
                for j in costly:
                    if self.out_of_time():
                        break
                    # ranked by the cheap messages and the expensive ones evaluated before it:
                    # the expensive factors of a variable then look at the same samples, so a
                    # sample clear of one is checked against the next (on rows picked apart,
                    # a sample known clear of all of a transit posture's three paths was rare)
                    msgs[(j, i)] = self._lazy_message(j, i, support, best, xhat, cheap_total)
                    cheap_total = cheap_total + msgs[(j, i)]
            if self.timed_out:  # the messages are half updated: the iteration is dropped
                self.stop = STOP_DEADLINE
                break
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
                belief[i] = support[i][systematic(self.rng, combined, cfg.samples)]
            if cfg.iteration_sweeps:
                current = self.decode(
                    current, support, sweeps=cfg.iteration_sweeps, refine=False, lazy=1
                )
            with self.finely():  # the best is judged as the replay judges it
                hard, soft = self.joint_parts(current)
            joint = hard + soft
            if joint > best_joint + 1e-9:
                # kept; an iteration that did not raise the hard factors' and priors' part
                # past its best so far by min_gain counts towards patience as none would:
                # shorter paths alone (the soft part), or a margin won back that an earlier
                # iteration traded for them, do not keep the iterations going (the decoding
                # shortens the paths)
                stall = 0 if hard > best_hard + cfg.min_gain else stall + 1
                best_joint, best_hard, best = joint, max(best_hard, hard), current
            else:
                stall += 1
            history.append(best_joint)
            done = it
            if stall >= cfg.patience:
                with self.finely():
                    feasible = self.feasible(best)
                if feasible:
                    self.stop = STOP_CONVERGED
                    break
                if settle:
                    self.stop = STOP_SETTLED
                    break
        return best, history, done, [np.concatenate([s, b]) for s, b in zip(support, belief)]

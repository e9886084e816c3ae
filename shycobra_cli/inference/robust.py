"""The weights of a factor over the noise (paper §IV-F, our reading): J sub-samples of every
noisy variable (execution noise, φ^j = φ + δ ε_j) and of every believed one (its most likely
value and J - 1 draws of the problem's belief), mixed into one log weight: their mean
(1/J) Σ_j σ_f(φ^j, x̂…), the expected weight under the noise, or — the paper's Eq., read
literally — Σ_j p̂(φ^j) σ_f(φ^j, x̂…) with p̂ their normalised density, or per source: the
noise's by density, the belief's by their mean, combined as independent
(``PMPNBPConfig.subsample_weights``). A factor that declares the probability its step
executes (``constraint(success=…)``) is weighed by that instead (``success``, the default). A part of the PMPNBP engine (``pmpnbp._Inference``
inherits it), split off by concern: these methods use the engine's factors and specs."""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from ..errors import ShycobraError
from ..plugins import Spread
from .priors import covariance, most_likely, sample_belief
from .weights import LOG_FLOOR, logsumexp, normalise

# log weight a factor loses beyond its tolerance as planned (sub-sample 0; its noisy copies
# are weighed as they are): a binding that violates a factor ranks below one that holds it, whatever it gains elsewhere — a Grip's robust margin, a
# shorter path — and among violating bindings the smaller violation still ranks higher (a
# path 0.3 mm too deep weighed more than a collision-free detour; cook's decoding took it)
VIOLATED = 100.0
# the least probability a declared ``success`` is taken at (its log: -27.6, far above a
# violated factor's VIOLATED below): a step all but certain to fail still ranks above one
# that fails as planned
SUCCESS_FLOOR = 1e-12


def mirrored(offsets: np.ndarray) -> np.ndarray:
    """The offsets (J, d) with every second one from the second on replaced by the negative
    of the one before it: sub-sample 0 alone, then pairs ±ε (antithetic sub-samples). The
    draws are fixed for the run (common random numbers) and the inference optimises the
    binding against them: with J independent draws it learned them — a pick's hand moved
    1-2 mm off the grasp where those 15 draws happened to land inside the capture region,
    and fresh noise missed (retrieve, 7 mrad: 7 misses in a row; docs/benchmark.md). In
    pairs, no shift of the binding favours one side of a symmetric region; any prefix of
    odd length (an expensive factor's first ones) stays paired."""
    out = offsets.copy()
    out[2::2] = -out[1:-1:2][: len(out[2::2])]
    return out


def _believed_draws(belief, rng, j: int, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """A believed value's most likely value and its J sub-samples: that value first, then
    J - 1 draws of the belief, mirrored in pairs about the mode (``mirrored``)."""
    mode = most_likely(belief, dim)
    draws = np.concatenate([mode[None], sample_belief(belief, rng, j - 1, dim)])
    return mode, mode + mirrored(draws - mode)


def _density(mode: np.ndarray, draws: np.ndarray) -> np.ndarray:
    """Log density (up to a constant) of each draw under a normal of the draws' spread per
    dimension around the mode; dimensions the belief does not spread do not count."""
    var = np.var(draws, axis=0)
    spread = var > 1e-18
    z2 = np.square(draws[:, spread] - mode[spread]) / var[spread]
    return -0.5 * np.sum(z2, axis=1)


@contextmanager
def refined(world):
    """The world checking finely (``World.refine``: the kitchen's paths at the physics
    replay's resolution), as it did before after."""
    before = world.refine(True)
    try:
        yield
    finally:
        world.refine(before)


class RobustWeights:
    def _draw_believed(self, net, rng, config) -> None:
        """Believed values (``robust_beliefs``): each is fixed at its most likely value, with
        J draws of its belief and their log densities."""
        j = config.noise_subsamples
        self.believed: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.believed_logp: dict[int, np.ndarray] = {}
        self.believed_cov: dict[int, np.ndarray] = {}  # (d, d): a declared success's spread
        if config.robust_beliefs:
            for i, v in enumerate(net.variables):
                if v.belief is not None and not self.fixed[i]:
                    self.fixed[i] = True
                    self.believed[i] = _believed_draws(v.belief, rng, j, v.dimension)
                    self.believed_logp[i] = _density(*self.believed[i])
                    self.believed_cov[i] = covariance(v.belief, v.dimension)

    def _draw_noise(self, net, rng, j: int, noise: dict) -> None:
        """Each variable's execution noise (its type's, or None) and J standard normal draws
        of it in antithetic pairs (``mirrored``), fixed for the run (common random numbers);
        sub-sample 0 is the value itself: the binding as planned is one of its J outcomes."""
        self.noise = [noise.get(v.type) for v in net.variables]
        # expensive factors' weights by row while decoding (``Decoding.decode``), else None
        self.memo: dict[tuple, dict[bytes, float]] | None = None
        self.eps = [mirrored(rng.standard_normal((j, v.dimension))) for v in net.variables]
        for e in self.eps:
            e[0] = 0.0
        self.eps_logp = [normalise(-0.5 * np.sum(np.square(e), axis=-1)) for e in self.eps]

    def _call(self, j: int, rows: dict[int, np.ndarray], n: int) -> np.ndarray:
        """Log weights (n,) of factor j with each variable's value(s): (n, d) rows or (d,)."""
        spec = self.specs[j]
        args = self._args(j, rows, n)
        try:
            v = np.asarray(spec.function(self.world, *args), dtype=float)
        except ShycobraError:
            raise
        except Exception as err:
            raise ShycobraError(
                f"constraint {spec.name} ({spec.world}) raised {type(err).__name__}: {err}"
            ) from err
        return self._log_weights(spec, v, n)

    @staticmethod
    def _log_weights(spec, v: np.ndarray, n: int) -> np.ndarray:
        """A constraint's violations (n,) as log weights (NaN: violated without bound)."""
        if v.shape != (n,):
            raise ShycobraError(f"constraint {spec.name} returned shape {v.shape}, expected ({n},)")
        v = np.where(np.isnan(v), np.inf, v)
        return np.maximum(spec.log_weight(v), LOG_FLOOR)

    def _args(self, j: int, rows: dict[int, np.ndarray], n: int) -> list:
        """Factor j's arguments: symbols as they are, variables as (n, d) rows."""
        args = []
        for a in self.net.factors[j].arguments:
            if isinstance(a, int):
                x = rows[a]
                args.append(x if x.ndim == 2 else np.broadcast_to(x, (n, x.shape[0])))
            else:
                args.append(a)
        return args

    def _clear(self, j: int, rows: dict[int, np.ndarray], noisy: list[int], n: int, jj: int):
        """For a factor that declares its clearance (``plugins.Clearance``): its log weights
        (n,) at ``rows`` (sub-sample 0) and which of the noisy sub-samples (n, jj) are known
        to hold — their moves (noise × draw) cannot close the clearance by the factor's
        Lipschitz bounds, so their weight is the clear one, exactly — or None when it does
        not declare one, or not for every noisy argument."""
        f, spec = self.net.factors[j], self.specs[j]
        if spec.clearance is None or not noisy or jj < 2:
            return None
        args = self._args(j, rows, n)
        reach = spec.clearance.reach(self.world, *args)
        bound = np.zeros((n, jj))
        for a in noisy:
            moves = np.abs(self.noise[a] * self.eps[a][:jj])
            for k, arg in enumerate(f.arguments):
                if arg != a:
                    continue
                if k not in reach:
                    return None
                bound += np.asarray(reach[k]) @ moves.T
        signed = np.asarray(spec.clearance.signed(self.world, *args, floor=float(bound.max())))
        lw = self._log_weights(spec, np.maximum(signed, 0.0), n)
        return lw, bound <= -signed[:, None]

    def _robust(
        self, j: int, values: dict[int, np.ndarray], target: int | None, n: int
    ) -> np.ndarray:
        """Log weights of factor j; noisy variables (the target only, or all when target is
        None) and believed ones are replaced by their J sub-samples and the weights mixed by
        p̂ (paper §IV-F) — the first ``expensive_subsamples`` of them for an expensive
        factor. Sub-samples weigh only the rows that hold as planned (sub-sample 0, the
        value itself, within the tolerance); a row that does not is ranked by how far it is
        from holding, and an expensive factor is not evaluated on its other sub-samples."""
        f = self.net.factors[j]
        noisy = [
            a
            for a in f.variables
            if self.noise[a] is not None and (target is None or a == target) and not self.fixed[a]
        ]
        believed = [a for a in f.variables if a in self.believed]

        def weigh(rows: dict[int, np.ndarray], m: int) -> np.ndarray:
            # a soft factor (a preference, never violated: the kitchen's and the planar
            # world's short Motion) weighs the binding as planned: noise cannot make a
            # preference fail, and its 16 copies were 1.7 s of a serve-meal run's 21
            if np.isinf(self.specs[j].tolerance):
                return self._call(j, rows, m)
            if not noisy and not believed:
                return self._beyond(j, self._call(j, rows, m))
            if self.specs[j].success is not None and self.cfg.subsample_weights == "success":
                return self._succeeding(j, rows, noisy, believed, m)
            return self._mixed(j, rows, noisy, believed, m)

        if self.specs[j].expensive and self.memo is not None:
            return self._remembered(j, values, noisy, n, weigh)
        return weigh(values, n)

    def _beyond(self, j: int, lw: np.ndarray) -> np.ndarray:
        """Log weights as planned, ``VIOLATED`` lower where beyond factor j's tolerance (a
        physical margin; a zero tolerance asks for an exact fit, graded by the weight alone)."""
        if self.specs[j].tolerance <= 0.0:
            return lw
        return np.maximum(np.where(lw < self.edges[j], lw - VIOLATED, lw), LOG_FLOOR)

    def _succeeding(
        self, j: int, values: dict[int, np.ndarray], noisy: list[int], believed: list[int], n: int
    ) -> np.ndarray:
        """Factor j's log weights (n,) by the probability that its step executes (its
        declared ``success``) under its noisy variables' execution noise and its believed
        ones' beliefs — the weight the sub-samples estimate, without their sampling error,
        so no binding is chosen for suiting J fixed draws. A row that fails as planned ranks
        as it does in ``_mixed``: below every row that holds, by how far it is off."""
        spec, f = self.specs[j], self.net.factors[j]
        spread: dict[int, np.ndarray] = {}
        for k, a in enumerate(f.arguments):
            if not isinstance(a, int) or (a not in noisy and a not in believed):
                continue
            d = self.net.variables[a].dimension
            cov = np.zeros((d, d))
            if a in noisy:
                cov += np.diag(np.broadcast_to(np.square(self.noise[a]), (d,)))
            if a in believed:
                cov += self.believed_cov[a]
            spread[k] = cov
        try:
            p = np.asarray(
                spec.success(self.world, *self._args(j, values, n), spread=Spread(spread))
            )
        except ShycobraError:
            raise
        except Exception as err:
            raise ShycobraError(
                f"success of constraint {spec.name} ({spec.world}) raised "
                f"{type(err).__name__}: {err}"
            ) from err
        if p.shape != (n,):
            raise ShycobraError(f"success of {spec.name} returned shape {p.shape}, expected ({n},)")
        lw = self._call(j, values, n)
        edge = self.edges[j]
        held = np.log(np.clip(np.nan_to_num(p, nan=0.0), SUCCESS_FLOOR, 1.0))
        robust = np.where(lw < edge, self._beyond(j, lw) + (lw - edge), held)
        return np.maximum(robust, LOG_FLOOR)

    @contextmanager
    def _coarsely(self):
        """An expensive factor's noisy copies of a binding checked at the messages'
        resolution, also while decoding (a world with ``refine``: the kitchen's paths at 10
        states, not 37). Sub-sample 0, the binding itself, is checked at the validation's
        resolution: what the inference reports is what the physics replay checks; the
        copies only rank how robust a binding is (cook's decoding: CFreeH's copies were
        5.1 s of a 21 s run)."""
        before = self.world.refine(False)
        try:
            yield
        finally:
            self.world.refine(before)

    def finely(self):
        """The world checking finely (``refined``): where a binding is judged as a whole — the
        forward pass's particles, each iteration's best, the decoding and the reports — it is
        judged as the physics replay will judge it; the messages check coarsely."""
        return refined(self.world)

    def _remembered(self, j: int, values: dict[int, np.ndarray], noisy: list[int], n: int, weigh):
        """An expensive factor's log weights, each row's computed once (by ``weigh``) while
        decoding, which scores the current assignment and the best candidates again and
        again: there the weights are a function of the row, the noisy variables and the
        draws (fixed for the run), and the world checks at one resolution (``refined``)."""
        memo = self.memo.setdefault((j, tuple(noisy)), {})
        f = self.net.factors[j]
        parts = [
            values[a] if values[a].ndim == 2 else np.broadcast_to(values[a], (n, len(values[a])))
            for a in f.variables
        ]
        keys = [row.tobytes() for row in np.ascontiguousarray(np.concatenate(parts, axis=1))]
        first: dict[bytes, int] = {}  # each row not remembered yet, at its first occurrence
        for i, k in enumerate(keys):
            if k not in memo:
                first.setdefault(k, i)
        if first:
            at = np.fromiter(first.values(), int, len(first))
            sub = {a: (values[a][at] if values[a].ndim == 2 else values[a]) for a in f.variables}
            memo.update(zip(first, weigh(sub, len(at)).tolist()))
        return np.array([memo[k] for k in keys])

    def _mixture(self, noisy: list[int], believed: list[int], jj: int) -> np.ndarray:
        """Log weights (jj,) of the sub-samples in a factor's mixture: each 1/J (``mean``:
        the draws follow the noise, so their mean estimates the expected weight), or each
        by its normalised density jointly over the sources (``density``: paper §IV-F,
        p̂(φ^j), literally)."""
        mode = self.cfg.subsample_weights
        mode = "per-source" if mode == "success" else mode  # a factor without a success
        if mode == "mean" or (mode == "per-source" and not noisy):
            return np.full(jj, -np.log(jj))
        return normalise(
            sum((self.eps_logp[a][:jj] for a in noisy), np.zeros(jj))
            + sum((self.believed_logp[a][:jj] for a in believed if mode == "density"), np.zeros(jj))
        )

    def _per_source(
        self, j: int, rows: dict, noisy: list[int], believed: list[int], n: int, logp: np.ndarray
    ):
        """``per-source``: each source mixed on its own, the other at its value as planned —
        the execution noise's sub-samples by their density (the paper's p̂), the belief's
        draws by their mean (they are draws of it: p̂ would count its density twice) — and
        the two combined as independent, E_ε E_b σ / σ_0. Paired, sub-sample 0 (ε = 0 with
        the belief's mode) took 73 % of a drawer pick's mixture and the belief's shape
        hardly counted (a helper's trace at δp 4 mm ×3). ``logp``: the noise's mixture
        (``_mixture``, which weighs no belief here). The log weights (n, jj) of the
        noise's sub-samples (0: the value as planned, the belief at its mode) and the
        combined log weight (n,)."""
        jj = self.cfg.noise_subsamples
        at_mode = {
            a: (np.broadcast_to(r[:, :1], r.shape) if a in believed else r) for a, r in rows.items()
        }
        planned = {
            a: (np.broadcast_to(r[:, :1], r.shape) if a in noisy else r) for a, r in rows.items()
        }
        lw_noise, lw_belief = (
            self._call(j, {a: r.reshape(n * jj, -1) for a, r in part.items()}, n * jj).reshape(
                n, jj
            )
            for part in (at_mode, planned)
        )
        robust = (
            logsumexp(lw_noise + logp[None], axis=1)
            + logsumexp(lw_belief - np.log(jj), axis=1)
            - lw_noise[:, 0]
        )
        return lw_noise, robust

    def _mixed(
        self, j: int, values: dict[int, np.ndarray], noisy: list[int], believed: list[int], n: int
    ) -> np.ndarray:
        """The mixture over the sub-samples of factor j's noisy and believed variables."""
        f = self.net.factors[j]
        jj = self.cfg.noise_subsamples
        expensive = self.specs[j].expensive
        if expensive:
            jj = min(jj, self.cfg.expensive_subsamples)
        rows = {}
        for a in f.variables:
            x = (
                values[a]
                if values[a].ndim == 2
                else np.broadcast_to(values[a], (n, values[a].shape[0]))
            )
            if a in noisy:
                sub = x[:, None, :] + self.noise[a] * self.eps[a][None, :jj]
                rows[a] = self._clip(a, sub.reshape(n * jj, -1)).reshape(n, jj, -1)
            elif a in believed:  # the same J draws of the belief under every sample
                rows[a] = np.broadcast_to(self.believed[a][1][:jj], (n, jj, x.shape[1]))
            else:
                rows[a] = np.broadcast_to(x[:, None, :], (n, jj, x.shape[1]))
        edge = self.edges[j]
        logp = self._mixture(noisy, believed, jj)
        if expensive:  # sub-sample 0 first; the others only where it holds and may not
            lw = np.full((n, jj), LOG_FLOOR)
            first = {a: r[:, 0] for a, r in rows.items()}
            clear = None if believed else self._clear(j, first, noisy, n, jj)
            if clear is None:
                lw[:, 0] = self._call(j, first, n)
                known = np.zeros((n, jj), dtype=bool)
            else:
                lw[:, 0], known = clear
                lw[known] = self._log_weights(self.specs[j], np.zeros(1), 1)[0]  # clear
            known[:, 0] = True
            todo = np.argwhere((lw[:, :1] >= edge) & ~known)  # (row, sub-sample) pairs
            if len(todo):
                rest = {a: r[todo[:, 0], todo[:, 1]] for a, r in rows.items()}
                with self._coarsely():
                    lw[todo[:, 0], todo[:, 1]] = self._call(j, rest, len(todo))
            robust = logsumexp(lw + logp[None], axis=1)
        elif self.cfg.subsample_weights in ("success", "per-source") and noisy and believed:
            lw, robust = self._per_source(j, rows, noisy, believed, n, logp)
            logp = logp - np.log(jj)  # sub-sample 0's share of both mixtures
        else:
            lw = self._call(j, {a: r.reshape(n * jj, -1) for a, r in rows.items()}, n * jj)
            lw = lw.reshape(n, jj)
            robust = logsumexp(lw + logp[None], axis=1)
        # ... and it must hold as planned: sub-sample 0 (the value itself, a believed one at
        # its most likely) beyond the tolerance costs what it is beyond it, and its robust
        # weight is sub-sample 0's share of the mixture alone (a lower bound of the whole
        # mixture): the robust weights rank the bindings that hold, they do not trade
        # holding for robustness, and a binding that fails as planned gains nothing from
        # sub-samples that happen to hold
        fails = lw[:, 0] < edge
        robust = np.where(fails, self._beyond(j, lw[:, 0]) + logp[0] + (lw[:, 0] - edge), robust)
        return np.maximum(robust, LOG_FLOOR)


__all__ = ["RobustWeights"]

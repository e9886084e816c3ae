"""The robot's belief (paper §IV-A): categoricals over discrete facts (which drawer holds the
pear), weighted particle sets over object poses, and the configurations it believes its arm
is at (the commanded ones). Updated by Bayes' rule from observations."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..language.syntax import Atom, Categorical, Gaussian, Known, Uniform, WeightedSamples

PARTICLES = 100  # particles per pose belief
# Below this effective sample size a pose observation re-seeds the particles from itself:
# the prior did not cover where the object turned out to be.
MIN_EFFECTIVE = 2.0
# ... and so does an observation no particle explains: the nearest one beyond this squared
# whitened distance, the 99.9 % point of the chi-square distribution with 3 degrees of
# freedom (a position observation's). A missed pick pushed the pear 34 mm; the observation
# was 9.7 sigma from the nearest particle, yet the two or three nearest kept an effective
# size of 2.3, the belief resampled them, moved 5 mm and shrank to 1.7 mm — 27 mm wrong —
# and the next two picks missed the same way (a simulate run). It is not enough
# on its own: a miss on the tray pushed the pear 14 mm, the nearest of 100 particles was
# 3.9 sigma from what was seen, the belief moved 3 mm, and the next pick missed and knocked
# the pear over (seed 1): an object the robot disturbed re-seeds (``reseed``)
OUTLIER = 16.27
# ... and so does a belief what failures felt contradict: one that gave everything felt
# since it was seeded a probability below this, the same 0.1 % as OUTLIER's. A pear put in
# the basin 15.7 mm from where the belief put it (it slid between the pads on the way),
# believed within 1.3-3.1 mm: each pick aimed at the belief and a finger came down on the
# pear, felt stops the belief gave 0.11, 0.07, 0.04, ... each, so weighing them only
# narrowed it round the wrong place (to 0.3 mm), and the looks, 8 mm across the ray and 24
# along it, moved it 4 % each. Nine stopped picks in a row (cook, δp 8 mm ×3, bench --seed
# 6363 problem 4, SHY-COBRA). A particle filter's support is where it already believes;
# evidence against all of it has to re-seed it (Lenser & Veloso's sensor resetting).
CONTRADICTED = 1e-3


def _regularised(
    drawn: np.ndarray, values: np.ndarray, weights: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Resampled particles ``drawn`` (n, d) made distinct again by a Gaussian kernel on the
    posterior (``values`` (N, d) with ``weights``): shrunk towards its mean by a = √(1 − h²)
    and jittered with covariance h² V, V the posterior's, so the set keeps the posterior's
    mean and covariance (Liu & West's kernel shrinkage, 2001); h is Silverman's bandwidth
    for n particles in d dimensions, (4 / (n (d + 2)))^(1 / (d + 4)) — 0.46 for 100
    particles in the plane. Before, the jitter was half the look's std whatever the
    posterior: each update added a quarter of the look's variance, so the belief stopped
    narrowing at 0.8 of one look's spread however often the robot looked (a helper's trace:
    eight looks at the pear in a drawer, the belief 8.6–10.6 mm along the camera's ray
    throughout, its mean 3–12 mm off the pear; seven picks missed in a row)."""
    n, d = drawn.shape
    h = (4.0 / (n * (d + 2))) ** (1.0 / (d + 4))
    mean = weights @ values
    centred = values - mean
    cov = (centred * weights[:, None]).T @ centred
    scale, axes = np.linalg.eigh(cov)  # V = axes diag(scale) axesᵀ, a root as below
    root = axes * np.sqrt(np.maximum(scale, 0.0))
    a = np.sqrt(1.0 - h * h)
    return a * drawn + (1.0 - a) * mean + h * rng.standard_normal((n, d)) @ root.T


@dataclass
class ParticleSet:
    values: np.ndarray  # (N, d)
    weights: np.ndarray  # (N,), normalised
    # position axes (of x, y, z) the problem declares exact — a Gaussian's std 0 there: the
    # pear standing on its drawer's floor, its height known — stay exact, and a perception
    # is conditioned on them (``observe``). Before, the resampling jitter spread the pear's
    # height by 3.6 mm and every re-seed after a miss by the look's 7.5 mm; known, it makes
    # the error along a downward camera ray observable (``execution/camera``: a drawer
    # pick's along-ray error 10.5 → 6.2 mm rms after a re-seed, a helper's 300 looks)
    known: tuple[int, ...] = ()
    # the probability the belief gave everything failures felt since it was seeded (``weigh``)
    felt: float = 1.0

    @property
    def mean(self) -> np.ndarray:
        return self.weights @ self.values

    @classmethod
    def from_belief(cls, entry, rng: np.random.Generator, n: int = PARTICLES) -> ParticleSet:
        if isinstance(entry, Known):
            return cls(np.array([entry.value], float), np.ones(1))
        if isinstance(entry, Gaussian):
            mean = np.array(entry.mean, float)
            std = np.broadcast_to(np.array(entry.std, float), mean.shape)
            exact = tuple(int(i) for i in np.flatnonzero(std[:3] == 0)) if len(mean) >= 3 else ()
            values = mean + std * rng.standard_normal((n, len(mean)))
            return cls(values, np.full(n, 1 / n), exact if len(exact) < 3 else ())
        if isinstance(entry, Uniform):
            values = rng.uniform(entry.low, entry.high, size=(n, len(entry.low)))
            return cls(values, np.full(n, 1 / n))
        if isinstance(entry, WeightedSamples):
            w = np.array(entry.weights, float)
            return cls(np.array(entry.values, float), w / w.sum())
        raise TypeError(entry)

    def observe(self, z: np.ndarray, noise, rng: np.random.Generator, reseed: bool = False) -> None:
        """Bayes' rule for a position observation z ~ N(x, Σ) (x, y, z; yaw read as is), Σ
        the (3, 3) ``noise`` covariance or a std per axis, then systematic resampling
        regularised by a kernel that keeps the posterior's mean and covariance
        (``_regularised``); an observation the particles do not explain (too
        few carry the weight, or none is within ``OUTLIER``: the object was moved, e.g.
        pushed by a missed pick) re-seeds them from itself, as it does when ``reseed``: the
        robot disturbed the object before it looked. Axes ``known`` exactly stay as they
        are, and the look is conditioned on them: its error there is known, so the other
        axes' share of it is taken out (z_f − Σ_fk Σ_kk⁻¹ (z_k − x_k), covariance
        Σ_ff − Σ_fk Σ_kk⁻¹ Σ_kf: a Gaussian conditioned on part of it)."""
        n = max(len(self.values), PARTICLES)
        cov = np.asarray(noise, float)
        cov = cov if cov.ndim == 2 else np.eye(3) * float(noise) ** 2
        if not np.any(cov > 0):
            self.values, self.weights = np.array([z], float), np.ones(1)
            return
        z = np.array(z, float)
        free = [i for i in range(min(3, self.values.shape[1])) if i not in self.known]
        if self.known:
            k = list(self.known)
            gain = np.linalg.solve(cov[np.ix_(k, k)], cov[np.ix_(k, free)]).T
            z[free] -= gain @ (z[k] - self.values[0, k])
            z[k] = self.values[0, k]
            cov = cov[np.ix_(free, free)] - gain @ cov[np.ix_(k, free)]
        root = np.linalg.cholesky(cov)
        e = np.linalg.solve(root, (self.values[:, free] - z[free]).T)  # whitened residuals
        d2 = np.sum(np.square(e), axis=0)
        logw = np.log(np.maximum(self.weights, 1e-300)) - 0.5 * d2
        w = np.exp(logw - logw.max())
        w /= w.sum()
        if reseed or 1.0 / np.sum(w**2) < MIN_EFFECTIVE or d2.min() > OUTLIER:
            values = np.tile(z, (n, 1))
            values[:, free] += rng.standard_normal((n, len(free))) @ root.T
            self.felt = 1.0
        else:
            positions = (rng.uniform() + np.arange(n)) / n
            values = self.values[np.minimum(np.searchsorted(np.cumsum(w), positions), len(w) - 1)]
            values = values.copy()
            values[:, free] = _regularised(values[:, free], self.values[:, free], w, rng)
        values[:, 3:] = z[3:]
        self.values, self.weights = values, np.full(n, 1 / n)

    def position_covariance(self) -> np.ndarray:
        """(3, 3) the weighted covariance of the particles' positions (x, y, z)."""
        centred = self.values[:, :3] - self.mean[:3]
        return (centred * self.weights[:, None]).T @ centred

    @classmethod
    def put_down(
        cls,
        value: np.ndarray,
        taken: ParticleSet,
        rng: np.random.Generator,
        n: int = PARTICLES,
        exact: tuple[int, ...] = (),
    ) -> ParticleSet:
        """The belief of an object put down at ``value`` (where the robot aimed it): as
        uncertain about where it came to rest as it was, when it took the object, about
        where it stood (``taken``, its last pose belief): the fingers took it wherever it
        was, and the error the pick inherited rides in the hand to the placement. It keeps
        ``taken``'s exact axes, and the ``exact`` ones (those its surface fixes) at
        ``value``. Exact (one particle) instead, the look after the placement re-seeded it
        from itself, and the placement's knowledge was lost: a pear put in the basin 6 mm
        from where it was aimed, seen 28 mm off along the camera's ray (δp 8 mm ×3), and
        four picks in a row stopped on it (cook, bench --seed 4242 problem 6)."""
        value = np.asarray(value, float)
        cov = taken.position_covariance()
        known = tuple(sorted(set(taken.known) | set(exact)))
        free = [i for i in range(min(3, len(value))) if i not in known]
        values = np.tile(value, (n, 1))
        if free and np.any(np.diag(cov)[free] > 0):
            root = np.linalg.cholesky(cov[np.ix_(free, free)] + 1e-12 * np.eye(len(free)))
            values[:, free] += rng.standard_normal((n, len(free))) @ root.T
        return cls(values, np.full(n, 1 / n), known)

    def weigh(self, likelihood: np.ndarray) -> bool:
        """Bayes' rule for what a failure felt (``ContactObservation``): each particle's
        weight times the likelihood of it. False, and the belief left as it was, when the
        belief contradicts what was felt: the probability it gave everything felt since it
        was seeded (``felt``, the product of each Σ w·L) fell below ``CONTRADICTED``. The
        caller then re-seeds it from the look that follows and weighs that by what was
        felt (``execution/observing``)."""
        likelihood = np.asarray(likelihood, float)
        felt = self.felt * float(self.weights @ likelihood)
        if felt < CONTRADICTED:
            return False
        w = self.weights * likelihood
        self.weights, self.felt = w / w.sum(), felt
        return True

    def shift(self, offset: np.ndarray) -> None:
        """Move every particle by ``offset`` (the object believed elsewhere: another drawer,
        whose floor its known height follows)."""
        self.values = self.values + offset

    def as_entry(self, target: str) -> Known | WeightedSamples:
        if len(self.values) == 1:
            return Known(target, tuple(float(v) for v in self.values[0]))
        return WeightedSamples(
            target,
            tuple(tuple(float(v) for v in row) for row in self.values),
            tuple(float(w) for w in self.weights),
        )


@dataclass
class CategoricalBelief:
    facts: list[Atom]
    probabilities: np.ndarray

    @property
    def most_likely(self) -> Atom:
        return self.facts[int(np.argmax(self.probabilities))]  # first on ties

    def observe(self, fact: Atom, holds: bool) -> None:
        """Bayes' rule for a noise-free observation that ``fact`` holds (or not)."""
        keep = np.array([(f == fact) == holds for f in self.facts], float)
        p = self.probabilities * keep
        if p.sum() == 0:  # the observation contradicts the belief: trust the observation
            p = keep
        self.probabilities = p / p.sum()

    def as_entry(self) -> Categorical | None:
        alive = [(f, float(p)) for f, p in zip(self.facts, self.probabilities) if p > 0]
        if len(alive) == 1:
            return None  # certain: a plain fact of the state
        return Categorical(tuple(f for f, _ in alive), tuple(p for _, p in alive))


@dataclass
class Belief:
    categoricals: list[CategoricalBelief] = field(default_factory=list)
    continuous: dict[str, ParticleSet] = field(default_factory=dict)  # by continuous object

    @classmethod
    def from_problem(cls, problem, rng: np.random.Generator) -> Belief:
        return cls(
            [
                CategoricalBelief(list(c.facts), np.array(c.probabilities, float))
                for c in problem.categoricals()
            ],
            {
                name: ParticleSet.from_belief(entry, rng)
                for name, entry in problem.continuous_belief().items()
            },
        )

    def settle(self) -> list[Atom]:
        """Drop the categoricals that have become certain; their facts (for the state)."""
        certain = [c for c in self.categoricals if c.as_entry() is None]
        self.categoricals = [c for c in self.categoricals if c not in certain]
        return [c.most_likely for c in certain]

    def categorical_of(self, fact: Atom) -> CategoricalBelief | None:
        return next((c for c in self.categoricals if fact in c.facts), None)

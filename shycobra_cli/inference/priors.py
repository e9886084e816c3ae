"""Sampling from, and the log density of, the beliefs a problem declares."""

from __future__ import annotations

import numpy as np

from ..language.syntax import ContinuousBelief, Gaussian, Known, Uniform, WeightedSamples


def sample_belief(
    belief: ContinuousBelief, rng: np.random.Generator, n: int, dim: int
) -> np.ndarray:
    """``n`` samples ``(n, dim)`` from ``belief``."""
    if isinstance(belief, Known):
        return np.tile(np.asarray(belief.value, float), (n, 1))
    if isinstance(belief, Gaussian):
        std = np.broadcast_to(np.asarray(belief.std, float), (dim,))
        return np.asarray(belief.mean, float) + std * rng.standard_normal((n, dim))
    if isinstance(belief, Uniform):
        return rng.uniform(np.asarray(belief.low, float), np.asarray(belief.high, float), (n, dim))
    if isinstance(belief, WeightedSamples):
        values = np.asarray(belief.values, float)
        w = np.asarray(belief.weights, float)
        return values[rng.choice(len(values), size=n, p=w / w.sum())]
    raise TypeError(f"cannot sample {belief!r}")


def log_prior(belief: ContinuousBelief, x: np.ndarray) -> np.ndarray:
    """Log density (up to a constant) of each row of ``x`` under ``belief``."""
    if isinstance(belief, Gaussian):
        std = np.maximum(np.asarray(belief.std, float), 1e-12)
        return -0.5 * np.sum(np.square((x - np.asarray(belief.mean, float)) / std), axis=-1)
    if isinstance(belief, Uniform):
        inside = np.all((x >= np.asarray(belief.low)) & (x <= np.asarray(belief.high)), axis=-1)
        return np.where(inside, 0.0, -np.inf)
    if isinstance(belief, WeightedSamples):
        values = np.asarray(belief.values, float)
        w = np.asarray(belief.weights, float)
        nearest = np.argmin(np.linalg.norm(x[:, None, :] - values[None], axis=-1), axis=1)
        return np.log(w[nearest] / w.sum())
    return np.zeros(x.shape[0])


def most_likely(belief: ContinuousBelief, dim: int) -> np.ndarray:
    """The single most likely value: the known value, a Gaussian's mean, a box's centre, the
    particle of highest weight (among equal weights, the one nearest the weighted mean)."""
    if isinstance(belief, Known):
        return np.asarray(belief.value, float)
    if isinstance(belief, Gaussian):
        return np.broadcast_to(np.asarray(belief.mean, float), (dim,)).copy()
    if isinstance(belief, Uniform):
        return (np.asarray(belief.low, float) + np.asarray(belief.high, float)) / 2
    if isinstance(belief, WeightedSamples):
        values = np.asarray(belief.values, float)
        w = np.asarray(belief.weights, float)
        top = np.flatnonzero(w >= w.max() * (1 - 1e-9))
        mean = (w / w.sum()) @ values
        return values[top[np.argmin(np.linalg.norm(values[top] - mean, axis=1))]].copy()
    raise TypeError(f"no most likely value of {belief!r}")


def covariance(belief: ContinuousBelief, dim: int) -> np.ndarray:
    """The belief's covariance (dim, dim): 0 for a known value, a Gaussian's std², a box's
    width²/12, the particles' weighted covariance (all of them, not J draws of them)."""
    if isinstance(belief, Known):
        return np.zeros((dim, dim))
    if isinstance(belief, Gaussian):
        std = np.broadcast_to(np.asarray(belief.std, float), (dim,))
        return np.diag(np.square(std))
    if isinstance(belief, Uniform):
        width = np.asarray(belief.high, float) - np.asarray(belief.low, float)
        return np.diag(np.broadcast_to(np.square(width) / 12.0, (dim,)))
    if isinstance(belief, WeightedSamples):
        values = np.asarray(belief.values, float)
        w = np.asarray(belief.weights, float)
        w = w / w.sum()
        centred = values - w @ values
        return np.einsum("n,ni,nj->ij", w, centred, centred)
    raise TypeError(f"no covariance of {belief!r}")


def is_discrete(belief: ContinuousBelief | None) -> bool:
    """Beliefs whose support is fixed: no kernel jitter when resampling."""
    return isinstance(belief, (Known, WeightedSamples))

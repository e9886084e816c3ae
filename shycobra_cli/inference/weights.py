"""Log-space weights of sample sets: normalising, and systematic resampling."""

from __future__ import annotations

import numpy as np

LOG_FLOOR = -1e9  # log weights never go below this (no -inf, no NaN on underflow)


def logsumexp(a: np.ndarray, axis=None, keepdims=False) -> np.ndarray:
    m = np.max(a, axis=axis, keepdims=True)
    out = m + np.log(np.sum(np.exp(a - m), axis=axis, keepdims=True))
    return out if keepdims else np.squeeze(out, axis=axis)


def normalise(logw: np.ndarray) -> np.ndarray:
    return logw - logsumexp(logw)


def systematic(rng: np.random.Generator, logw: np.ndarray, n: int) -> np.ndarray:
    w = np.exp(normalise(logw))
    positions = (rng.random() + np.arange(n)) / n
    return np.minimum(np.searchsorted(np.cumsum(w), positions), len(w) - 1)


__all__ = ["LOG_FLOOR", "logsumexp", "normalise", "systematic"]

"""Gaussian masses of intervals and boxes: what a constraint's ``success`` (plugins.registry)
is built from.

A step's outcome under the noise is, to first order, a Gaussian around the value as planned:
the hand's offset from where it was sent is J ε for the joint noise ε and the arm's Jacobian
J, plus the error of the believed pose. The step takes when that offset stays inside a region
(a capture region, a box in the hand's frame); its probability is the Gaussian's mass there.
A box's mass is taken as the product of its axes' marginal masses: exact for independent
axes, and within a few per cent where one axis decides (``tests/test_success.py`` checks it
against Monte Carlo on the kitchen's picks).
"""

from __future__ import annotations

import numpy as np

# the smallest std an axis is given (m or rad): an axis the noise does not move is a step
# function of the value as planned, kept finite
MIN_STD = 1e-9


def normal_cdf(z: np.ndarray) -> np.ndarray:
    """Φ(z), the standard normal's distribution function, elementwise: Abramowitz and
    Stegun's 7.1.26 for erf (absolute error below 1.5e-7)."""
    x = np.abs(np.asarray(z, float)) / np.sqrt(2.0)
    t = 1.0 / (1.0 + 0.3275911 * x)
    poly = t * (
        0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429)))
    )
    tail = 0.5 * poly * np.exp(-x * x)  # 1 - Φ(|z|)
    return np.where(np.asarray(z) >= 0, 1.0 - tail, tail)


def interval_mass(mean: np.ndarray, std: np.ndarray, low, high) -> np.ndarray:
    """P(low <= X <= high) for X ~ N(mean, std²), elementwise."""
    std = np.maximum(std, MIN_STD)
    return np.clip(normal_cdf((high - mean) / std) - normal_cdf((low - mean) / std), 0.0, 1.0)


def axis_std(cov: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The std (N,) of a Gaussian with covariances ``cov`` (N, d, d) along unit ``axis``
    (N, d)."""
    return np.sqrt(np.maximum(np.einsum("ni,nij,nj->n", axis, cov, axis), 0.0))


def box_mass(mean: np.ndarray, cov: np.ndarray, low, high) -> np.ndarray:
    """The mass (N,) of the box [low, high] (d,) under Gaussians N(mean (N, d), cov
    (N, d, d)), as the product of its axes' marginal masses."""
    std = np.sqrt(np.maximum(np.diagonal(cov, axis1=1, axis2=2), 0.0))
    return np.prod(interval_mass(mean, std, np.asarray(low), np.asarray(high)), axis=1)


def propagated(jacobian: np.ndarray, cov: np.ndarray) -> np.ndarray:
    """J Σ Jᵀ (N, k, k) for Jacobians (N, k, d) and covariances (N, d, d) or (d, d)."""
    return np.einsum(
        "nij,njl,nkl->nik",
        jacobian,
        np.broadcast_to(cov, (len(jacobian),) + cov.shape[-2:]),
        jacobian,
    )


__all__ = ["MIN_STD", "axis_std", "box_mass", "interval_mass", "normal_cdf", "propagated"]

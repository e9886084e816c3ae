"""The checks of a problem's belief entries that need only the entry and the domain's
continuous types' dimensions (``checker.check_problem`` runs them): vectors of the right
length and finite, standard deviations not negative, a box the right way round, weights
that can be normalised, a perception's parameters in range. Each is reported at the value
(``file:line:column``)."""

from __future__ import annotations

import math

from ..errors import PDDLSemanticError
from .syntax import (
    ContinuousBelief,
    ExecutionNoise,
    Gaussian,
    Known,
    Location,
    Perception,
    Uniform,
    WeightedSamples,
    location_of,
)


def check_continuous_belief(entry: ContinuousBelief, dim: int) -> None:
    """A belief over a continuous object of dimension ``dim`` fits it."""
    if isinstance(entry, Gaussian):
        _check_vector(entry.mean, dim, ":mean", entry.loc)
        _check_vector(entry.std, dim, ":std", entry.loc, allow_scalar=True)
        _check_std(entry.std, entry.loc)
    elif isinstance(entry, Uniform):
        _check_vector(entry.low, dim, ":low", entry.loc)
        _check_vector(entry.high, dim, ":high", entry.loc)
        for axis, (lo, hi) in enumerate(zip(entry.low, entry.high)):
            if lo > hi:
                raise PDDLSemanticError(
                    f":high is below :low on axis {axis} ({hi:g} < {lo:g})",
                    location_of(hi, location_of(entry.high, entry.loc)),
                )
    elif isinstance(entry, Known):
        _check_vector(entry.value, dim, ":value", entry.loc)
    elif isinstance(entry, WeightedSamples):
        for row in entry.values:
            _check_vector(row, dim, "a sample", entry.loc)
        at = location_of(entry.weights, entry.loc)
        if len(entry.weights) != len(entry.values):
            raise PDDLSemanticError(
                f"{len(entry.values)} samples but {len(entry.weights)} weights", at
            )
        if any(w < 0 for w in entry.weights) or sum(entry.weights) <= 0:
            raise PDDLSemanticError("weights must be non-negative with a positive sum", at)


def check_execution_noise(entry: ExecutionNoise, dims: dict[str, int]) -> None:
    """``(noise TYPE :std …)`` names a continuous type and gives it one std (or one an axis)."""
    if entry.type not in dims:
        raise PDDLSemanticError(
            f"(noise {entry.type} …) must name a continuous type of the domain", entry.loc
        )
    _check_vector(entry.std, dims[entry.type], ":std", entry.loc, allow_scalar=True)
    _check_std(entry.std, entry.loc)


def _check_vector(
    values: tuple[float, ...], dim: int, what: str, loc: Location, allow_scalar=False
):
    at = location_of(values, loc)
    if len(values) != dim and not (allow_scalar and len(values) == 1):
        raise PDDLSemanticError(
            f"{what} has {len(values)} number(s), the type has dimension {dim}", at
        )
    for v in values:
        if not math.isfinite(v):
            raise PDDLSemanticError(f"{what} must be finite", location_of(v, at))


def _check_std(std: tuple[float, ...], loc: Location) -> None:
    at = location_of(std, loc)
    for s in std:
        if s < 0:
            raise PDDLSemanticError(
                f":std must not be negative (0 is exact on its axis), found {s:g}",
                location_of(s, at),
            )


def check_perception(entry: Perception, dims: dict[str, int]) -> None:
    if entry.type not in dims:
        raise PDDLSemanticError(
            f"(perception {entry.type} …) must name a continuous type of the domain", entry.loc
        )
    if not math.isfinite(entry.std) or entry.std < 0:
        raise PDDLSemanticError(
            f":std must be a number >= 0, found {entry.std:g}", location_of(entry.std, entry.loc)
        )
    if not math.isfinite(entry.ray_ratio) or entry.ray_ratio <= 0:
        raise PDDLSemanticError(
            f":ray-ratio must be a number > 0, found {entry.ray_ratio:g}",
            location_of(entry.ray_ratio, entry.loc),
        )
    if entry.camera is not None and len(entry.camera) != 3:
        raise PDDLSemanticError(
            f":camera must be three numbers (x y z), found {len(entry.camera)}",
            location_of(entry.camera, entry.loc),
        )

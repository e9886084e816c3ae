"""A problem's ``:belief`` entries: what the robot believes of its continuous objects (a
normal, a uniform box, a particle set, a known value), of facts (a categorical over
alternatives), and of its execution noise and perception."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from .formulas import Atom
from .located import NOWHERE, Location


@dataclass(frozen=True)
class Gaussian:
    """Independent normal noise per dimension around ``mean``."""

    target: str
    mean: tuple[float, ...]
    std: tuple[float, ...]
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class Uniform:
    """Uniform over the axis-aligned box ``[low, high]``."""

    target: str
    low: tuple[float, ...]
    high: tuple[float, ...]
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class WeightedSamples:
    """An explicit particle set: rows of ``values`` with (unnormalised) ``weights``."""

    target: str
    values: tuple[tuple[float, ...], ...]
    weights: tuple[float, ...]
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class Known:
    """A continuous object whose value is known exactly."""

    target: str
    value: tuple[float, ...]
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class Categorical:
    """Exactly one of several ground facts holds, with the given probabilities."""

    facts: tuple[Atom, ...]
    probabilities: tuple[float, ...]
    loc: Location = field(default=NOWHERE, compare=False)

    @property
    def most_likely(self) -> Atom:
        best = max(self.probabilities)
        return self.facts[self.probabilities.index(best)]


@dataclass(frozen=True)
class ExecutionNoise:
    """``(noise conf :std 0.02)``: where the robot ends up differs from every commanded value
    of this continuous type by zero-mean Gaussian noise (the paper's joint noise δc)."""

    type: str
    std: tuple[float, ...]
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class Perception:
    """``(perception pose :std 0.005 :ray-ratio 3 :camera (0 0 1.2))``: how the robot's
    camera perceives values of this continuous type (an object's pose): zero-mean normal
    noise of std ``std`` across the viewing ray and ``ray_ratio`` × ``std`` along it, the
    camera at ``camera`` in the robot base's frame (execution/noise.py)."""

    type: str
    std: float
    ray_ratio: float = 1.0
    camera: tuple[float, ...] | None = None
    loc: Location = field(default=NOWHERE, compare=False)


ContinuousBelief = Union[Gaussian, Uniform, WeightedSamples, Known]
BeliefEntry = Union[
    Gaussian, Uniform, WeightedSamples, Known, Categorical, ExecutionNoise, Perception
]

# S-expression payload of a ``:world`` section: names and keywords as str, numbers as float,

"""What a world reports back after executing one step: did its effect happen, and what the
robot observed. Worlds that can act (the kitchen) return these from ``executor.execute``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..language.syntax import Atom


@dataclass(frozen=True)
class FactObservation:
    fact: Atom
    holds: bool


@dataclass(frozen=True)
class PoseObservation:
    obj: str
    value: np.ndarray  # a noisy perception of its pose
    covariance: np.ndarray | None = None  # (3, 3) of its position, as the sensor has it
    # seen after the robot disturbed it (a grasp that missed, a placement that did not
    # stay): it may have moved anywhere, and what was believed of it before says nothing
    disturbed: bool = False


@dataclass(frozen=True)
class ContactObservation:
    """What a failure felt of an object's pose: ``likelihood`` (N, 4) poses -> (N,) the
    probability of what happened were the object at each (a finger stopped on it: it was
    not between the fingers). Weighs the object's pose belief before the step's looks."""

    obj: str
    likelihood: Callable[[np.ndarray], np.ndarray]


@dataclass
class StepOutcome:
    ok: bool = True  # the step's effect happened (False: an error, the paper's N.E)
    expected: bool = True  # the observations match the step's expected effect
    detail: str = ""
    kept: tuple[str, ...] = ()  # predicates of the effect that still happened on an error
    observations: list[FactObservation | PoseObservation | ContactObservation] = field(
        default_factory=list
    )
    # facts the world found to hold after an error: where an object it let go came to rest
    # (on a surface, in a container), so a later plan can pick it from there
    found: tuple[Atom, ...] = ()
    # atoms over the step's parameters that hold after an error in place of the state's atoms
    # of the same predicate: where the arm really is (a push that lost the handle leaves the
    # hand at the grip, not where the push was to end)
    ended: tuple[Atom, ...] = ()
    # objects the world found lying where no action of the domain can act on them (settled
    # past their tipping angle): a later step that needs one ends the run
    tipped: tuple[str, ...] = ()

"""What a world reports back after executing one step: did its effect happen, and what the
robot observed (``StepOutcome``); and what executes the steps (``Executor``). Worlds that can
act (the kitchen; ``worlds/contract.Executable``) return an executor, and it returns these
from ``execute``."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from ..language.syntax import Atom

if TYPE_CHECKING:
    from ..planner.skeleton import SkeletonStep
    from .watching import Recording, Viewing, Watcher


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


class ErrorKind(Enum):
    """Why a step's effect did not happen, as the bench counts errors (``bench/error_kinds.py``);
    each value is the kind's name in the bench's ``error_steps`` column."""

    NONE = ""  # no error: the step's effect happened
    GRASP = "grasp"  # a grasp did not hold the object
    CONSTRAINT = "constraint"  # the reached values missed a constraint (``StepOutcome.missed``)
    HIT = "hit"  # a motion hit the world
    PLACEMENT = "placement"  # a released object did not stay where it was put
    GRIP = "missed"  # the fingers missed a fixture's grip (a drawer's handle bar)
    PRESS = "pressed"  # a press touched nothing (a button)
    NOTHING_SEEN = "nothing"  # an inspection with nothing to look into (every drawer closed)
    NOT_HELD = "cannot"  # a placement of something the hand does not hold
    OTHER = "error"  # an error the executor gave no kind


@dataclass
class StepOutcome:
    ok: bool = True  # the step's effect happened (False: an error, the paper's N.E)
    expected: bool = True  # the observations match the step's expected effect
    detail: str = ""  # what happened, for people (no program parses it: see ``error``)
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
    # why the effect did not happen, when ``ok`` is False (NONE: the executor did not say,
    # counted as OTHER); for CONSTRAINT, ``missed`` names the constraint (as registered)
    error: ErrorKind = ErrorKind.NONE
    missed: str = ""

    @property
    def error_kind(self) -> ErrorKind:
        """The error's kind: NONE when the effect happened, OTHER when the executor gave none."""
        if self.ok:
            return ErrorKind.NONE
        return ErrorKind.OTHER if self.error is ErrorKind.NONE else self.error


def error_label(kind: ErrorKind, missed: str = "") -> str:
    """An error kind as the bench names it: the missed constraint's name for CONSTRAINT
    ("Handle", "Stable"), else the kind's value ("grasp", "hit")."""
    return missed if kind is ErrorKind.CONSTRAINT and missed else kind.value


@runtime_checkable
class Executor(Protocol):
    """What executes a plan's steps in a world's physics (``worlds/contract.Executable``),
    holding the true state; the execution loop (``loop.py``) drives it. It only reports what
    happened and what the robot observed: the belief update is the loop's. Planning moves
    things around in the same simulation, so the loop calls ``restore`` after it."""

    seconds: float  # wall time spent executing, the watchers' excluded
    watching_s: float  # wall time its watchers took (a window's pacing, a video's frames)
    faults: list[str]  # faults injected on purpose (SimulationConfig.faults), set by the loop
    rng: np.random.Generator  # the execution noise's generator; the belief update draws from it

    def execute(self, step: SkeletonStep, values: dict[str, np.ndarray]) -> StepOutcome:
        """Execute one bound step (``values``: its continuous parameters' values) from the
        true state; what happened and what the robot observed."""
        ...

    def restore(self, save: bool = False) -> None:
        """Put the simulation back in the true state (``save``: first make the state as it is
        now the true state)."""
        ...

    def watch(self, viewing: Viewing | None, recording: Recording | None) -> list[Watcher]:
        """Let a window (``viewing``, when the world has one) and a video (``recording``)
        watch what executes from now on; the watchers. An executor that cannot show or
        record a run raises ``InputError``."""
        ...

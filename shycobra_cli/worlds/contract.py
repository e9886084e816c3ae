"""What a world is: every method shycobra's core (inference, the baseline, execution, the
bench, the CLI, binding and repair) calls on a world object, declared in one place.

A world plugin is a class registered under a name (``@world("name")`` or the
``shycobra.worlds`` entry-point group). ``World`` is what every world answers; subclass
``WorldBase`` to inherit its neutral defaults and write only what the world needs (the planar
world writes ``from_spec`` and ``bounds``). The registry checks a world class against
``World`` when it hands it out (``check_world_class``): a class that lacks a member is a
one-line ``InputError`` naming it (exit 2), not an ``AttributeError`` deep in a run.

What only some worlds can do is a capability, a protocol of its own, checked with
``isinstance`` (``issubclass`` on a class) where it is used: ``Validating`` (a physics replay
of a bound plan: ``plan`` validates, ``repair`` rebinds what it refuses), ``Executable`` (an
``Executor`` that runs plans in the world's physics: ``simulate``, ``plan --gui``) and
``Snapshotting`` (``plan --snapshot``). A world without physics says so through its type.

Constraint functions and generators receive the world object as their first argument; what
they use of it is between a world and its own plugins, and not part of this contract.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:
    from ..execution.noise import NoiseModel
    from ..execution.outcome import Executor
    from ..inference.result import InferenceResult
    from ..language.syntax import Atom, Problem, WorldSpec
    from ..network.graph import ConstraintNetwork
    from ..planner.symbolic import SymbolicPlan
    from ..task import Task

# a continuous type's sampling box: (lower, upper), each (d,)
Bounds = tuple[np.ndarray, np.ndarray]


@runtime_checkable
class World(Protocol):
    """The methods the core calls on every world (``WorldBase`` has defaults for all but
    ``from_spec``)."""

    @classmethod
    def from_spec(cls, spec: WorldSpec, problem: Problem) -> World:
        """Build the world from the problem's ``(:world NAME entry…)`` section. A value it
        cannot use is an ``InputError`` at the value (``spec``'s entries know their
        ``location_of``). A world that has a window (an ``Executable`` one) also takes
        ``gui=True`` (``simulate --gui``, ``plan --gui``)."""
        ...

    def bounds(self, type_name: str) -> Bounds | None:
        """The box the samples of a continuous type are kept inside (the inference clips
        to it), or None: unbounded. Default: None for every type."""
        ...

    def refine(self, fine: bool) -> bool:
        """Check expensive constraints (a trajectory's collisions) as finely as the world's
        validation does (``fine``) or at the messages' coarser resolution; whether it checked
        finely before. The inference calls it around decoding and reporting. Default: a
        world with one resolution does nothing and returns False."""
        ...

    def perceived_as(
        self,
        obj: str,
        seen: np.ndarray,
        facts: Iterable[Atom],
        believed: Callable[[str], np.ndarray],
    ) -> np.ndarray:
        """What a perception ``seen`` of ``obj``'s pose says about the pose its ``(at obj
        ?p)`` fact names, the believed state being ``facts`` (``believed(name)``: the
        believed mean of a pose). The kitchen carries a load's perception back to where it
        stood when loaded. Default: ``seen`` itself."""
        ...

    def located_as(
        self,
        obj: str,
        named: np.ndarray,
        facts: Iterable[Atom],
        believed: Callable[[str], np.ndarray],
    ) -> np.ndarray:
        """Where poses ``named`` (N, d) of ``obj``'s ``(at obj ?p)`` fact put the object
        now, in the frame its perceptions are in: ``perceived_as``'s inverse, row by row
        (what a failure felt is of the object where it is, ``execution/observing``). The
        kitchen carries a load's pose on from where it was loaded. Default: ``named``."""
        ...

    def resting_axes(self, obj: str) -> tuple[int, ...]:
        """The axes of ``obj``'s pose a placement determines whatever the hand's error: the
        surface it is put on fixes them. A placed pose is believed exact on them, and a look
        at it is conditioned on them (``ParticleSet.known``). The kitchen: the height.
        Default: none."""
        ...

    def location_offset(self, before: Atom, after: Atom) -> np.ndarray | None:
        """How far an object's pose moves when its most likely location changes from the
        fact ``before`` to ``after`` (the pear is in drawer 1, not 2: the offset between the
        drawers), or None: the pose belief stays. Default: None."""
        ...

    def configuration_type(self) -> str:
        """The continuous type of the robot's configurations: a run's joint noise
        (``--joint-noise``, δc) is that type's execution noise when its plans are bound.
        Default: ``"conf"``."""
        ...

    def exclusion_radius(self, type_name: str, structural: bool) -> float | None:
        """How near a failed step's value a value of the type is the same one, for the next
        plans to bind it otherwise (execution/failures.py); ``structural``: the wider radius
        once the same way of doing it failed repeatedly. None: values of the type are never
        excluded. Default: None for every type (and ``exclude`` is never called)."""
        ...

    def exclude(self, name: str, values: np.ndarray, radius: float) -> str:
        """Hold ``values`` (K, d) under ``name`` for the world's ``Unlike`` constraint, whose
        symbolic argument names them (network/exclusion.py); the name. Called only for types
        ``exclusion_radius`` gives a radius. Default: refuses (``NotImplementedError``), as a
        world that excludes nothing is never asked to."""
        ...


class WorldBase:
    """Neutral defaults for every ``World`` method but ``from_spec`` (see each one's
    docstring in ``World``), as a world without noise-aware perception, discrete locations
    or failure exclusion needs them."""

    def bounds(self, type_name: str) -> Bounds | None:
        return None

    def refine(self, fine: bool) -> bool:
        return False

    def perceived_as(
        self,
        obj: str,
        seen: np.ndarray,
        facts: Iterable[Atom],
        believed: Callable[[str], np.ndarray],
    ) -> np.ndarray:
        return np.asarray(seen, float)

    def located_as(
        self,
        obj: str,
        named: np.ndarray,
        facts: Iterable[Atom],
        believed: Callable[[str], np.ndarray],
    ) -> np.ndarray:
        return np.asarray(named, float)

    def resting_axes(self, obj: str) -> tuple[int, ...]:
        return ()

    def location_offset(self, before: Atom, after: Atom) -> np.ndarray | None:
        return None

    def configuration_type(self) -> str:
        return "conf"

    def exclusion_radius(self, type_name: str, structural: bool) -> float | None:
        return None

    def exclude(self, name: str, values: np.ndarray, radius: float) -> str:
        raise NotImplementedError(
            f"{type(self).__name__} excludes no values (its exclusion_radius is None)"
        )


# ------------------------------------------------------------------ capabilities
class BoundSteps(Protocol):
    """What a world's validation reads of a bound plan (``binding.BoundPlan`` is one): the
    skeleton's steps, the network that binds their parameters and the binding."""

    symbolic: SymbolicPlan
    network: ConstraintNetwork | None
    inference: InferenceResult | None


class ValidationReport(Protocol):
    """A world's verdict on a bound plan (``Validating.validate``)."""

    checks: int  # what it checked, for the report
    seconds: float  # the wall time it took (the plan's ``validation`` stage)

    @property
    def ok(self) -> bool:
        """Physics accepts the binding."""
        ...

    @property
    def refusals(self) -> Sequence[object]:
        """What of the binding physics refused, each a ``repair.Refusal`` a rebinding keeps
        out of (empty: nothing the world can say as values to avoid; no repair)."""
        ...

    def to_dict(self) -> dict:
        """The verdict as ``plan --json`` prints it."""
        ...


@runtime_checkable
class Validating(Protocol):
    """A world that replays a bound plan in its physics, with finer checks than the
    inference's (the kitchen's ``validation.py``)."""

    def validate(self, task: Task, plan: BoundSteps) -> ValidationReport:
        """Replay ``plan`` from the task's initial state; what physics found."""
        ...


@runtime_checkable
class Executable(Protocol):
    """A world whose physics executes plans (``simulate``; ``plan --gui`` replays one)."""

    def executor(self, task: Task, noise: NoiseModel, rng: np.random.Generator) -> Executor:
        """A new ``Executor`` holding the true state, started from the task's initial
        state, executing with ``noise`` drawn from ``rng``."""
        ...


@runtime_checkable
class Snapshotting(Protocol):
    """A world that renders a picture of its scene (``plan --snapshot``)."""

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480) -> None:
        """Write a ``width`` × ``height`` PNG of the scene as it is to ``path``."""
        ...


# ------------------------------------------------------------------ checking
def protocol_members(protocol: type) -> tuple[str, ...]:
    """The members a protocol declares (methods and annotated attributes), in order."""
    declared = [n for n in vars(protocol) if not n.startswith("_")]
    annotated = [n for n in getattr(protocol, "__annotations__", {}) if n not in declared]
    return (*declared, *annotated)


def missing_member(thing: object, protocol: type) -> str | None:
    """The first member of ``protocol`` that ``thing`` (a class: its methods only; an
    instance: attributes too) does not have, or None."""
    on_class = isinstance(thing, type)
    for name in protocol_members(protocol):
        method = callable(getattr(protocol, name, None))
        if on_class and not method:
            continue  # an instance attribute: set by the constructor, not on the class
        value = getattr(thing, name, _ABSENT)
        if value is _ABSENT or (method and not callable(value)):
            return name
    return None


def check_world_class(name: str, cls: object) -> None:
    """Refuse (``InputError``, exit 2) a class registered as world ``name`` that lacks a
    method of ``World``: one line naming the method."""
    if not isinstance(cls, type):
        raise InputError(f"world '{name}' is registered as {cls!r}, not a class")
    missing = missing_member(cls, World)
    if missing is not None:
        raise InputError(
            f"world '{name}' ({cls.__module__}.{cls.__qualname__}) has no method '{missing}' "
            "of the World protocol (shycobra_cli/worlds/contract.py; WorldBase has defaults)"
        )


_ABSENT = object()

__all__ = [
    "BoundSteps",
    "Bounds",
    "Executable",
    "Snapshotting",
    "Validating",
    "ValidationReport",
    "World",
    "WorldBase",
    "check_world_class",
    "missing_member",
    "protocol_members",
]

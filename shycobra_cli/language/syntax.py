"""Typed dataclasses for domains and problems of PDDL extended with continuous parameters.

Everything the reader produces is one of these; nothing downstream sees a Lark tree. Names are
lower-cased on reading (PDDL is case-insensitive), and every element keeps the ``Location`` it was
read from so that later checks can report ``file:line:column``.

This module holds the domain and the problem and gathers the rest under one name: the values
that know their place (``located.py``), terms, formulas and effects (``formulas.py``) and a
problem's beliefs (``beliefs.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from .beliefs import (
    BeliefEntry,
    Categorical,
    ContinuousBelief,
    ExecutionNoise,
    Gaussian,
    Known,
    Perception,
    Uniform,
    WeightedSamples,
)
from .formulas import (
    TRUE,
    And,
    Arithmetic,
    Atom,
    Comparison,
    Effect,
    Exists,
    Forall,
    Formula,
    FunctionTerm,
    Imply,
    Not,
    Number,
    NumericEffect,
    NumericExpr,
    OneOf,
    Or,
    TypedName,
    When,
    effect_literals,
)
from .located import (
    NOWHERE,
    Location,
    Name,
    Real,
    SList,
    Vector,
    location_of,
)


# ------------------------------------------------------------------ domain
@dataclass(frozen=True)
class ContinuousType:
    """A type whose objects are real vectors of ``dimension`` numbers (conf, pose, grasp, traj)."""

    name: str
    dimension: int
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class PredicateSchema:
    name: str
    parameters: tuple[TypedName, ...]
    loc: Location = field(default=NOWHERE, compare=False)

    @property
    def arity(self) -> int:
        return len(self.parameters)


@dataclass(frozen=True)
class FunctionSchema:
    name: str
    parameters: tuple[TypedName, ...]
    type: str = "number"
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class ConstraintAtom:
    """One conjunct of an action's ``:constraints``: a constraint function over parameters."""

    name: str
    args: tuple[str, ...]
    loc: Location = field(default=NOWHERE, compare=False)

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


@dataclass(frozen=True)
class ConditionalConstraint:
    """``(forall (?o - disc ?po - pose) (imply (at ?o ?po) (NoOverlap ?d ?p ?o ?po)))``.

    A constraint instantiated once for every fact matching ``condition`` in the state the step
    starts from (replayed by the network compiler), e.g. one non-overlap factor per disc on the
    table. The quantified variables are bound by the match.
    """

    variables: tuple[TypedName, ...]
    condition: Atom
    constraint: ConstraintAtom
    loc: Location = field(default=NOWHERE, compare=False)

    def __str__(self) -> str:
        vs = " ".join(f"{v.name} - {v.type[0]}" for v in self.variables)
        return f"(forall ({vs}) (imply {self.condition} {self.constraint}))"


@dataclass(frozen=True)
class Action:
    name: str
    parameters: tuple[TypedName, ...]
    precondition: Formula
    effect: Effect
    constraints: tuple[ConstraintAtom | ConditionalConstraint, ...] = ()
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class DerivedPredicate:
    head: PredicateSchema
    body: Formula
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class Domain:
    name: str
    requirements: tuple[str, ...] = ()
    types: tuple[TypedName, ...] = ()  # each declared type with its parent(s)
    continuous_types: tuple[ContinuousType, ...] = ()
    constants: tuple[TypedName, ...] = ()
    predicates: tuple[PredicateSchema, ...] = ()
    functions: tuple[FunctionSchema, ...] = ()
    actions: tuple[Action, ...] = ()
    derived: tuple[DerivedPredicate, ...] = ()
    file: str = "<string>"

    @property
    def continuous(self) -> dict[str, ContinuousType]:
        return {t.name: t for t in self.continuous_types}

    def is_continuous(self, type_name: tuple[str, ...] | str) -> bool:
        names = (type_name,) if isinstance(type_name, str) else type_name
        return any(n in self.continuous for n in names)

    def predicate(self, name: str) -> PredicateSchema | None:
        return next((p for p in self.predicates if p.name == name), None)

    def action(self, name: str) -> Action | None:
        return next((a for a in self.actions if a.name == name), None)

    def continuous_parameters(self, action: Action) -> tuple[TypedName, ...]:
        return tuple(p for p in action.parameters if self.is_continuous(p.type))

    def symbolic_parameters(self, action: Action) -> tuple[TypedName, ...]:
        return tuple(p for p in action.parameters if not self.is_continuous(p.type))


# lists as list — as read, a ``Name``, ``Real`` and ``SList`` that know their ``location_of``.
SExpr = Union[str, float, list]


@dataclass(frozen=True)
class WorldSpec:
    """``(:world NAME entry…)``: which world plugin provides geometry, and its description."""

    name: str
    entries: tuple[SExpr, ...]
    loc: Location = field(default=NOWHERE, compare=False)


# ------------------------------------------------------------------ problem
@dataclass(frozen=True)
class Problem:
    name: str
    domain_name: str
    requirements: tuple[str, ...] = ()
    objects: tuple[TypedName, ...] = ()
    init: tuple[Atom, ...] = ()
    init_numeric: tuple[Comparison, ...] = ()
    goal: Formula = TRUE
    metric: tuple[str, NumericExpr] | None = None
    belief: tuple[BeliefEntry, ...] = ()
    world: WorldSpec | None = None
    file: str = "<string>"
    domain_loc: Location = field(default=NOWHERE, compare=False)

    def continuous_belief(self) -> dict[str, ContinuousBelief]:
        return {
            b.target: b
            for b in self.belief
            if not isinstance(b, (Categorical, ExecutionNoise, Perception))
        }

    def execution_noise(self) -> dict[str, ExecutionNoise]:
        return {b.type: b for b in self.belief if isinstance(b, ExecutionNoise)}

    def perception(self) -> Perception | None:
        return next((b for b in self.belief if isinstance(b, Perception)), None)

    def categoricals(self) -> tuple[Categorical, ...]:
        return tuple(b for b in self.belief if isinstance(b, Categorical))


__all__ = [
    "NOWHERE",
    "TRUE",
    "Action",
    "And",
    "Arithmetic",
    "Atom",
    "BeliefEntry",
    "Categorical",
    "Comparison",
    "ConditionalConstraint",
    "ConstraintAtom",
    "ContinuousBelief",
    "ContinuousType",
    "DerivedPredicate",
    "Domain",
    "Effect",
    "ExecutionNoise",
    "Exists",
    "Forall",
    "Formula",
    "FunctionSchema",
    "FunctionTerm",
    "Gaussian",
    "Imply",
    "Known",
    "Location",
    "Name",
    "Not",
    "Number",
    "NumericEffect",
    "NumericExpr",
    "OneOf",
    "Or",
    "Perception",
    "PredicateSchema",
    "Problem",
    "Real",
    "SExpr",
    "SList",
    "TypedName",
    "Uniform",
    "Vector",
    "WeightedSamples",
    "When",
    "WorldSpec",
    "effect_literals",
    "location_of",
]

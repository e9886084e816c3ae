"""Typed dataclasses for domains and problems of PDDL extended with continuous parameters.

Everything the reader produces is one of these; nothing downstream sees a Lark tree. Names are
lower-cased on reading (PDDL is case-insensitive), and every element keeps the ``Location`` it was
read from so that later checks can report ``file:line:column``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union


@dataclass(frozen=True)
class Location:
    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


NOWHERE = Location("<generated>", 0, 0)


# ------------------------------------------------------------------ values that know their place
# The reader gives every name, number and list it reads the ``Location`` it was written at, as
# an attribute of the value itself: a ``Name`` is a ``str``, a ``Real`` a ``float``, an
# ``SList`` a ``list`` and a ``Vector`` a ``tuple``, so code that only wants the value never
# notices. ``location_of`` reads the place back, e.g. for an error at a world entry's value.
class Name(str):
    """A name, ``?variable`` or ``:keyword`` as read (lower-cased), and where it stands."""

    loc: Location

    def __new__(cls, text: str, loc: Location = NOWHERE) -> Name:
        self = super().__new__(cls, text)
        self.loc = loc
        return self


class Real(float):
    """A number as read, and where it stands."""

    loc: Location

    def __new__(cls, value: float, loc: Location = NOWHERE) -> Real:
        self = super().__new__(cls, value)
        self.loc = loc
        return self


class SList(list):
    """A parenthesised s-expression list of a ``:belief`` entry or a ``:world`` section, and
    where its ``(`` stands."""

    loc: Location

    def __init__(self, items=(), loc: Location = NOWHERE):
        super().__init__(items)
        self.loc = loc


class Vector(tuple):
    """The numbers of a belief's ``:mean``, ``:std``, ``:low`` … and where they were written."""

    loc: Location

    def __new__(cls, items=(), loc: Location = NOWHERE) -> Vector:
        self = super().__new__(cls, items)
        self.loc = loc
        return self


def location_of(value: object, default: Location) -> Location:
    """Where ``value`` (a name, number or list the reader made) was written, else ``default``."""
    loc = getattr(value, "loc", None)
    return loc if isinstance(loc, Location) and loc.line > 0 else default


@dataclass(frozen=True)
class TypedName:
    """A name (object, constant, type or ``?variable``) with its declared type.

    ``type`` is a tuple: one type, or several for ``(either a b)``.
    """

    name: str
    type: tuple[str, ...] = ("object",)
    loc: Location = field(default=NOWHERE, compare=False)


# ------------------------------------------------------------------ numeric expressions
@dataclass(frozen=True)
class Number:
    value: float
    text: str


@dataclass(frozen=True)
class FunctionTerm:
    name: str
    args: tuple[str, ...]
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class Arithmetic:
    op: str
    operands: tuple[NumericExpr, ...]


# A bare term (object, constant or variable) can stand where a numeric/object value is expected.
NumericExpr = Union[Number, FunctionTerm, Arithmetic, str]


# ------------------------------------------------------------------ formulas (goal descriptions)
@dataclass(frozen=True)
class Atom:
    predicate: str
    args: tuple[str, ...]
    loc: Location = field(default=NOWHERE, compare=False)

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"


@dataclass(frozen=True)
class Not:
    operand: Formula


@dataclass(frozen=True)
class And:
    parts: tuple[Formula, ...]


@dataclass(frozen=True)
class Or:
    parts: tuple[Formula, ...]


@dataclass(frozen=True)
class Imply:
    antecedent: Formula
    consequent: Formula


@dataclass(frozen=True)
class Exists:
    variables: tuple[TypedName, ...]
    body: Formula


@dataclass(frozen=True)
class Forall:
    variables: tuple[TypedName, ...]
    body: Formula


@dataclass(frozen=True)
class Comparison:
    """``(op left right)`` over numeric expressions, or ``(= a b)`` of an object fluent."""

    op: str
    left: NumericExpr
    right: NumericExpr
    loc: Location = field(default=NOWHERE, compare=False)


Formula = Union[Atom, Not, And, Or, Imply, Exists, Forall, Comparison]


# ------------------------------------------------------------------ effects
@dataclass(frozen=True)
class When:
    condition: Formula
    effect: Effect


@dataclass(frozen=True)
class OneOf:
    """FOND non-deterministic effect; parsed so such files can be read, rejected for planning."""

    options: tuple[Effect, ...]
    loc: Location = field(default=NOWHERE, compare=False)


@dataclass(frozen=True)
class NumericEffect:
    op: str  # increase | decrease | assign | scale-up | scale-down
    target: NumericExpr
    value: NumericExpr
    loc: Location = field(default=NOWHERE, compare=False)


# An effect is Atom (add), Not(Atom) (delete), And, Forall, When, OneOf or NumericEffect.
Effect = Union[Atom, Not, And, Forall, When, OneOf, NumericEffect]

TRUE = And(())


def effect_literals(effect: Effect, strict: bool = False) -> list[tuple[bool, Atom]]:
    """The (positive, atom) literals of an effect's conjunction, in order. Other parts
    (forall, when, oneof, numeric) are skipped, or refused when ``strict``."""
    if isinstance(effect, And):
        return [lit for part in effect.parts for lit in effect_literals(part, strict)]
    if isinstance(effect, Atom):
        return [(True, effect)]
    if isinstance(effect, Not) and isinstance(effect.operand, Atom):
        return [(False, effect.operand)]
    if strict:
        raise NotImplementedError(f"only literal effects are supported here, not {effect}")
    return []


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


# ------------------------------------------------------------------ problem: belief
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

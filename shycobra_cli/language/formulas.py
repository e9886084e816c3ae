"""Typed names, numeric expressions, formulas and effects of PDDL extended with continuous
parameters, as the reader makes them (``syntax.py`` gathers them with the domain and the
problem; the reader's tree transforms are ``transform/``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from .located import NOWHERE, Location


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

"""Tree → syntax for what domains and problems share: terms, goal descriptions, effects."""

from __future__ import annotations

from lark import v_args

from ..syntax import (
    And,
    Arithmetic,
    Atom,
    Comparison,
    Exists,
    Forall,
    FunctionTerm,
    Imply,
    Not,
    Number,
    NumericEffect,
    OneOf,
    Or,
    When,
)
from .base import TreeBuilder


@v_args(meta=True)
class FormulaBuilder(TreeBuilder):
    # ------------------------------------------------------------ terms and numbers
    def f_number(self, meta, children):
        return Number(float(children[0]), str(children[0]))

    def f_term(self, meta, children):
        return self._term(children[0])

    def f_head(self, meta, children):
        name, *args = children
        return FunctionTerm(name, tuple(self._term(a) for a in args), self._loc(meta))

    def f_arith(self, meta, children):
        op, *operands = children
        return Arithmetic(str(op), tuple(operands))

    # ------------------------------------------------------------ goal descriptions
    def gd_empty(self, meta, children):
        return And(())

    def gd_atom(self, meta, children):
        name, *args = children
        return Atom(name, tuple(self._term(a) for a in args), self._loc(meta))

    def gd_and(self, meta, children):
        return And(tuple(children))

    def gd_or(self, meta, children):
        return Or(tuple(children))

    def gd_not(self, meta, children):
        return Not(children[0])

    def gd_imply(self, meta, children):
        return Imply(children[0], children[1])

    def gd_exists(self, meta, children):
        return Exists(children[0], children[1])

    def gd_forall(self, meta, children):
        return Forall(children[0], children[1])

    def gd_compare(self, meta, children):
        op, left, right = str(children[0]), children[1], children[2]
        if op == "=" and isinstance(left, str) and isinstance(right, str):
            return Atom("=", (left, right), self._loc(meta))
        return Comparison(op, left, right, self._loc(meta))

    # ------------------------------------------------------------ effects
    def eff_empty(self, meta, children):
        return And(())

    def eff_atom(self, meta, children):
        return self.gd_atom(meta, children)

    def eff_not(self, meta, children):
        return Not(self.gd_atom(meta, children))

    def eff_and(self, meta, children):
        return And(tuple(children))

    def eff_forall(self, meta, children):
        return Forall(children[0], children[1])

    def eff_when(self, meta, children):
        return When(children[0], children[1])

    def eff_oneof(self, meta, children):
        return OneOf(tuple(children), self._loc(meta))

    def assign_op(self, meta, children):
        return str(children[0]).lower()

    def eff_numeric(self, meta, children):
        return NumericEffect(children[0], children[1], children[2], self._loc(meta))

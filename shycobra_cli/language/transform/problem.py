"""Tree → syntax for problems: objects, init, goal, metric (beliefs and worlds: ``belief``)."""

from __future__ import annotations

from lark import v_args

from ...errors import PDDLSyntaxError
from ..syntax import And, Atom, Comparison, Problem
from .base import Part
from .formulas import FormulaBuilder


@v_args(meta=True)
class ProblemBuilder(FormulaBuilder):
    def objects(self, meta, children):
        return Part("objects", children[0], self._loc(meta))

    def init_atom(self, meta, children):
        return self.gd_atom(meta, children)

    def init_not(self, meta, children):
        return None  # closed world: a negative initial literal says nothing new

    def init_assign(self, meta, children):
        op, head, value = children
        if str(op) != "=":
            raise PDDLSyntaxError(
                f"initial values are set with (= …), not ({op} …)", self._loc(meta)
            )
        return Comparison("=", head, value, self._loc(meta))

    def init(self, meta, children):
        return Part("init", tuple(c for c in children if c is not None), self._loc(meta))

    def goal(self, meta, children):
        return Part("goal", children[0], self._loc(meta))

    def optimization(self, meta, children):
        return str(children[0]).lower()

    def metric(self, meta, children):
        return Part("metric", (children[0], children[1]), self._loc(meta))

    def problem(self, meta, children):
        name, domain_name, *items = children
        collected: dict[str, list] = {"requirements": [], "objects": [], "init": [], "belief": []}
        single: dict[str, object] = {}
        for item in items:
            if item.kind in collected:
                collected[item.kind].extend(item.value)
            elif item.kind in single:
                raise PDDLSyntaxError(f"problem has :{item.kind} twice", item.loc)
            else:
                single[item.kind] = item.value
        init = tuple(x for x in collected["init"] if isinstance(x, Atom))
        numeric = tuple(x for x in collected["init"] if isinstance(x, Comparison))
        return Problem(
            name=name,
            domain_name=domain_name,
            requirements=tuple(collected["requirements"]),
            objects=tuple(collected["objects"]),
            init=init,
            init_numeric=numeric,
            goal=single.get("goal", And(())),
            metric=single.get("metric"),
            belief=tuple(collected["belief"]),
            world=single.get("world"),
            file=self.file,
            domain_loc=domain_name.loc,
        )

"""Semantic checks that a grammar cannot express, each reported at ``file:line:column``.

``check_domain`` and ``check_problem`` raise ``PDDLSemanticError`` on the first problem found:
undeclared types, predicates or functions, wrong arities, unbound variables, constraint atoms over
unknown names or over no continuous parameter, beliefs that do not fit their objects.
"""

from __future__ import annotations

import math

from ..errors import PDDLSemanticError
from .belief_checks import check_continuous_belief, check_execution_noise, check_perception
from .syntax import (
    Action,
    And,
    Arithmetic,
    Atom,
    Categorical,
    Comparison,
    ConditionalConstraint,
    ConstraintAtom,
    Domain,
    ExecutionNoise,
    Exists,
    Forall,
    FunctionTerm,
    Imply,
    Location,
    Not,
    NumericEffect,
    OneOf,
    Or,
    Perception,
    Problem,
    TypedName,
    When,
)

BUILTIN_TYPES = {"object", "number"}


def _loc_of(thing, fallback: Location) -> Location:
    loc = getattr(thing, "loc", None)
    return loc if loc is not None and loc.line else fallback


class _Scope:
    """Names visible in a formula: variables with their types, plus the objects/constants."""

    def __init__(
        self,
        domain: Domain,
        objects: dict[str, tuple[str, ...]],
        variables: dict[str, tuple[str, ...]],
    ):
        self.domain = domain
        self.objects = objects
        self.variables = variables

    def with_variables(self, extra: tuple[TypedName, ...]) -> _Scope:
        return _Scope(
            self.domain, self.objects, {**self.variables, **{v.name: v.type for v in extra}}
        )

    def type_of(self, term: str, loc: Location) -> tuple[str, ...]:
        if term.startswith("?"):
            if term not in self.variables:
                raise PDDLSemanticError(f"unknown variable '{term}'", _loc_of(term, loc))
            return self.variables[term]
        if term not in self.objects:
            raise PDDLSemanticError(f"unknown object or constant '{term}'", _loc_of(term, loc))
        return self.objects[term]


class _TypeTable:
    def __init__(self, domain: Domain):
        self.parents: dict[str, set[str]] = {t: set() for t in BUILTIN_TYPES}
        for t in domain.types:
            self.parents.setdefault(t.name, set()).update(p for p in t.type if p != t.name)
        for ct in domain.continuous_types:
            if ct.name in self.parents and ct.name not in BUILTIN_TYPES:
                raise PDDLSemanticError(
                    f"'{ct.name}' is declared both as a :types type and as a continuous type",
                    ct.loc,
                )
            self.parents[ct.name] = set()
        for t in domain.types:
            for parent in t.type:
                if parent not in self.parents:
                    raise PDDLSemanticError(f"undeclared type '{parent}'", t.loc)
        self.continuous = set(domain.continuous)

    def require(self, types: tuple[str, ...], loc: Location) -> None:
        for t in types:
            if t not in self.parents:
                raise PDDLSemanticError(f"undeclared type '{t}'", loc)

    def ancestors(self, t: str) -> set[str]:
        seen, todo = set(), [t]
        while todo:
            x = todo.pop()
            if x not in seen:
                seen.add(x)
                todo.extend(self.parents.get(x, ()))
        if t not in self.continuous:
            seen.add("object")
        return seen

    def compatible(self, actual: tuple[str, ...], expected: tuple[str, ...]) -> bool:
        """Could a term of type ``actual`` stand where ``expected`` is declared?"""
        return any(
            e in self.ancestors(a) or a in self.ancestors(e) for a in actual for e in expected
        )


def _check_atom(atom: Atom, scope: _Scope, types: _TypeTable, where: Location) -> None:
    loc = _loc_of(atom, where)
    if atom.predicate == "=":
        for term in atom.args:
            scope.type_of(term, loc)
        return
    schema = scope.domain.predicate(atom.predicate)
    if schema is None:
        raise PDDLSemanticError(f"undeclared predicate '{atom.predicate}'", loc)
    if len(atom.args) != schema.arity:
        raise PDDLSemanticError(
            f"predicate '{atom.predicate}' takes {schema.arity} argument(s), given {len(atom.args)}",
            loc,
        )
    for term, param in zip(atom.args, schema.parameters):
        actual = scope.type_of(term, loc)
        if not types.compatible(actual, param.type):
            raise PDDLSemanticError(
                f"argument '{term}' of '{atom.predicate}' has type {'/'.join(actual)}, "
                f"expected {'/'.join(param.type)}",
                _loc_of(term, loc),
            )


def _check_numeric(expr, scope: _Scope, where: Location) -> None:
    if isinstance(expr, FunctionTerm):
        schema = next((f for f in scope.domain.functions if f.name == expr.name), None)
        if schema is None:
            raise PDDLSemanticError(f"undeclared function '{expr.name}'", _loc_of(expr, where))
        if len(expr.args) != len(schema.parameters):
            raise PDDLSemanticError(
                f"function '{expr.name}' takes {len(schema.parameters)} argument(s), given {len(expr.args)}",
                _loc_of(expr, where),
            )
        for term in expr.args:
            scope.type_of(term, _loc_of(expr, where))
    elif isinstance(expr, Arithmetic):
        for operand in expr.operands:
            _check_numeric(operand, scope, where)
    elif isinstance(expr, str):
        scope.type_of(expr, where)


def _check_formula(f, scope: _Scope, types: _TypeTable, where: Location) -> None:
    if isinstance(f, Atom):
        _check_atom(f, scope, types, where)
    elif isinstance(f, (And, Or)):
        for part in f.parts:
            _check_formula(part, scope, types, where)
    elif isinstance(f, Not):
        _check_formula(f.operand, scope, types, where)
    elif isinstance(f, Imply):
        _check_formula(f.antecedent, scope, types, where)
        _check_formula(f.consequent, scope, types, where)
    elif isinstance(f, (Exists, Forall)):
        for v in f.variables:
            types.require(v.type, v.loc)
            if scope.domain.is_continuous(v.type):
                raise PDDLSemanticError(
                    f"cannot quantify over continuous type '{'/'.join(v.type)}'", v.loc
                )
        _check_formula(f.body, scope.with_variables(f.variables), types, where)
    elif isinstance(f, Comparison):
        _check_numeric(f.left, scope, _loc_of(f, where))
        _check_numeric(f.right, scope, _loc_of(f, where))
    else:  # pragma: no cover - the reader builds nothing else
        raise PDDLSemanticError(f"unexpected formula {f!r}", where)


def _check_effect(e, scope: _Scope, types: _TypeTable, where: Location) -> None:
    if isinstance(e, Atom):
        if e.predicate == "=":
            raise PDDLSemanticError("an effect cannot assert equality", _loc_of(e, where))
        _check_atom(e, scope, types, where)
    elif isinstance(e, Not):
        _check_effect(e.operand, scope, types, where)
    elif isinstance(e, And):
        for part in e.parts:
            _check_effect(part, scope, types, where)
    elif isinstance(e, Forall):
        _check_formula(Forall(e.variables, And(())), scope, types, where)
        _check_effect(e.body, scope.with_variables(e.variables), types, where)
    elif isinstance(e, When):
        _check_formula(e.condition, scope, types, where)
        _check_effect(e.effect, scope, types, where)
    elif isinstance(e, OneOf):
        for option in e.options:
            _check_effect(option, scope, types, where)
    elif isinstance(e, NumericEffect):
        _check_numeric(e.target, scope, _loc_of(e, where))
        _check_numeric(e.value, scope, _loc_of(e, where))


def _check_unique(names: list[TypedName], what: str) -> None:
    seen: set[str] = set()
    for n in names:
        if n.name in seen:
            raise PDDLSemanticError(f"{what} '{n.name}' is declared twice", n.loc)
        seen.add(n.name)


def _check_action(action: Action, domain: Domain, types: _TypeTable, objects) -> None:
    _check_unique(list(action.parameters), f"parameter of '{action.name}'")
    for p in action.parameters:
        types.require(p.type, p.loc)
    scope = _Scope(domain, objects, {p.name: p.type for p in action.parameters})
    _check_formula(action.precondition, scope, types, action.loc)
    _check_effect(action.effect, scope, types, action.loc)
    continuous = {p.name for p in domain.continuous_parameters(action)}
    for item in action.constraints:
        if isinstance(item, ConditionalConstraint):
            params = {p.name for p in action.parameters}
            _check_unique(list(item.variables), f"forall variable of '{action.name}'")
            for v in item.variables:
                types.require(v.type, v.loc)
                if v.name in params:  # the match would bind it, the parameter never: no factor
                    raise PDDLSemanticError(
                        f"forall variable '{v.name}' shadows a parameter of '{action.name}'; "
                        "rename it",
                        v.loc,
                    )
            inner = scope.with_variables(item.variables)
            _check_atom(item.condition, inner, types, item.loc)
            quantified = {v.name for v in item.variables if domain.is_continuous(v.type)}
            _check_constraint_atom(item.constraint, action, inner, objects, continuous | quantified)
        else:
            _check_constraint_atom(item, action, scope, objects, continuous)


def _check_constraint_atom(
    atom: ConstraintAtom, action: Action, scope: _Scope, objects, continuous
):
    for arg in atom.args:
        if arg.startswith("?") and arg not in scope.variables:
            raise PDDLSemanticError(
                f"constraint ({atom.name} …) names '{arg}', which is not a parameter of "
                f"'{action.name}'",
                _loc_of(arg, atom.loc),
            )
        if not arg.startswith("?") and arg not in objects:
            raise PDDLSemanticError(
                f"constraint ({atom.name} …) names unknown constant '{arg}'", _loc_of(arg, atom.loc)
            )
    if not continuous.intersection(atom.args):
        raise PDDLSemanticError(
            f"constraint {atom} names no continuous parameter of '{action.name}'", atom.loc
        )


def check_domain(domain: Domain) -> None:
    """Raise ``PDDLSemanticError`` at the first inconsistency in ``domain``."""
    types = _TypeTable(domain)
    _check_unique(list(domain.constants), "constant")
    for c in domain.constants:
        types.require(c.type, c.loc)
    seen_predicates: set[str] = set()
    for p in domain.predicates:
        if p.name in seen_predicates:
            raise PDDLSemanticError(f"predicate '{p.name}' is declared twice", p.loc)
        seen_predicates.add(p.name)
        for param in p.parameters:
            types.require(param.type, param.loc)
    for f in domain.functions:
        for param in f.parameters:
            types.require(param.type, param.loc)
    objects = {c.name: c.type for c in domain.constants}
    seen_actions: set[str] = set()
    for action in domain.actions:
        if action.name in seen_actions:
            raise PDDLSemanticError(f"action '{action.name}' is declared twice", action.loc)
        seen_actions.add(action.name)
        _check_action(action, domain, types, objects)
    for d in domain.derived:
        if domain.predicate(d.head.name) is None:
            raise PDDLSemanticError(f"derived predicate '{d.head.name}' is not declared", d.loc)
        scope = _Scope(domain, objects, {p.name: p.type for p in d.head.parameters})
        _check_formula(d.body, scope, types, d.loc)


def check_problem(problem: Problem, domain: Domain) -> None:
    """Raise ``PDDLSemanticError`` at the first inconsistency of ``problem`` against ``domain``."""
    if problem.domain_name != domain.name:
        raise PDDLSemanticError(
            f"problem is for domain '{problem.domain_name}', but the domain is '{domain.name}'",
            problem.domain_loc,
        )
    types = _TypeTable(domain)
    _check_unique(list(domain.constants) + list(problem.objects), "object")
    for o in problem.objects:
        types.require(o.type, o.loc)
    objects = {c.name: c.type for c in domain.constants} | {o.name: o.type for o in problem.objects}
    scope = _Scope(domain, objects, {})
    fallback = Location(problem.file, 1, 1)
    for atom in problem.init:
        _check_atom(atom, scope, types, fallback)
    for c in problem.init_numeric:
        _check_numeric(c.left, scope, _loc_of(c, fallback))
    _check_formula(problem.goal, scope, types, fallback)
    dims = {ct.name: ct.dimension for ct in domain.continuous_types}
    believed: set[str] = set()
    for entry in problem.belief:
        if isinstance(entry, Categorical):
            for fact in entry.facts:
                _check_atom(fact, scope, types, entry.loc)
            if any(p < 0 for p in entry.probabilities) or not math.isclose(
                sum(entry.probabilities), 1.0, abs_tol=1e-6
            ):
                raise PDDLSemanticError(
                    f"categorical probabilities must be non-negative and sum to 1 "
                    f"(they sum to {sum(entry.probabilities):g})",
                    entry.loc,
                )
            continue
        if isinstance(entry, Perception):
            check_perception(entry, dims)
            continue
        if isinstance(entry, ExecutionNoise):
            check_execution_noise(entry, dims)
            continue
        target = entry.target
        if target not in objects:
            raise PDDLSemanticError(f"belief over unknown object '{target}'", entry.loc)
        ctype = next((t for t in objects[target] if t in dims), None)
        if ctype is None:
            raise PDDLSemanticError(
                f"belief over '{target}', which is not of a continuous type", entry.loc
            )
        if target in believed:
            raise PDDLSemanticError(f"'{target}' has two beliefs", entry.loc)
        believed.add(target)
        check_continuous_belief(entry, dims[ctype])
    for o in problem.objects:
        if domain.is_continuous(o.type) and o.name not in believed:
            raise PDDLSemanticError(
                f"continuous object '{o.name}' has no belief; give it (known …), (gaussian …), "
                "(uniform …) or (samples …) in :belief",
                o.loc,
            )

"""Project an extended domain+problem onto plain PDDL that Fast Downward accepts.

Rules (documented in docs/language.md):

* continuous types, continuous parameters, continuous objects and ``:constraints`` are removed;
* every predicate keeps only its symbolic argument positions: ``(at ?o ?p)`` becomes ``(at ?o)``,
  ``(arm-conf ?q)`` becomes ``(arm-conf)``;
* an equality ``(= a b)`` over a continuous term is not a symbolic condition and becomes true
  (negated or not): it is the constraint network's business;
* beliefs are determinised to the most likely world: for each ``(categorical …)`` the
  alternative with the highest probability (the first listed on a tie) is added to ``:init`` and
  the other alternatives are removed from it. Continuous beliefs do not touch the symbolic state.

The projection is sound for the skeleton: the symbolic arguments of every projected action are
exactly the symbolic parameters of the original, in order, so each FD step maps back to one
extended action whose continuous parameters are then left to the constraint network.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from ..language.syntax import (
    TRUE,
    Action,
    And,
    Atom,
    Domain,
    Exists,
    Forall,
    Imply,
    Not,
    OneOf,
    Or,
    PredicateSchema,
    Problem,
    When,
)


@dataclass(frozen=True)
class Projection:
    domain: Domain
    problem: Problem
    assumed: tuple[Atom, ...]  # facts the determinisation asserted


class _Stripper:
    def __init__(self, domain: Domain, is_continuous_term: Callable[[str], bool]):
        self.domain = domain
        self.is_continuous_term = is_continuous_term
        self.keep = {
            p.name: tuple(i for i, a in enumerate(p.parameters) if not domain.is_continuous(a.type))
            for p in domain.predicates
        }

    def atom(self, a: Atom):
        if a.predicate == "=":
            return TRUE if any(self.is_continuous_term(t) for t in a.args) else a
        keep = self.keep.get(a.predicate)
        if keep is None:
            return a
        return Atom(a.predicate, tuple(a.args[i] for i in keep), a.loc)

    def __call__(self, f):
        if isinstance(f, Atom):
            return self.atom(f)
        if isinstance(f, Not):
            inner = self(f.operand)
            return TRUE if inner == TRUE else Not(inner)
        if isinstance(f, And):
            parts = tuple(p for p in (self(x) for x in f.parts) if p != TRUE)
            return And(parts)
        if isinstance(f, Or):
            return Or(tuple(self(x) for x in f.parts))
        if isinstance(f, Imply):
            return Imply(self(f.antecedent), self(f.consequent))
        if isinstance(f, (Exists, Forall)):
            return type(f)(f.variables, self(f.body))
        if isinstance(f, When):
            return When(self(f.condition), self(f.effect))
        if isinstance(f, OneOf):
            return OneOf(tuple(self(o) for o in f.options), f.loc)
        return f  # numeric conditions and effects carry no continuous parameters


def _project_action(action: Action, domain: Domain) -> Action:
    continuous = {p.name for p in domain.continuous_parameters(action)}
    strip = _Stripper(domain, lambda t: t in continuous)
    return Action(
        action.name,
        domain.symbolic_parameters(action),
        strip(action.precondition),
        strip(action.effect),
        (),
        action.loc,
    )


def project_domain(domain: Domain) -> Domain:
    if not domain.continuous_types:
        return domain
    predicates = tuple(
        PredicateSchema(
            p.name, tuple(a for a in p.parameters if not domain.is_continuous(a.type)), p.loc
        )
        for p in domain.predicates
    )
    constants = tuple(c for c in domain.constants if not domain.is_continuous(c.type))
    strip = _Stripper(domain, lambda t: False)
    derived = tuple(replace(d, body=strip(d.body)) for d in domain.derived)
    return replace(
        domain,
        continuous_types=(),
        constants=constants,
        predicates=predicates,
        derived=derived,
        actions=tuple(_project_action(a, domain) for a in domain.actions),
    )


def project(domain: Domain, problem: Problem) -> Projection:
    """Plain-PDDL domain and problem for the symbolic planner (see the module docstring)."""
    continuous_objects = {o.name for o in problem.objects if domain.is_continuous(o.type)}
    continuous_objects |= {c.name for c in domain.constants if domain.is_continuous(c.type)}
    strip = _Stripper(domain, lambda t: t in continuous_objects)

    init = list(problem.init)
    assumed: list[Atom] = []
    for cat in problem.categoricals():
        chosen = cat.most_likely
        others = {f for f in cat.facts if f != chosen}
        init = [a for a in init if a not in others]
        if chosen not in init:
            init.append(chosen)
        assumed.append(chosen)

    stripped_init = list(dict.fromkeys(strip.atom(a) for a in init))
    plain = replace(
        problem,
        objects=tuple(o for o in problem.objects if o.name not in continuous_objects),
        init=tuple(a for a in stripped_init if a != TRUE),
        goal=strip(problem.goal),
        belief=(),
        world=None,
    )
    return Projection(project_domain(domain), plain, tuple(assumed))

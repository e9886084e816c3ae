"""The believed symbolic state: ground atoms over objects, continuous objects included, and
the problem it turns into when the robot replans (init = the state, beliefs = the belief)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..language.syntax import And, Atom, Not, Or, Problem, TypedName, effect_literals
from .belief import Belief


def literals(effect) -> list[tuple[bool, Atom]]:
    """(positive, atom) pairs of a conjunction of literals, deletes first (PDDL semantics:
    an atom both deleted and added ends up true)."""
    return sorted(effect_literals(effect, strict=True), key=lambda pa: pa[0])


def holds(formula, facts: set[Atom]) -> bool:
    if isinstance(formula, Atom):
        return Atom(formula.predicate, formula.args) in facts
    if isinstance(formula, And):
        return all(holds(p, facts) for p in formula.parts)
    if isinstance(formula, Or):
        return any(holds(p, facts) for p in formula.parts)
    if isinstance(formula, Not):
        return not holds(formula.operand, facts)
    raise NotImplementedError(f"goal test supports and/or/not of atoms, not {formula}")


@dataclass
class BelievedState:
    facts: set[Atom]
    objects: dict[str, tuple[str, ...]]  # name -> type

    @classmethod
    def from_problem(cls, problem: Problem) -> BelievedState:
        return cls(
            {Atom(a.predicate, a.args) for a in problem.init},
            {o.name: o.type for o in problem.objects},
        )

    def apply(self, effect, env: dict[str, str], only: tuple[str, ...] | None = None) -> None:
        """Apply the effect with parameters bound by ``env`` (restricted to the predicates in
        ``only`` when given: what still happened after a failed step)."""
        for positive, atom in literals(effect):
            if only is not None and atom.predicate not in only:
                continue
            ground = Atom(atom.predicate, tuple(env.get(a, a) for a in atom.args))
            if positive:
                self.facts.add(ground)
            else:
                self.facts.discard(ground)

    def holder_of(self, predicate: str, first: str) -> str | None:
        """The second argument of the fact (predicate first ?x) in the state, if any."""
        return next(
            (f.args[1] for f in self.facts if f.predicate == predicate and f.args[0] == first),
            None,
        )

    def to_problem(self, original: Problem, belief: Belief, continuous: set[str]) -> Problem:
        """The problem to replan from: this state as init, the belief as beliefs."""
        used = {a for f in self.facts for a in f.args}
        objects = tuple(
            TypedName(name, typ)
            for name, typ in self.objects.items()
            if not (set(typ) & continuous) or name in used
        )
        entries = [c.as_entry() for c in belief.categoricals]
        beliefs = [e for e in entries if e is not None]
        beliefs += [
            belief.continuous[o.name].as_entry(o.name) for o in objects if set(o.type) & continuous
        ]
        beliefs += list(original.execution_noise().values())
        beliefs += [p for p in (original.perception(),) if p is not None]
        init = tuple(sorted(self.facts, key=str))
        return dataclasses.replace(original, objects=objects, init=init, belief=tuple(beliefs))

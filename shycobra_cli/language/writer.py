"""Print ``Domain`` and ``Problem`` dataclasses back as PDDL text (used for the FD projection)."""

from __future__ import annotations

from .syntax import (
    And,
    Arithmetic,
    Atom,
    Comparison,
    Domain,
    Exists,
    Forall,
    FunctionTerm,
    Imply,
    Not,
    Number,
    NumericEffect,
    OneOf,
    Or,
    Problem,
    TypedName,
    When,
)


def typed_list(names: tuple[TypedName, ...]) -> str:
    """``a b - t c - (either u v)``, grouping consecutive names of the same type."""
    if all(n.type == ("object",) for n in names):
        return " ".join(n.name for n in names)
    out: list[str] = []
    for i, n in enumerate(names):
        out.append(n.name)
        if i + 1 == len(names) or names[i + 1].type != n.type:
            out.append("- " + (n.type[0] if len(n.type) == 1 else f"(either {' '.join(n.type)})"))
    return " ".join(out)


def numeric(expr) -> str:
    if isinstance(expr, Number):
        return expr.text
    if isinstance(expr, FunctionTerm):
        return "(" + " ".join((expr.name, *expr.args)) + ")"
    if isinstance(expr, Arithmetic):
        return "(" + " ".join((expr.op, *(numeric(o) for o in expr.operands))) + ")"
    return str(expr)


def formula(f) -> str:
    if isinstance(f, Atom):
        return str(f)
    if isinstance(f, Not):
        return f"(not {formula(f.operand)})"
    if isinstance(f, And):
        return "(and " + " ".join(formula(p) for p in f.parts) + ")" if f.parts else "(and)"
    if isinstance(f, Or):
        return "(or " + " ".join(formula(p) for p in f.parts) + ")"
    if isinstance(f, Imply):
        return f"(imply {formula(f.antecedent)} {formula(f.consequent)})"
    if isinstance(f, (Exists, Forall)):
        word = "exists" if isinstance(f, Exists) else "forall"
        return f"({word} ({typed_list(f.variables)}) {formula(f.body)})"
    if isinstance(f, Comparison):
        return f"({f.op} {numeric(f.left)} {numeric(f.right)})"
    if isinstance(f, When):
        return f"(when {formula(f.condition)} {formula(f.effect)})"
    if isinstance(f, OneOf):
        return "(oneof " + " ".join(formula(o) for o in f.options) + ")"
    if isinstance(f, NumericEffect):
        return f"({f.op} {numeric(f.target)} {numeric(f.value)})"
    raise TypeError(f"cannot print {f!r}")


def write_domain(domain: Domain) -> str:
    lines = [f"(define (domain {domain.name})"]
    if domain.requirements:
        lines.append("  (:requirements " + " ".join(domain.requirements) + ")")
    if domain.types:
        lines.append(f"  (:types {typed_list(domain.types)})")
    if domain.constants:
        lines.append(f"  (:constants {typed_list(domain.constants)})")
    if domain.predicates:
        lines.append("  (:predicates")
        for p in domain.predicates:
            lines.append(f"    ({p.name} {typed_list(p.parameters)})".replace(" )", ")"))
        lines.append("  )")
    if domain.functions:
        lines.append("  (:functions")
        for f in domain.functions:
            head = f"({f.name} {typed_list(f.parameters)})".replace(" )", ")")
            lines.append(f"    {head} - {f.type}")
        lines.append("  )")
    for d in domain.derived:
        head = f"({d.head.name} {typed_list(d.head.parameters)})".replace(" )", ")")
        lines.append(f"  (:derived {head} {formula(d.body)})")
    for a in domain.actions:
        lines.append(f"  (:action {a.name}")
        lines.append(f"    :parameters ({typed_list(a.parameters)})")
        lines.append(f"    :precondition {formula(a.precondition)}")
        lines.append(f"    :effect {formula(a.effect)})")
    lines.append(")")
    return "\n".join(lines) + "\n"


def write_problem(problem: Problem) -> str:
    lines = [f"(define (problem {problem.name})", f"  (:domain {problem.domain_name})"]
    if problem.requirements:
        lines.append("  (:requirements " + " ".join(problem.requirements) + ")")
    if problem.objects:
        lines.append(f"  (:objects {typed_list(problem.objects)})")
    lines.append("  (:init")
    lines.extend(f"    {a}" for a in problem.init)
    lines.extend(f"    {formula(c)}" for c in problem.init_numeric)
    lines.append("  )")
    lines.append(f"  (:goal {formula(problem.goal)})")
    if problem.metric:
        lines.append(f"  (:metric {problem.metric[0]} {numeric(problem.metric[1])})")
    lines.append(")")
    return "\n".join(lines) + "\n"

"""Tree → syntax for domains: requirements, types, predicates, functions, actions, derived."""

from __future__ import annotations

from lark import v_args

from ...errors import PDDLSyntaxError
from ..syntax import (
    Action,
    And,
    Atom,
    ConditionalConstraint,
    ConstraintAtom,
    ContinuousType,
    DerivedPredicate,
    Domain,
    Forall,
    FunctionSchema,
    Imply,
    PredicateSchema,
)
from .base import Part, TypeMarker
from .formulas import FormulaBuilder

DOMAIN_SECTIONS = (
    "requirements",
    "types",
    "continuous_types",
    "constants",
    "predicates",
    "functions",
)


@v_args(meta=True)
class DomainBuilder(FormulaBuilder):
    def requirements(self, meta, children):
        return Part("requirements", tuple(str(c).lower() for c in children), self._loc(meta))

    def types(self, meta, children):
        return Part("types", children[0], self._loc(meta))

    def continuous_type(self, meta, children):
        name, dim = children
        if not float(dim).is_integer() or float(dim) < 1:
            raise PDDLSyntaxError(
                f"continuous type '{name}' needs a positive whole dimension, not {dim}",
                self._tok_loc(dim),
            )
        return ContinuousType(name, int(float(dim)), name.loc)

    def continuous_types(self, meta, children):
        return Part("continuous_types", tuple(children), self._loc(meta))

    def constants(self, meta, children):
        return Part("constants", children[0], self._loc(meta))

    def predicate_skeleton(self, meta, children):
        return PredicateSchema(children[0], children[1], children[0].loc)

    def predicates(self, meta, children):
        return Part("predicates", tuple(children), self._loc(meta))

    def function_skeleton(self, meta, children):
        return FunctionSchema(children[0], children[1], "number", children[0].loc)

    def functions(self, meta, children):
        out: list[FunctionSchema] = []
        pending: list[FunctionSchema] = []
        for child in children:
            if isinstance(child, TypeMarker):
                out.extend(
                    FunctionSchema(f.name, f.parameters, child.types[0], f.loc) for f in pending
                )
                pending = []
            else:
                pending.append(child)
        out.extend(pending)
        return Part("functions", tuple(out), self._loc(meta))

    def trajectory_constraints(self, meta, children):
        raise PDDLSyntaxError(
            "PDDL3 state-trajectory :constraints are not supported "
            "(shycobra's :constraints belong inside an :action)",
            self._loc(meta),
        )

    # ------------------------------------------------------------ actions
    def parameters(self, meta, children):
        return Part("parameters", children[0] if children else (), self._loc(meta))

    def precondition(self, meta, children):
        return Part("precondition", children[0], self._loc(meta))

    def effect_part(self, meta, children):
        return Part("effect", children[0], self._loc(meta))

    def action_constraints(self, meta, children):
        formula = children[0]
        parts = formula.parts if isinstance(formula, And) else (formula,)
        atoms = []
        for part in parts:
            if isinstance(part, Atom) and part.predicate != "=":
                atoms.append(ConstraintAtom(part.predicate, part.args, part.loc))
            elif (
                isinstance(part, Forall)
                and isinstance(part.body, Imply)
                and isinstance(part.body.antecedent, Atom)
                and isinstance(part.body.consequent, Atom)
            ):
                c = part.body.consequent
                atoms.append(
                    ConditionalConstraint(
                        part.variables,
                        part.body.antecedent,
                        ConstraintAtom(c.predicate, c.args, c.loc),
                        c.loc,
                    )
                )
            else:
                raise PDDLSyntaxError(
                    ":constraints must be a conjunction of constraint atoms like (Kin ?q ?p ?g) "
                    "or (forall (…) (imply (fact …) (Constraint …)))",
                    self._loc(meta),
                )
        return Part("constraints", tuple(atoms), self._loc(meta))

    def action(self, meta, children):
        name, *parts = children
        seen: dict[str, Part] = {}
        for part in parts:
            if part.kind in seen:
                raise PDDLSyntaxError(f"action '{name}' has :{part.kind} twice", part.loc)
            seen[part.kind] = part

        def get(kind, default):
            return seen[kind].value if kind in seen else default

        return Action(
            name,
            get("parameters", ()),
            get("precondition", And(())),
            get("effect", And(())),
            get("constraints", ()),
            name.loc,
        )

    def derived(self, meta, children):
        return DerivedPredicate(children[0], children[1], self._loc(meta))

    def domain(self, meta, children):
        name, *items = children
        fields: dict[str, list] = {k: [] for k in DOMAIN_SECTIONS}
        actions, derived = [], []
        for item in items:
            if isinstance(item, Action):
                actions.append(item)
            elif isinstance(item, DerivedPredicate):
                derived.append(item)
            else:
                fields[item.kind].extend(item.value)
        return Domain(
            name=name,
            actions=tuple(actions),
            derived=tuple(derived),
            file=self.file,
            **{k: tuple(v) for k, v in fields.items()},
        )

"""Read PDDL (plus the shycobra extension) into the dataclasses of ``syntax``.

The Lark grammar is ``pddl.lark`` beside this file (LALR, one pass). The transformer below only
builds dataclasses and reports what is structurally wrong; cross-references (declared types,
predicate arities, parameters named in constraints) are checked by ``checker``.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import lark
from lark import Token, Transformer, v_args

from ..errors import InputError, PDDLSyntaxError
from .syntax import (
    Action,
    And,
    Arithmetic,
    Atom,
    Categorical,
    Comparison,
    ConditionalConstraint,
    ConstraintAtom,
    ContinuousType,
    DerivedPredicate,
    Domain,
    ExecutionNoise,
    Exists,
    Forall,
    FunctionSchema,
    FunctionTerm,
    Gaussian,
    Imply,
    Known,
    Location,
    Not,
    Number,
    NumericEffect,
    OneOf,
    Or,
    PredicateSchema,
    Problem,
    TypedName,
    Uniform,
    WeightedSamples,
    When,
    WorldSpec,
)

GRAMMAR_FILE = Path(__file__).with_name("pddl.lark")

_FRIENDLY_TERMINALS = {
    "NAME": "a name",
    "VARIABLE": "a ?variable",
    "NUMBER": "a number",
    "KEYWORD": "a :keyword",
    "COMPARATOR": "a comparison (= < > <= >=)",
    "ARITH": "an arithmetic operator",
    "$END": "end of file",
}


@cache
def _parser() -> lark.Lark:
    return lark.Lark(
        GRAMMAR_FILE.read_text(), parser="lalr", propagate_positions=True, maybe_placeholders=False
    )


class _Sym(str):
    """A name or variable that remembers where it was written."""

    loc: Location


class _TypeMarker:
    def __init__(self, types: tuple[str, ...], loc: Location):
        self.types = types
        self.loc = loc


class _Part:
    """A keyword-introduced part of an action (``:parameters`` …) or a section of a file."""

    def __init__(self, kind: str, value, loc: Location):
        self.kind = kind
        self.value = value
        self.loc = loc


def _floats(value, what: str, loc: Location) -> tuple[float, ...]:
    if isinstance(value, float):
        return (value,)
    if isinstance(value, list) and all(isinstance(v, float) for v in value):
        return tuple(value)
    raise PDDLSyntaxError(f"{what} must be a number or a list of numbers", loc)


def keyword_args(args: list, entry: str, loc: Location) -> dict[str, object]:
    """``[':mean', v, ':std', w]`` → ``{'mean': v, 'std': w}`` for the s-expression entry
    ``entry`` (belief entries, world descriptions); syntax errors at ``loc``."""
    out: dict[str, object] = {}
    it = iter(args)
    for key in it:
        if not (isinstance(key, str) and key.startswith(":")):
            raise PDDLSyntaxError(f"in ({entry} …): expected a :keyword, found {key!r}", loc)
        try:
            out[key[1:]] = next(it)
        except StopIteration:
            raise PDDLSyntaxError(f"in ({entry} …): {key} has no value", loc) from None
    return out


BELIEF_KINDS = ("gaussian", "uniform", "samples", "known", "categorical", "noise")


@v_args(meta=True)
class _Builder(Transformer):
    def __init__(self, file: str):
        super().__init__()
        self.file = file

    def _loc(self, meta) -> Location:
        return Location(self.file, getattr(meta, "line", 0), getattr(meta, "column", 0))

    def _tok_loc(self, tok: Token) -> Location:
        return Location(self.file, tok.line or 0, tok.column or 0)

    def _sym(self, tok: Token) -> _Sym:
        s = _Sym(str(tok).lower())
        s.loc = self._tok_loc(tok)
        return s

    # ------------------------------------------------------------ names and typed lists
    def name(self, meta, children):
        return self._sym(children[0])

    def type_spec(self, meta, children):
        return tuple(children)

    def typed_marker(self, meta, children):
        return _TypeMarker(children[1], self._loc(meta))

    def _group(self, children, what: str) -> tuple[TypedName, ...]:
        out: list[TypedName] = []
        pending: list[_Sym] = []
        for child in children:
            if isinstance(child, _TypeMarker):
                if not pending:
                    raise PDDLSyntaxError(f"'- {' '.join(child.types)}' types no {what}", child.loc)
                out.extend(TypedName(p, child.types, p.loc) for p in pending)
                pending = []
            else:
                pending.append(child if isinstance(child, _Sym) else self._sym(child))
        out.extend(TypedName(p, ("object",), p.loc) for p in pending)
        return tuple(out)

    def typed_names(self, meta, children):
        return self._group(children, "name")

    def typed_variables(self, meta, children):
        return self._group(children, "variable")

    # ------------------------------------------------------------ terms and numbers
    def f_number(self, meta, children):
        return Number(float(children[0]), str(children[0]))

    def f_term(self, meta, children):
        tok = children[0]
        return tok if isinstance(tok, _Sym) else self._sym(tok)

    def f_head(self, meta, children):
        name, *args = children
        return FunctionTerm(name, tuple(self._term(a) for a in args), self._loc(meta))

    def f_arith(self, meta, children):
        op, *operands = children
        return Arithmetic(str(op), tuple(operands))

    def _term(self, tok) -> str:
        return tok if isinstance(tok, _Sym) else self._sym(tok)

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

    # ------------------------------------------------------------ domain sections
    def requirements(self, meta, children):
        return _Part("requirements", tuple(str(c).lower() for c in children), self._loc(meta))

    def types(self, meta, children):
        return _Part("types", children[0], self._loc(meta))

    def continuous_type(self, meta, children):
        name, dim = children
        if not float(dim).is_integer() or float(dim) < 1:
            raise PDDLSyntaxError(
                f"continuous type '{name}' needs a positive whole dimension, not {dim}",
                self._tok_loc(dim),
            )
        return ContinuousType(name, int(float(dim)), name.loc)

    def continuous_types(self, meta, children):
        return _Part("continuous_types", tuple(children), self._loc(meta))

    def constants(self, meta, children):
        return _Part("constants", children[0], self._loc(meta))

    def predicate_skeleton(self, meta, children):
        return PredicateSchema(children[0], children[1], children[0].loc)

    def predicates(self, meta, children):
        return _Part("predicates", tuple(children), self._loc(meta))

    def function_skeleton(self, meta, children):
        return FunctionSchema(children[0], children[1], "number", children[0].loc)

    def functions(self, meta, children):
        out: list[FunctionSchema] = []
        pending: list[FunctionSchema] = []
        for child in children:
            if isinstance(child, _TypeMarker):
                out.extend(
                    FunctionSchema(f.name, f.parameters, child.types[0], f.loc) for f in pending
                )
                pending = []
            else:
                pending.append(child)
        out.extend(pending)
        return _Part("functions", tuple(out), self._loc(meta))

    def trajectory_constraints(self, meta, children):
        raise PDDLSyntaxError(
            "PDDL3 state-trajectory :constraints are not supported "
            "(shycobra's :constraints belong inside an :action)",
            self._loc(meta),
        )

    def parameters(self, meta, children):
        return _Part("parameters", children[0] if children else (), self._loc(meta))

    def precondition(self, meta, children):
        return _Part("precondition", children[0], self._loc(meta))

    def effect_part(self, meta, children):
        return _Part("effect", children[0], self._loc(meta))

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
        return _Part("constraints", tuple(atoms), self._loc(meta))

    def action(self, meta, children):
        name, *parts = children
        seen: dict[str, _Part] = {}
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
        fields: dict[str, list] = {
            k: []
            for k in (
                "requirements",
                "types",
                "continuous_types",
                "constants",
                "predicates",
                "functions",
            )
        }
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

    # ------------------------------------------------------------ problem sections
    def objects(self, meta, children):
        return _Part("objects", children[0], self._loc(meta))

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
        return _Part("init", tuple(c for c in children if c is not None), self._loc(meta))

    def goal(self, meta, children):
        return _Part("goal", children[0], self._loc(meta))

    def optimization(self, meta, children):
        return str(children[0]).lower()

    def metric(self, meta, children):
        return _Part("metric", (children[0], children[1]), self._loc(meta))

    def _value(self, child):
        if isinstance(child, Token) and child.type == "NUMBER":
            return float(child)
        if isinstance(child, Token):
            return self._sym(child)
        return child

    def sexp_list(self, meta, children):
        return [self._value(c) for c in children]

    def belief_entry(self, meta, children):
        kind, *args = children
        args = [self._value(a) for a in args]
        loc = kind.loc
        if kind == "categorical":
            return self._categorical(args, loc)
        if kind not in BELIEF_KINDS:
            raise PDDLSyntaxError(f"unknown belief '{kind}'; known: {', '.join(BELIEF_KINDS)}", loc)
        if not args or not isinstance(args[0], str) or args[0].startswith(":"):
            what = "continuous type" if kind == "noise" else "continuous object"
            raise PDDLSyntaxError(f"({kind} …) must name the {what} first", loc)
        target, kw = args[0], keyword_args(args[1:], kind, loc)
        required = {
            "gaussian": ("mean", "std"),
            "uniform": ("low", "high"),
            "samples": ("values",),
            "known": ("value",),
            "noise": ("std",),
        }[kind]
        allowed = set(required) | ({"weights"} if kind == "samples" else set())
        for key in kw:
            if key not in allowed:
                raise PDDLSyntaxError(f"({kind} …) takes no :{key}", loc)
        for key in required:
            if key not in kw:
                raise PDDLSyntaxError(f"({kind} {target} …) needs :{key}", loc)
        if kind == "gaussian":
            return Gaussian(
                target, _floats(kw["mean"], ":mean", loc), _floats(kw["std"], ":std", loc), loc
            )
        if kind == "uniform":
            return Uniform(
                target, _floats(kw["low"], ":low", loc), _floats(kw["high"], ":high", loc), loc
            )
        if kind == "noise":
            return ExecutionNoise(target, _floats(kw["std"], ":std", loc), loc)
        if kind == "known":
            return Known(target, _floats(kw["value"], ":value", loc), loc)
        values = kw["values"]
        if not isinstance(values, list) or not values:
            raise PDDLSyntaxError(":values must be a list of samples", loc)
        rows = tuple(_floats(v, "each sample", loc) for v in values)
        weights = _floats(kw["weights"], ":weights", loc) if "weights" in kw else (1.0,) * len(rows)
        return WeightedSamples(target, rows, weights, loc)

    def _categorical(self, args, loc) -> Categorical:
        facts, probs = [], []
        it = iter(args)
        for fact in it:
            prob = next(it, None)
            if not isinstance(fact, list) or not fact or not all(isinstance(x, str) for x in fact):
                raise PDDLSyntaxError(
                    "(categorical …) lists ground facts, each followed by its probability", loc
                )
            if not isinstance(prob, float):
                raise PDDLSyntaxError(
                    f"fact ({' '.join(fact)}) in (categorical …) has no probability", loc
                )
            facts.append(Atom(fact[0], tuple(fact[1:]), getattr(fact[0], "loc", loc)))
            probs.append(prob)
        if len(facts) < 2:
            raise PDDLSyntaxError("(categorical …) needs at least two alternatives", loc)
        return Categorical(tuple(facts), tuple(probs), loc)

    def belief(self, meta, children):
        return _Part("belief", tuple(children), self._loc(meta))

    def world(self, meta, children):
        name, *entries = children
        return _Part(
            "world",
            WorldSpec(name, tuple(self._value(e) for e in entries), name.loc),
            self._loc(meta),
        )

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

    def start(self, meta, children):
        return children[0]


def _describe_expected(expected: set[str]) -> str:
    terminals = {t.name: t for t in _parser().terminals}
    shown = []
    for name in sorted(expected):
        if name in _FRIENDLY_TERMINALS:
            shown.append(_FRIENDLY_TERMINALS[name])
        elif name in terminals and terminals[name].pattern.type == "str":
            shown.append(repr(terminals[name].pattern.value))
        else:
            shown.append(name.lower())
    return ", ".join(dict.fromkeys(shown))


def parse(text: str, file: str = "<string>") -> Domain | Problem:
    """Parse PDDL text into a ``Domain`` or ``Problem``; raise ``PDDLSyntaxError`` on bad input."""
    try:
        tree = _parser().parse(text)
    except lark.exceptions.UnexpectedToken as err:
        tok = err.token
        found = "end of file" if tok.type == "$END" else repr(str(tok))
        msg = f"syntax error: unexpected {found}; expected {_describe_expected(err.expected)}"
        line = err.line if err.line and err.line > 0 else text.count("\n") + 1
        raise PDDLSyntaxError(msg, Location(file, line, max(err.column, 1))) from None
    except lark.exceptions.UnexpectedCharacters as err:
        raise PDDLSyntaxError(
            f"syntax error: unexpected character {err.char!r}", Location(file, err.line, err.column)
        ) from None
    except lark.exceptions.UnexpectedEOF:
        raise PDDLSyntaxError(
            "syntax error: unexpected end of file (unbalanced parentheses?)",
            Location(file, text.count("\n") + 1, 1),
        ) from None
    try:
        return _Builder(file).transform(tree)
    except lark.exceptions.VisitError as err:
        if isinstance(err.orig_exc, InputError):
            raise err.orig_exc from None
        raise


def read_text(path: str | Path) -> str:
    p = Path(path)
    if not p.exists():
        raise InputError(f"no such file: {p}")
    if not p.is_file():
        raise InputError(f"not a file: {p}")
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"{p}: not UTF-8 text ({err.reason} at byte {err.start})") from None


def read(path: str | Path) -> Domain | Problem:
    return parse(read_text(path), str(path))


def read_domain(path: str | Path) -> Domain:
    result = read(path)
    if not isinstance(result, Domain):
        raise InputError(f"{path}: expected a domain, found problem '{result.name}'")
    return result


def read_problem(path: str | Path) -> Problem:
    result = read(path)
    if not isinstance(result, Problem):
        raise InputError(f"{path}: expected a problem, found domain '{result.name}'")
    return result

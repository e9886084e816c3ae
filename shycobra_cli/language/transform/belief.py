"""Tree → syntax for a problem's ``:belief`` entries and its ``:world`` section.

Both are s-expressions; every value is read as a ``Name``, ``Real`` or ``SList`` that knows
where it was written (``syntax.location_of``), so that a check of a value — here, in the
checker, or in a world plugin — can report it at its place.
"""

from __future__ import annotations

from collections.abc import Iterable

from lark import Token, v_args

from ...errors import PDDLSyntaxError
from ..syntax import (
    Atom,
    Categorical,
    ExecutionNoise,
    Gaussian,
    Known,
    Location,
    Perception,
    Real,
    SList,
    Uniform,
    Vector,
    WeightedSamples,
    WorldSpec,
    location_of,
)
from .base import Part, TreeBuilder

BELIEF_KINDS = (
    "gaussian",
    "uniform",
    "samples",
    "known",
    "categorical",
    "noise",
    "perception",
)
# keywords each belief needs, and the optional ones it also takes
_REQUIRED = {
    "gaussian": ("mean", "std"),
    "uniform": ("low", "high"),
    "samples": ("values",),
    "known": ("value",),
    "noise": ("std",),
    "perception": ("std",),
}
_OPTIONAL = {"samples": ("weights",), "perception": ("ray-ratio", "camera")}


def keyword_args(
    args: list,
    entry: str,
    loc: Location,
    allowed: Iterable[str] | None = None,
    required: Iterable[str] = (),
) -> dict[str, object]:
    """``[':mean', v, ':std', w]`` → ``{'mean': v, 'std': w}`` for the s-expression entry
    ``entry`` (belief entries, world descriptions). A keyword not in ``allowed`` (when given),
    given twice or without a value is an error at the keyword; a ``required`` one missing is
    an error at ``loc`` (the entry)."""
    known = None if allowed is None else tuple(allowed) + tuple(k for k in required)
    out: dict[str, object] = {}
    it = iter(args)
    for key in it:
        at = location_of(key, loc)
        if not (isinstance(key, str) and key.startswith(":")):
            raise PDDLSyntaxError(f"in ({entry} …): expected a :keyword, found {key!r}", at)
        name = key[1:]
        if known is not None and name not in known:
            takes = " ".join(f":{k}" for k in dict.fromkeys(known)) or "no keywords"
            raise PDDLSyntaxError(f"({entry} …) takes no {key} (it takes {takes})", at)
        if name in out:
            raise PDDLSyntaxError(f"in ({entry} …): {key} is given twice", at)
        try:
            out[name] = next(it)
        except StopIteration:
            raise PDDLSyntaxError(f"in ({entry} …): {key} has no value", at) from None
    for name in required:
        if name not in out:
            raise PDDLSyntaxError(f"({entry} …) needs :{name}", loc)
    return out


def floats(value, what: str, loc: Location) -> Vector:
    """A number or a list of numbers as a ``Vector`` that remembers where it was written."""
    at = location_of(value, loc)
    if isinstance(value, float):
        return Vector((value,), at)
    if isinstance(value, list) and all(isinstance(v, float) for v in value):
        return Vector(value, at)
    raise PDDLSyntaxError(f"{what} must be a number or a list of numbers", at)


@v_args(meta=True)
class BeliefBuilder(TreeBuilder):
    def _value(self, child):
        if isinstance(child, Token) and child.type == "NUMBER":
            return Real(float(child), self._tok_loc(child))
        if isinstance(child, Token):
            return self._sym(child)
        return child

    def sexp_list(self, meta, children):
        return SList((self._value(c) for c in children), self._loc(meta))

    def belief_entry(self, meta, children):
        kind, *args = children
        args = [self._value(a) for a in args]
        loc = kind.loc
        if kind == "categorical":
            return self._categorical(args, loc)
        if kind not in BELIEF_KINDS:
            raise PDDLSyntaxError(f"unknown belief '{kind}'; known: {', '.join(BELIEF_KINDS)}", loc)
        if not args or not isinstance(args[0], str) or args[0].startswith(":"):
            what = "continuous type" if kind in ("noise", "perception") else "continuous object"
            raise PDDLSyntaxError(f"({kind} …) must name the {what} first", loc)
        target = args[0]
        kw = keyword_args(
            args[1:], f"{kind} {target}", loc, _OPTIONAL.get(kind, ()), _REQUIRED[kind]
        )
        if kind == "gaussian":
            return Gaussian(
                target, floats(kw["mean"], ":mean", loc), floats(kw["std"], ":std", loc), loc
            )
        if kind == "uniform":
            return Uniform(
                target, floats(kw["low"], ":low", loc), floats(kw["high"], ":high", loc), loc
            )
        if kind == "noise":
            return ExecutionNoise(target, floats(kw["std"], ":std", loc), loc)
        if kind == "perception":
            return self._perception(target, kw, loc)
        if kind == "known":
            return Known(target, floats(kw["value"], ":value", loc), loc)
        values = kw["values"]
        if not isinstance(values, list) or not values:
            raise PDDLSyntaxError(":values must be a list of samples", location_of(values, loc))
        rows = Vector((floats(v, "each sample", loc) for v in values), location_of(values, loc))
        weights = (
            floats(kw["weights"], ":weights", loc)
            if "weights" in kw
            else Vector((1.0,) * len(rows), loc)
        )
        return WeightedSamples(target, rows, weights, loc)

    def _perception(self, target: str, kw: dict, loc) -> Perception:
        def number(key: str, value) -> float:
            if not isinstance(value, float):
                raise PDDLSyntaxError(f":{key} must be one number", location_of(value, loc))
            return value

        camera = None
        if "camera" in kw:
            camera = floats(kw["camera"], ":camera", loc)
        ratio = number("ray-ratio", kw["ray-ratio"]) if "ray-ratio" in kw else 1.0
        return Perception(target, number("std", kw["std"]), ratio, camera, loc)

    def _categorical(self, args, loc) -> Categorical:
        facts, probs = [], []
        it = iter(args)
        for fact in it:
            prob = next(it, None)
            at = location_of(fact, loc)
            if not isinstance(fact, list) or not fact or not all(isinstance(x, str) for x in fact):
                raise PDDLSyntaxError(
                    "(categorical …) lists ground facts, each followed by its probability", at
                )
            if not isinstance(prob, float):
                raise PDDLSyntaxError(
                    f"fact ({' '.join(fact)}) in (categorical …) has no probability", at
                )
            facts.append(Atom(fact[0], tuple(fact[1:]), location_of(fact[0], loc)))
            probs.append(prob)
        if len(facts) < 2:
            raise PDDLSyntaxError("(categorical …) needs at least two alternatives", loc)
        return Categorical(tuple(facts), Vector(probs, loc), loc)

    def belief(self, meta, children):
        return Part("belief", tuple(children), self._loc(meta))

    def world(self, meta, children):
        name, *entries = children
        return Part(
            "world",
            WorldSpec(name, tuple(self._value(e) for e in entries), name.loc),
            self._loc(meta),
        )

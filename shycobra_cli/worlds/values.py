"""Reading a ``(:world …)`` section's values, refusing those no world can use at their place.

The reader gives every name, number and list of a world section its ``Location``
(``shycobra_cli.language.syntax.location_of``); a world plugin reports a value it cannot use by
raising ``InputError(message, location_of(value, spec.loc))`` — the CLI prints it as one line,
``file:line:column: message``, exit 2. The helpers here do that for what worlds share: the
shape of a vector, positive sizes, boxes whose corners are in order, points inside bounds,
names given once, and the beliefs of continuous objects inside the world's bounds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..language.reader import keyword_args
from ..language.syntax import (
    Gaussian,
    Known,
    Location,
    Problem,
    SExpr,
    Uniform,
    WeightedSamples,
    WorldSpec,
    location_of,
)


@dataclass(frozen=True)
class Entry:
    """One ``(kind NAME? :key value …)`` entry of a world section."""

    kind: str
    name: str | None
    values: dict[str, SExpr]
    loc: Location

    @property
    def label(self) -> str:
        """``(disc d1 …)``, ``(arm …)``: the entry as messages name it."""
        return f"({self.kind}{' ' + self.name if self.name else ''} …)"

    def at(self, key: str) -> Location:
        """Where the value of ``:key`` was written (the entry's place if it was not)."""
        return location_of(self.values.get(key), self.loc)


@dataclass
class SpecReader:
    """Reads the entries of one world section for the world called ``world``."""

    world: str
    spec: WorldSpec
    names: dict[str, Location] = field(default_factory=dict)  # entry names seen, where

    def error(self, message: str, at: object = None) -> InputError:
        """An ``InputError`` ``"<world> world: message"`` at ``at``'s place (a value the
        reader made, or a ``Location``; the section's own place otherwise)."""
        loc = at if isinstance(at, Location) else location_of(at, self.spec.loc)
        return InputError(f"{self.world} world: {message}", loc)

    def entry(
        self,
        raw: SExpr,
        kinds: dict[str, tuple[bool, Sequence[str], Sequence[str]]],
    ) -> Entry:
        """Read ``raw`` as one of ``kinds``: kind → (named, required keys, optional keys).
        A named entry's name may appear once in the section."""
        if not isinstance(raw, list) or not raw or not isinstance(raw[0], str):
            raise self.error(f"cannot read entry {raw!r}; expected (KIND …)", raw)
        kind, rest = raw[0], raw[1:]
        loc = location_of(raw, self.spec.loc)
        if kind not in kinds:
            raise self.error(f"unknown entry '{kind}' ({', '.join(kinds)})", kind)
        named, required, optional = kinds[kind]
        name = None
        if named:
            if not rest or not isinstance(rest[0], str) or rest[0].startswith(":"):
                raise self.error(f"({kind} NAME …) needs a name", raw)
            name, rest = rest[0], rest[1:]
            self.once(name, f"'{name}'")
        try:
            values = keyword_args(
                rest, kind if name is None else f"{kind} {name}", loc, optional, required
            )
        except InputError as err:
            raise self.error(err.message, err.loc) from None
        return Entry(kind, name, values, loc)

    def once(self, name: str, what: str, key: str | None = None) -> None:
        """Refuse a second entry for ``name`` (at the second), naming where the first was;
        ``key``: what is counted, if not the name (``"(table)"`` for an unnamed entry)."""
        loc = location_of(name, self.spec.loc)
        key = name if key is None else key
        if key in self.names:
            first = self.names[key]
            raise self.error(f"{what} is described twice (first at line {first.line})", loc)
        self.names[key] = loc

    def vector(self, entry: Entry, key: str, shape: int | tuple[int, ...], default=None):
        """``:key`` of ``entry`` as a float array of ``shape`` (``default`` if absent)."""
        if key not in entry.values:
            if default is None:
                raise self.error(f"{entry.label} needs :{key}", entry.loc)
            return np.asarray(default, dtype=float)
        return self.array(entry.values[key], shape, f"{entry.label} :{key}", entry.at(key))

    def array(self, value: SExpr, shape: int | tuple[int, ...], what: str, loc: Location):
        want = (shape,) if isinstance(shape, int) else shape
        try:
            arr = np.asarray(value if isinstance(value, list) else [value], dtype=float)
        except (TypeError, ValueError):
            raise self.error(f"{what} must be numbers, not {value!r}", loc) from None
        if arr.shape != want:
            raise self.error(f"{what} must have shape {want}, got {arr.shape}", loc)
        if not np.all(np.isfinite(arr)):
            raise self.error(f"{what} must be finite", loc)
        return arr

    def positive(self, entry: Entry, key: str, arr: np.ndarray) -> np.ndarray:
        """Every number of ``arr`` (``entry``'s ``:key``) must be > 0."""
        for i, v in enumerate(np.ravel(arr)):
            if v <= 0:
                at = _element(entry.values[key], i, entry.at(key))
                raise self.error(f"{entry.label} :{key} must be positive, not {v:g}", at)
        return arr

    def box(self, entry: Entry, dim: int, low: str = "low", high: str = "high"):
        """``:low``/``:high`` corners of a ``dim``-box in order: ``high > low`` on every axis."""
        lo = self.vector(entry, low, dim)
        hi = self.vector(entry, high, dim)
        for axis in range(dim):
            if hi[axis] <= lo[axis]:
                at = _element(entry.values[high], axis, entry.at(high))
                raise self.error(
                    f"{entry.label} :{high} must be above :{low} on axis {axis} "
                    f"({hi[axis]:g} <= {lo[axis]:g})",
                    at,
                )
        return lo, hi

    def inside(self, values, low, high, what: str, bounds: str, at: Location) -> None:
        """The point ``values`` (as read: a located list or ``Vector``) must lie in
        ``[low, high]`` (the world's ``bounds``, named for the user); else an error at the
        first number outside them."""
        point = np.asarray(values, dtype=float).ravel()
        low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
        outside = np.flatnonzero((point < low) | (point > high))
        if outside.size:
            raise self.error(
                f"{what} ({_fmt(point)}) lies outside {bounds} ({_fmt(low)})…({_fmt(high)})",
                _element(values, int(outside[0]), at),
            )


def check_beliefs_inside(
    reader: SpecReader,
    problem: Problem,
    bounds: dict[str, tuple[np.ndarray, np.ndarray, str]],
) -> None:
    """Every belief over an object of a type in ``bounds`` (type → low, high, what they are)
    lies inside them: a known value, a Gaussian's mean, a uniform box, every sample."""
    types = {o.name: o.type for o in problem.objects}
    for belief in problem.continuous_belief().values():
        ctype = next((t for t in types.get(belief.target, ()) if t in bounds), None)
        if ctype is None:
            continue
        low, high, what = bounds[ctype]
        dim = len(low)
        if isinstance(belief, Known):
            points = [(":value", belief.value)]
        elif isinstance(belief, Gaussian):
            points = [(":mean", belief.mean)]
        elif isinstance(belief, Uniform):
            points = [(":low", belief.low), (":high", belief.high)]
        elif isinstance(belief, WeightedSamples):
            points = [("a sample", row) for row in belief.values]
        else:  # pragma: no cover - the reader builds nothing else
            continue
        for key, point in points:
            if len(point) != dim:  # the checker has refused a wrong dimension already
                continue
            reader.inside(
                point,
                low,
                high,
                f"{belief.target}'s {key}",
                what,
                location_of(point, belief.loc),
            )


def _element(value: SExpr, index: int, default: Location) -> Location:
    """Where the ``index``-th number (flattened) of ``value`` was written."""
    flat: list = []

    def walk(v):
        if isinstance(v, (list, tuple)):
            for x in v:
                walk(x)
        else:
            flat.append(v)

    walk(value)
    return location_of(flat[index], location_of(value, default)) if index < len(flat) else default


def _fmt(v: np.ndarray) -> str:
    return " ".join(f"{x:g}" for x in np.ravel(v))

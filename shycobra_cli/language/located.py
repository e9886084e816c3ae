"""Where things were written: the ``Location`` every element the reader makes keeps, and the
names, numbers and lists that carry theirs (``location_of``), so later checks can report
``file:line:column``."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Location:
    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


NOWHERE = Location("<generated>", 0, 0)


# ------------------------------------------------------------------ values that know their place
# The reader gives every name, number and list it reads the ``Location`` it was written at, as
# an attribute of the value itself: a ``Name`` is a ``str``, a ``Real`` a ``float``, an
# ``SList`` a ``list`` and a ``Vector`` a ``tuple``, so code that only wants the value never
# notices. ``location_of`` reads the place back, e.g. for an error at a world entry's value.
class Name(str):
    """A name, ``?variable`` or ``:keyword`` as read (lower-cased), and where it stands."""

    loc: Location

    def __new__(cls, text: str, loc: Location = NOWHERE) -> Name:
        self = super().__new__(cls, text)
        self.loc = loc
        return self


class Real(float):
    """A number as read, and where it stands."""

    loc: Location

    def __new__(cls, value: float, loc: Location = NOWHERE) -> Real:
        self = super().__new__(cls, value)
        self.loc = loc
        return self


class SList(list):
    """A parenthesised s-expression list of a ``:belief`` entry or a ``:world`` section, and
    where its ``(`` stands."""

    loc: Location

    def __init__(self, items=(), loc: Location = NOWHERE):
        super().__init__(items)
        self.loc = loc


class Vector(tuple):
    """The numbers of a belief's ``:mean``, ``:std``, ``:low`` … and where they were written."""

    loc: Location

    def __new__(cls, items=(), loc: Location = NOWHERE) -> Vector:
        self = super().__new__(cls, items)
        self.loc = loc
        return self


def location_of(value: object, default: Location) -> Location:
    """Where ``value`` (a name, number or list the reader made) was written, else ``default``."""
    loc = getattr(value, "loc", None)
    return loc if isinstance(loc, Location) and loc.line > 0 else default

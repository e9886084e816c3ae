"""What every part of the tree → syntax transformation shares: locations, names, typed lists."""

from __future__ import annotations

from dataclasses import dataclass

from lark import Token, Transformer, v_args

from ...errors import PDDLSyntaxError
from ..syntax import Location, Name, TypedName


@dataclass(frozen=True)
class TypeMarker:
    """``- type`` (or ``- (either a b)``) in a typed list: it types the names before it."""

    types: tuple[str, ...]
    loc: Location


@dataclass(frozen=True)
class Part:
    """A keyword-introduced part of an action (``:parameters`` …) or a section of a file."""

    kind: str
    value: object
    loc: Location


@v_args(meta=True)
class TreeBuilder(Transformer):
    """The base of the builders: every value it makes knows the file and place it came from."""

    def __init__(self, file: str):
        super().__init__()
        self.file = file

    def _loc(self, meta) -> Location:
        return Location(self.file, getattr(meta, "line", 0), getattr(meta, "column", 0))

    def _tok_loc(self, tok: Token) -> Location:
        return Location(self.file, tok.line or 0, tok.column or 0)

    def _sym(self, tok: Token) -> Name:
        return Name(str(tok).lower(), self._tok_loc(tok))

    def _term(self, tok) -> Name:
        return tok if isinstance(tok, Name) else self._sym(tok)

    # ------------------------------------------------------------ names and typed lists
    def name(self, meta, children):
        return self._sym(children[0])

    def type_spec(self, meta, children):
        return tuple(children)

    def typed_marker(self, meta, children):
        return TypeMarker(children[1], self._loc(meta))

    def _group(self, children, what: str) -> tuple[TypedName, ...]:
        out: list[TypedName] = []
        pending: list[Name] = []
        for child in children:
            if isinstance(child, TypeMarker):
                if not pending:
                    raise PDDLSyntaxError(f"'- {' '.join(child.types)}' types no {what}", child.loc)
                out.extend(TypedName(p, child.types, p.loc) for p in pending)
                pending = []
            else:
                pending.append(self._term(child))
        out.extend(TypedName(p, ("object",), p.loc) for p in pending)
        return tuple(out)

    def typed_names(self, meta, children):
        return self._group(children, "name")

    def typed_variables(self, meta, children):
        return self._group(children, "variable")

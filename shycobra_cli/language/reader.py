"""Read PDDL (plus the shycobra extension) into the dataclasses of ``syntax``.

The Lark grammar is ``pddl.lark`` beside this file (LALR, one pass); ``transform`` turns its tree
into dataclasses and reports what is structurally wrong; cross-references (declared types,
predicate arities, parameters named in constraints) are checked by ``checker``.

Input is bounded before it is parsed: a file larger than ``MAX_FILE_BYTES``, or parentheses
nested deeper than ``MAX_NESTING`` (every stage after the parser walks formulas recursively),
is a one-line error naming the place.
"""

from __future__ import annotations

import re
from functools import cache
from pathlib import Path

import lark

from ..errors import InputError, PDDLSyntaxError
from .syntax import Domain, Location, Problem
from .transform import BELIEF_KINDS, Builder, keyword_args

__all__ = [
    "BELIEF_KINDS",
    "MAX_FILE_BYTES",
    "MAX_NESTING",
    "check_nesting",
    "check_size",
    "keyword_args",
    "parse",
    "read",
    "read_domain",
    "read_problem",
    "read_text",
]

GRAMMAR_FILE = Path(__file__).with_name("pddl.lark")

# The largest file read (bytes; characters for text given to ``parse``). The biggest IPC
# problems are a few MB.
MAX_FILE_BYTES = 10 * 1024 * 1024
# The deepest nesting of parentheses read. Real domains stay below 20; the checker, the
# projection and the writer recurse once or more per level, and Python's stack holds ~1000.
MAX_NESTING = 128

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


def _location(text: str, offset: int, file: str) -> Location:
    line_start = text.rfind("\n", 0, offset) + 1
    return Location(file, text.count("\n", 0, offset) + 1, offset - line_start + 1)


def check_size(size: int, file: str) -> None:
    """Refuse input of more than ``MAX_FILE_BYTES`` (at ``file:1:1``)."""
    if size > MAX_FILE_BYTES:
        raise InputError(
            f"input of {size / 2**20:.1f} MB is larger than the limit of "
            f"{MAX_FILE_BYTES / 2**20:g} MB",
            Location(file, 1, 1),
        )


_PARENS = re.compile(r"[()]|;[^\n]*")


def check_nesting(text: str, file: str) -> None:
    """Refuse parentheses nested deeper than ``MAX_NESTING``, at the first one too deep.
    (Comments are skipped; unbalanced parentheses are left for the parser to report.)"""
    if text.count("(") <= MAX_NESTING:
        return
    depth = 0
    for m in _PARENS.finditer(text):
        c = m.group()
        if c == "(":
            depth += 1
            if depth > MAX_NESTING:
                raise PDDLSyntaxError(
                    f"parentheses nested deeper than {MAX_NESTING} levels",
                    _location(text, m.start(), file),
                )
        elif c == ")":
            depth -= 1


def parse(text: str, file: str = "<string>") -> Domain | Problem:
    """Parse PDDL text into a ``Domain`` or ``Problem``; raise ``PDDLSyntaxError`` on bad input."""
    check_size(len(text), file)
    check_nesting(text, file)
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
        return Builder(file).transform(tree)
    except lark.exceptions.VisitError as err:
        if isinstance(err.orig_exc, InputError):
            raise err.orig_exc from None
        raise
    except RecursionError:  # a stack already deep when called; MAX_NESTING guards the rest
        raise PDDLSyntaxError("input nested too deeply to read", Location(file, 1, 1)) from None


def read_text(path: str | Path) -> str:
    p = Path(path)
    if not p.exists():
        raise InputError(f"no such file: {p}")
    if not p.is_file():
        raise InputError(f"not a file: {p}")
    check_size(p.stat().st_size, str(path))
    try:
        # utf-8-sig: a byte-order mark at the start (as Windows editors write) is not text;
        # one anywhere else is, and the parser refuses it
        return p.read_text(encoding="utf-8-sig")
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

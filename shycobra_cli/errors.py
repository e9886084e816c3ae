"""The errors shycobra reports to users, each with the CLI exit code it maps to.

Exit codes (documented in the README and ``shycobra --help``):
    0  solved / success
    1  no plan exists: the goal is unsolvable, or the bound parameters violate a constraint
    2  bad input or usage: malformed PDDL, semantic error, unknown constraint, missing file, bad flag
    3  planner failure: time limit, crash of Fast Downward, or no usable planner installed;
       or the time limit (budget) ran out during planning: status ``timeout``, the best
       binding found by then reported
  130  interrupted (Ctrl-C); a bench keeps every finished row
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .language.syntax import Location

EXIT_SOLVED = 0
EXIT_UNSOLVABLE = 1
EXIT_BAD_INPUT = 2
EXIT_PLANNER_FAILURE = 3
EXIT_TIMEOUT = 3  # the deadline cut planning short (status timeout)
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports a process Ctrl-C ended


class ShycobraError(Exception):
    """Base class: a one-line message, optionally prefixed by ``file:line:column``."""

    exit_code = EXIT_PLANNER_FAILURE

    def __init__(self, message: str, loc: Location | None = None):
        super().__init__(message)
        self.message = message
        self.loc = loc

    def __str__(self) -> str:
        return f"{self.loc}: {self.message}" if self.loc else self.message


class InputError(ShycobraError):
    """The user's files or flags are wrong (syntax, semantics, unknown names, missing files)."""

    exit_code = EXIT_BAD_INPUT


class PDDLSyntaxError(InputError):
    pass


class PDDLSemanticError(InputError):
    pass


class UnsolvableError(ShycobraError):
    """The planner proved there is no plan."""

    exit_code = EXIT_UNSOLVABLE


class Interrupted(ShycobraError):
    """Ctrl-C stopped the command (after what it was doing was put in order)."""

    exit_code = EXIT_INTERRUPTED


class PlannerFailure(ShycobraError):
    """The planner could not answer: time limit, memory, crash, not installed."""

    exit_code = EXIT_PLANNER_FAILURE

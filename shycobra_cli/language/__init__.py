"""The language: PDDL extended with continuous parameters, constraints and beliefs."""

from .checker import check_domain, check_problem
from .reader import (
    MAX_FILE_BYTES,
    MAX_NESTING,
    keyword_args,
    parse,
    read,
    read_domain,
    read_problem,
)
from .syntax import Action, ConstraintAtom, Domain, Problem, location_of

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_NESTING",
    "Action",
    "ConstraintAtom",
    "Domain",
    "Problem",
    "check_domain",
    "check_problem",
    "keyword_args",
    "location_of",
    "parse",
    "read",
    "read_domain",
    "read_problem",
]

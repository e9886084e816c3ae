"""The language: PDDL extended with continuous parameters, constraints and beliefs."""

from .checker import check_domain, check_problem
from .reader import parse, read, read_domain, read_problem
from .syntax import Action, ConstraintAtom, Domain, Problem

__all__ = [
    "Action",
    "ConstraintAtom",
    "Domain",
    "Problem",
    "check_domain",
    "check_problem",
    "parse",
    "read",
    "read_domain",
    "read_problem",
]

"""A planning task: a checked extended domain and problem, read from files or text."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .language import check_domain, check_problem, read_domain, read_problem
from .language.syntax import Domain, Problem


@dataclass(frozen=True)
class Task:
    domain: Domain
    problem: Problem

    @property
    def has_continuous(self) -> bool:
        return bool(self.domain.continuous_types)


def load_domain(path: str | Path) -> Domain:
    domain = read_domain(path)
    check_domain(domain)
    return domain


def load_task(domain_path: str | Path, problem_path: str | Path) -> Task:
    """Read and check both files; raise ``InputError`` (exit 2) naming file:line:column."""
    domain = load_domain(domain_path)
    problem = read_problem(problem_path)
    check_problem(problem, domain)
    return Task(domain, problem)

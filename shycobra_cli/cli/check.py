"""``shycobra check DOMAIN [PROBLEM]``: validate and summarise."""

from __future__ import annotations

import click
from rich.console import Console
from rich.table import Table

from ..binding import check_constraints
from ..language.syntax import Categorical, Domain, Problem
from ..task import load_domain, load_task


def _domain_tables(domain: Domain) -> list[Table]:
    head = Table(title=f"domain {domain.name}", show_header=False, title_justify="left")
    head.add_row("file", domain.file)
    head.add_row("requirements", " ".join(domain.requirements) or "-")
    head.add_row(
        "types",
        ", ".join(f"{t.name} - {'/'.join(t.type)}" for t in domain.types) or "-",
    )
    head.add_row(
        "continuous types",
        ", ".join(f"{t.name}[{t.dimension}]" for t in domain.continuous_types) or "-",
    )
    head.add_row("constants", ", ".join(c.name for c in domain.constants) or "-")
    head.add_row(
        "predicates",
        ", ".join(f"{p.name}/{p.arity}" for p in domain.predicates) or "-",
    )
    if domain.functions:
        head.add_row(
            "functions", ", ".join(f"{f.name}/{len(f.parameters)}" for f in domain.functions)
        )
    if domain.derived:
        head.add_row("derived", ", ".join(d.head.name for d in domain.derived))
    actions = Table(title="actions", title_justify="left")
    for col in ("action", "symbolic parameters", "continuous parameters", "constraints"):
        actions.add_column(col)
    for a in domain.actions:
        actions.add_row(
            a.name,
            " ".join(f"{p.name}-{p.type[0]}" for p in domain.symbolic_parameters(a)) or "-",
            " ".join(f"{p.name}-{p.type[0]}" for p in domain.continuous_parameters(a)) or "-",
            " ".join(str(c) for c in a.constraints) or "-",
        )
    return [head, actions]


def _problem_tables(problem: Problem) -> list[Table]:
    head = Table(title=f"problem {problem.name}", show_header=False, title_justify="left")
    head.add_row("file", problem.file)
    head.add_row("objects", str(len(problem.objects)))
    head.add_row("initial facts", str(len(problem.init) + len(problem.init_numeric)))
    head.add_row("world", problem.world.name if problem.world else "-")
    tables = [head]
    if problem.belief:
        belief = Table(title="belief", title_justify="left")
        belief.add_column("over")
        belief.add_column("model")
        for b in problem.belief:
            if isinstance(b, Categorical):
                over = "one of " + ", ".join(str(f) for f in b.facts)
                model = "categorical " + " ".join(f"{p:g}" for p in b.probabilities)
            else:
                over = b.target
                model = type(b).__name__.lower()
            belief.add_row(over, model)
        tables.append(belief)
    return tables


@click.command("check")
@click.argument("domain_file", metavar="DOMAIN", type=click.Path(dir_okay=False))
@click.argument(
    "problem_file", metavar="[PROBLEM]", required=False, type=click.Path(dir_okay=False)
)
def check_command(domain_file: str, problem_file: str | None) -> None:
    """Validate DOMAIN (and PROBLEM against it) and summarise what they declare."""
    console = Console()
    if problem_file:
        task = load_task(domain_file, problem_file)
        if task.has_continuous:
            check_constraints(task.domain, task.problem.world.name if task.problem.world else None)
        tables = _domain_tables(task.domain) + _problem_tables(task.problem)
    else:
        domain = load_domain(domain_file)
        check_constraints(domain, None)
        tables = _domain_tables(domain)
    for t in tables:
        console.print(t)
    console.print("[green]ok[/green]")

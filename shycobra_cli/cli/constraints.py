"""``shycobra constraints``: every registered constraint function."""

from __future__ import annotations

import click
from rich.console import Console
from rich.table import Table

from ..plugins import REGISTRY


@click.command("constraints")
@click.option("--world", help="Only the constraints of this world.")
def constraints_command(world: str | None) -> None:
    """List registered constraint functions with their signatures."""
    table = Table(title="constraint functions", title_justify="left")
    for col in ("world", "signature", "tolerance", "description"):
        table.add_column(col)
    specs = [s for s in REGISTRY.all_constraints() if world is None or s.world == world]
    for s in specs:
        tol = "soft" if s.tolerance == float("inf") else f"{s.tolerance:g}"
        table.add_row(s.world, s.signature, tol, s.summary)
    Console().print(table)
    click.echo(
        f"{len(specs)} constraint(s); worlds: {', '.join(sorted(REGISTRY.worlds)) or 'none'}"
    )

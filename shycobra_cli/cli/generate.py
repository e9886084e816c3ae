"""``shycobra generate --task T --seed S``: write one seeded random kitchen problem."""

from __future__ import annotations

from pathlib import Path

import click

from ..bench.problems import TASKS, generate_problem
from ..resources import domain_file
from ..task import load_task


@click.command("generate")
@click.option("--task", type=click.Choice(TASKS), required=True, help="Which kitchen task.")
@click.option(
    "--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Problem seed."
)
@click.option(
    "--out",
    "-o",
    type=click.Path(dir_okay=False),
    help="Where to write it (default TASK-SEED.pddl; '-' for stdout).",
)
def generate_command(task, seed, out):
    """Write a random problem of TASK (pear drawer and pose, prior, cup and tray placements)
    drawn from SEED; the same seed always gives the same file. The bench draws its problems
    the same way (docs/benchmark.md)."""
    generated = generate_problem(task, seed)
    if out == "-":
        click.echo(generated.text, nl=False)
        return
    path = Path(out or f"{task}-{seed}.pddl")
    path.write_text(generated.text)
    load_task(domain_file("kitchen"), path)  # what we write must read back
    click.echo(f"wrote {path} (the pear is in {generated.true_drawer})", err=True)

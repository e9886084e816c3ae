"""``shycobra simulate [DOMAIN PROBLEM]``: act in the physics simulation, observe, replan."""

from __future__ import annotations

import os
import sys

import click
from rich.console import Console
from rich.table import Table

from ..errors import EXIT_UNSOLVABLE, InputError
from ..execution import NoiseModel, SimulationConfig, simulate
from ..inference import PMPNBPConfig
from ..planner import PlannerConfig
from ..resources import domain_file, problem_file
from ..task import load_task
from .common import budget_options, emit_json, inference_options, noise_options, remember_json


@click.command("simulate")
@click.argument(
    "domain_file_arg", metavar="[DOMAIN", required=False, type=click.Path(dir_okay=False)
)
@click.argument(
    "problem_file_arg", metavar="PROBLEM]", required=False, type=click.Path(dir_okay=False)
)
@noise_options
@budget_options
@click.option(
    "--max-replans",
    type=click.IntRange(min=0),
    default=SimulationConfig.max_replans,
    show_default=True,
    help="Replans a run may make.",
)
@click.option(
    "--fault",
    "faults",
    multiple=True,
    metavar="KIND:N",
    help="Inject a fault, e.g. grasp:1 (the first grasp closes 15 cm off); repeatable.",
)
@click.option("--gui", is_flag=True, help="Show the PyBullet window (needs a display).")
@click.option(
    "--snapshot",
    "snapshot_file",
    type=click.Path(dir_okay=False),
    help="Write a PNG of the final scene.",
)
@click.option(
    "--json", "as_json", is_flag=True, help="Print one JSON object instead of the report."
)
@inference_options
@click.pass_context
def simulate_command(
    ctx,
    domain_file_arg,
    problem_file_arg,
    pose_noise,
    joint_noise,
    samples,
    iterations,
    algorithm,
    subsamples,
    seed,
    max_steps,
    max_replans,
    time_budget,
    faults,
    gui,
    snapshot_file,
    as_json,
):
    """Run PROBLEM (default: serve-meal in the packaged kitchen) in the physics simulation:
    plan, execute step by step, observe, update the belief, replan when a step's effect is not
    the expected one. Exit 0 when the goal is reached, 1 when the run fails."""
    remember_json(ctx, as_json)
    if (domain_file_arg is None) != (problem_file_arg is None):
        raise click.UsageError("give both DOMAIN and PROBLEM, or neither")
    domain = domain_file_arg or domain_file("kitchen")
    problem = problem_file_arg or problem_file("kitchen", "serve-meal")
    for fault in faults:
        kind, _, n = fault.partition(":")
        if kind != "grasp" or not n.isdigit() or int(n) < 1:
            raise click.BadParameter(
                f"expected grasp:N with N >= 1, got {fault!r}", param_hint="--fault"
            )
    err = Console(stderr=True)
    if gui and not (os.environ.get("DISPLAY") or sys.platform == "darwin"):
        err.print(
            "shycobra simulate: no display ($DISPLAY is unset): running headless instead of --gui",
            soft_wrap=True,
        )
        gui = False
    task = load_task(domain, problem)
    if task.problem.world is None:
        raise InputError(f"{problem}: simulate needs a problem with a (:world …)")
    config = SimulationConfig(
        PMPNBPConfig(samples=samples, iterations=iterations, noise_subsamples=subsamples),
        NoiseModel(pose_noise, joint_noise),
        PlannerConfig(),
        max_steps,
        max_replans,
        time_budget,
        tuple(faults),
        gui,
        algorithm,
    )
    out = Console()
    show = not as_json
    with err.status("planning…") as status:

        def on_event(kind, record):
            if kind == "plan":
                status.update(
                    f"executing plan {(record.after_step and 'after step ' + str(record.after_step)) or ''} ({record.plan_length} steps)"
                )
                if show:
                    why = "" if record.after_step == 0 else f" — {record.reason}"
                    bound = f" (bound {record.bindings} times)" if record.bindings > 1 else ""
                    more = " …" if len(record.violated) > 3 else ""
                    left = f": {', '.join(record.violated[:3])}{more}" if record.violated else ""
                    out.print(
                        f"[bold]plan[/bold] {record.plan_length} steps, {record.planning_time_s:.1f} s, "
                        f"{record.status}{left}{bound}{why}"
                    )
            elif kind == "step":
                status.update(f"step {record.index}: ({record.action} {' '.join(record.args)})")
                if show:
                    colour = {"ok": "green", "unexpected": "yellow", "error": "red"}[record.outcome]
                    out.print(
                        f"  {record.index:3d} ({record.action} {' '.join(record.args)}) "
                        f"[{colour}]{record.outcome}[/{colour}] {record.detail}"
                    )
                if record.outcome != "ok":
                    status.update("replanning…")

        report = simulate(task, config, seed=seed, on_event=on_event, world_out=(world := []))
    if snapshot_file and world:
        world[0].snapshot(snapshot_file)
    if as_json:
        emit_json(report.to_dict())
    else:
        table = Table(title="planning time (s)", show_header=True)
        for key in report.timing:
            table.add_column(key)
        table.add_column("total")
        table.add_row(
            *(f"{v:.2f}" for v in report.timing.values()), f"{report.planning_time_s:.2f}"
        )
        out.print(table)
        verdict = "[bold green]success[/]" if report.success else "[bold red]failure[/]"
        out.print(
            f"{verdict}: {report.reason}; {len(report.steps)} steps, {report.errors} errors, "
            f"{report.replans} replans, execution {report.execution_time_s:.1f} s"
        )
    if not report.success:
        ctx.exit(EXIT_UNSOLVABLE)

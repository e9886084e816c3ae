"""``shycobra simulate [DOMAIN PROBLEM]``: act in the physics simulation, observe, replan."""

from __future__ import annotations

from contextlib import nullcontext

import click
from rich.console import Console
from rich.table import Table

from ..errors import EXIT_TIMEOUT, EXIT_UNSOLVABLE, InputError
from ..execution import SimulationConfig, simulate
from ..execution.watching import Viewing
from ..inference import PMPNBPConfig
from ..native_io import python_output_only
from ..planner import PlannerConfig
from ..plugins import REGISTRY
from ..resources import domain_file, problem_file
from ..task import load_task
from ..worlds.robot_choice import with_robot
from .budgets import deadline_looks, max_memory_option, memory_budget
from .common import (
    budget_options,
    display_available,
    emit_json,
    forward_pass_option,
    inference_options,
    noise_options,
    perception_noise,
    record_options,
    recording,
    remember_json,
    view_options,
)
from .live import live_progress
from .robots import robot_option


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
@view_options
@record_options
@click.option(
    "--snapshot",
    "snapshot_file",
    type=click.Path(dir_okay=False),
    help="Write a PNG of the final scene.",
)
@click.option(
    "--reuse/--no-reuse",
    default=True,
    show_default=True,
    help="A replan keeps the last plan's values that still hold and re-infers the rest "
    "from them (PMPNBP).",
)
@forward_pass_option
@click.option(
    "--warm-start/--no-warm-start",
    default=PMPNBPConfig.warm_start,
    show_default=True,
    help="Ablation: every plan starts PMPNBP from the SS-Replan* binder's binding and falls "
    "back to it where PMPNBP's leaves a factor violated. Off: PMPNBP alone.",
)
@max_memory_option()
@click.option(
    "--json", "as_json", is_flag=True, help="Print one JSON object instead of the report."
)
@robot_option
@inference_options
@click.pass_context
def simulate_command(
    ctx,
    domain_file_arg,
    problem_file_arg,
    pose_noise,
    joint_noise,
    ray_ratio,
    camera,
    samples,
    iterations,
    algorithm,
    subsamples,
    subsample_weights,
    seed,
    max_steps,
    max_replans,
    time_budget,
    faults,
    gui,
    speed,
    keep_open,
    record_file,
    record_size,
    record_fps,
    record_frames,
    snapshot_file,
    reuse,
    warm_start,
    forward_pass,
    max_memory,
    as_json,
    robot_name,
):
    """Run PROBLEM (default: serve-meal in the packaged kitchen) in the physics simulation:
    plan, execute step by step, observe, update the belief, replan when a step's effect is not
    the expected one. Exit 0 when the goal is reached, 1 when the run fails, 3 when its time
    budget ran out (every plan included: a plan cut short reports status timeout)."""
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
    gui = display_available("simulate", gui)
    video = recording(record_file, record_size, record_fps, record_frames)  # before anything runs
    task = load_task(domain, problem)
    if task.problem.world is None:
        raise InputError(f"{problem}: simulate needs a problem with a (:world …)")
    task = with_robot(task, robot_name, REGISTRY)
    config = SimulationConfig(
        PMPNBPConfig(
            samples=samples,
            iterations=iterations,
            noise_subsamples=subsamples,
            subsample_weights=subsample_weights,
            warm_start=warm_start,
            forward_pass=forward_pass,
        ),
        perception_noise(ctx, task.problem, pose_noise, joint_noise, ray_ratio, camera),
        PlannerConfig(),
        max_steps,
        max_replans,
        time_budget,
        tuple(faults),
        gui,
        algorithm,
        Viewing(speed, keep_open),
        video,
        reuse_bindings=reuse,
        deadline_looks=deadline_looks(),
        memory=memory_budget(max_memory),
    )
    out = Console()
    world: list = []

    def on_event(kind, record):
        if kind == "plan" and not as_json:
            why = "" if record.after_step == 0 else f" — {record.reason}"
            why += f" — {record.rule}" if record.rule else ""
            bound = f" (bound {record.bindings} times)" if record.bindings > 1 else ""
            bound += f" ({record.kept} values kept)" if record.kept else ""
            more = " …" if len(record.violated) > 3 else ""
            left = f": {', '.join(record.violated[:3])}{more}" if record.violated else ""
            out.print(
                f"[bold]plan[/bold] {record.plan_length} steps, {record.planning_time_s:.1f} s, "
                f"{record.status}{left}{bound}{why}"
            )
        elif kind == "step" and not as_json:
            colour = {"ok": "green", "unexpected": "yellow", "error": "red"}[record.outcome]
            out.print(
                f"  {record.index:3d} ({record.action} {' '.join(record.args)}) "
                f"[{colour}]{record.outcome}[/{colour}] {record.detail}"
            )
        elif kind == "end":  # before the window, if any, is held open
            _report(out, record, as_json, world, snapshot_file, video)
            if gui and keep_open:
                click.echo("shycobra simulate: close the window (or q, Esc) to exit", err=True)

    with python_output_only() if gui else nullcontext(), live_progress():
        report = simulate(task, config, seed=seed, on_event=on_event, world_out=world)
    if report.timed_out:
        ctx.exit(EXIT_TIMEOUT)
    if not report.success:
        ctx.exit(EXIT_UNSOLVABLE)


def timing_table(timing: dict[str, float], total: float) -> Table:
    """Planning time by stage, one row a stage (fits 80 columns whatever the stages)."""
    table = Table(title="planning time", show_header=True, title_justify="left")
    table.add_column("stage")
    table.add_column("s", justify="right")
    table.add_column("share", justify="right")
    for stage, seconds in timing.items():
        share = f"{100 * seconds / total:.0f} %" if total > 0 else ""
        table.add_row(stage, f"{seconds:.2f}", share)
    table.add_row("[bold]total[/]", f"[bold]{total:.2f}[/]", "")
    return table


def _report(out: Console, report, as_json: bool, world: list, snapshot, video) -> None:
    if snapshot and world:
        world[0].snapshot(snapshot)
    if as_json:
        emit_json(report.to_dict())
        return
    out.print(timing_table(report.timing, report.planning_time_s))
    verdict = "[bold green]success[/]" if report.success else "[bold red]failure[/]"
    out.print(
        f"{verdict}: {report.reason}; {len(report.steps)} steps, {report.errors} errors, "
        f"{report.replans} replans, execution {report.execution_time_s:.1f} s"
    )
    if video is not None:
        out.print(f"video: {video.path} (written when the run closes)")

"""``shycobra plan DOMAIN PROBLEM``: the skeleton from Fast Downward, then the bindings."""

from __future__ import annotations

import time
from pathlib import Path

import click
import numpy as np

from ..binding import MAX_REPAIRS, BoundPlan, plan_task
from ..errors import EXIT_TIMEOUT, EXIT_UNSOLVABLE, InputError
from ..execution.replay import replay, require_replayable
from ..execution.watching import Viewing
from ..inference import PMPNBPConfig
from ..native_io import python_output_only
from ..planner import PlannerConfig
from ..plugins import REGISTRY
from ..task import load_task
from ..worlds.contract import Snapshotting
from ..worlds.robot_choice import with_robot
from .budgets import budget_deadline, max_memory_option, memory_budget
from .common import (
    display_available,
    emit_json,
    forward_pass_option,
    inference_options,
    remember_json,
    subsample_weights_option,
    view_options,
)
from .live import live_progress
from .robots import robot_option


def parse_noise(items: tuple[str, ...]) -> dict[str, float]:
    """``("conf=0.02", …)`` → ``{"conf": 0.02}``; bad items are usage errors (exit 2)."""
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            std = float(value)
        except ValueError:
            std = -1.0
        if not sep or not name or std < 0:
            raise click.BadParameter(
                f"expected TYPE=STD with STD >= 0, got {item!r}", param_hint="--noise"
            )
        out[name.strip().lower()] = std
    return out


def _num(x: float) -> float:
    return float(f"{x:.6g}")


def plan_to_dict(plan: BoundPlan, timing: dict[str, float]) -> dict:
    sk = plan.symbolic.skeleton
    values = plan.step_values()
    steps = []
    for step, row in zip(sk.steps if sk else (), values):
        entry = {"action": step.name, "args": list(step.args)}
        if plan.inference is not None:
            entry["bindings"] = {p[1:]: [_num(v) for v in val] for p, (_, val) in row.items()}
            entry["variables"] = {p[1:]: name for p, (name, _) in row.items()}
        steps.append(entry)
    out = {
        "status": plan.status,
        "cost": sk.cost if sk else None,
        "planner": plan.symbolic.configuration,
        "assumed": [str(a) for a in plan.symbolic.projection.assumed],
        "steps": steps,
    }
    if plan.inference is not None:
        inf = plan.inference
        out["factors"] = [
            {
                "name": f.constraint,
                "variables": list(f.variables),
                "step": f.step,
                "weight": _num(f.weight),
                "robust_weight": None
                if f.robust_log_weight is None
                else _num(float(np.exp(f.robust_log_weight))),
                "violation": _num(f.violation),
                "tolerance": _num(f.tolerance) if f.tolerance != float("inf") else None,
                "satisfied": f.satisfied,
            }
            for f in inf.factors
        ]
        out["violated"] = [{"name": f.label, "variables": list(f.variables)} for f in inf.violated]
        out["iterations"] = inf.iterations
        if inf.stop:  # PMPNBP's: the iteration it stopped at and why (docs/algorithm.md)
            out["stop"] = {"iteration": inf.iterations, "reason": inf.stop}
    if plan.validation is not None:
        out["validation"] = plan.validation.to_dict()
    out["repairs"] = plan.repairs
    out["refused"] = [f"step {r.step}: {r.reason}" for r in plan.refusals]
    out["timing"] = {k: round(v, 4) for k, v in timing.items()}
    return out


def _print_text(plan: BoundPlan, timing: dict[str, float]) -> None:
    sk = plan.symbolic.skeleton
    if plan.symbolic.status != "solved":
        click.echo(f"; no plan: the goal is unreachable ({plan.symbolic.configuration})")
    else:
        for step, row in zip(sk.steps, plan.step_values()):
            click.echo(str(step))
            for param, (name, value) in row.items():
                nums = " ".join(f"{v:.4f}" for v in value)
                click.echo(f";   {param:<4} = {name:<8} ({nums})")
        click.echo(f"; cost = {sk.cost:g}")
    if plan.timed_out:
        click.echo("; timeout: the time limit cut planning short; the best binding found by then:")
    if plan.inference is not None:
        inf = plan.inference
        if inf.stop:
            click.echo(f"; PMPNBP stopped at iteration {inf.iterations}: {inf.stop}")
        click.echo(
            f"; factors after {inf.iterations} PMPNBP iterations "
            "(weight as planned, robust weight over the noise, violation):"
        )
        for f in inf.factors:
            mark = "ok" if f.satisfied else "VIOLATED"
            robust = "" if f.robust_log_weight is None else f"{np.exp(f.robust_log_weight):8.4f}"
            click.echo(f";   {f.label:<36} {f.weight:8.4f}  {robust:>8}  {f.violation:.2e}  {mark}")
        if inf.violated:
            names = ", ".join(f"{f.label}" for f in inf.violated)
            click.echo(f"; infeasible: {len(inf.violated)} factor(s) beyond tolerance: {names}")
    if plan.validation is not None:
        v = plan.validation
        verdict = "ok" if v.ok else f"{len(v.issues)} issue(s)"
        click.echo(f"; validation in physics: {v.checks} checks, {verdict} ({v.seconds:.2f}s)")
        for issue in v.issues:
            click.echo(f";   {issue}")
    if plan.repairs:
        click.echo(f"; repairs: bound {plan.repairs} more time(s), with what physics refused:")
        for r in plan.refusals:
            click.echo(f";   step {r.step}: {r.reason}")
    click.echo("; time " + " ".join(f"{k}={v:.3f}s" for k, v in timing.items()))


@click.command("plan")
@click.argument("domain_file", metavar="DOMAIN", type=click.Path(dir_okay=False))
@click.argument("problem_file", metavar="PROBLEM", type=click.Path(dir_okay=False))
@click.option(
    "--optimal",
    "mode",
    flag_value="optimal",
    help="Admissible search only: astar(lmcut()), or astar(hmax()) where lmcut cannot.",
)
@click.option(
    "--satisficing",
    "mode",
    flag_value="satisficing",
    help="The satisficing --alias only.",
)
@click.option(
    "--auto",
    "mode",
    flag_value="auto",
    default=True,
    help="[default] Optimal search for up to 10 s (or half the time limit), then the alias.",
)
@click.option(
    "--time-limit",
    type=click.FloatRange(min=1),
    default=60.0,
    show_default=True,
    help="Seconds for the whole of planning (Fast Downward, compile, generators, inference, "
    "decoding); at the limit the best binding so far is reported, status timeout, exit 3.",
)
@click.option(
    "--alias",
    default="lama-first",
    show_default=True,
    help="Fast Downward's satisficing alias (--satisficing, and --auto after its optimal try).",
)
@click.option(
    "--combine",
    type=click.Choice(["union", "product"]),
    default=PMPNBPConfig.combine,
    show_default=True,
    help="How a variable combines its incoming messages.",
)
@click.option(
    "--noise",
    "noise",
    multiple=True,
    metavar="TYPE=STD",
    help="Execution noise on a continuous type, e.g. conf=0.02 (overrides the problem's (noise …)); repeatable.",
)
@click.option(
    "--subsamples",
    type=click.IntRange(min=1),
    default=PMPNBPConfig.noise_subsamples,
    show_default=True,
    help="Sub-samples J per sample of a noisy variable.",
)
@subsample_weights_option
@click.option(
    "--window",
    type=click.IntRange(min=0),
    default=PMPNBPConfig.window,
    show_default=True,
    help="Bind the skeleton in windows of this many steps (0: all at once; docs/algorithm.md).",
)
@forward_pass_option
@click.option(
    "--warm-start/--no-warm-start",
    default=PMPNBPConfig.warm_start,
    show_default=True,
    help="Ablation: start PMPNBP from the SS-Replan* binder's binding and fall back to it where "
    "PMPNBP's leaves a factor violated (timing then shows warm_start). Off: PMPNBP alone.",
)
@click.option(
    "--graph",
    "graph_file",
    type=click.Path(dir_okay=False, writable=True),
    help="Write the constraint network as Graphviz DOT.",
)
@click.option(
    "--snapshot",
    "snapshot_file",
    type=click.Path(dir_okay=False, writable=True),
    help="Write a headless picture (PNG) of the world at the end of the plan (kitchen).",
)
@click.option("--no-validate", is_flag=True, help="Skip the physics replay of the bound plan.")
@max_memory_option()
@click.option(
    "--max-repairs",
    type=click.IntRange(min=0),
    default=MAX_REPAIRS,
    show_default=True,
    help="Times a binding the physics replay refuses is bound again with what it refused "
    "(within --time-limit; 0: report it invalid at once).",
)
@view_options
@click.option(
    "--skeleton-only",
    is_flag=True,
    help="Stop after Fast Downward: do not bind continuous parameters.",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")
@robot_option
@inference_options
@click.pass_context
def plan_command(
    ctx,
    domain_file,
    problem_file,
    mode,
    time_limit,
    alias,
    samples,
    iterations,
    algorithm,
    seed,
    combine,
    noise,
    subsamples,
    subsample_weights,
    window,
    warm_start,
    forward_pass,
    graph_file,
    snapshot_file,
    no_validate,
    max_memory,
    max_repairs,
    gui,
    speed,
    keep_open,
    skeleton_only,
    as_json,
    robot_name,
):
    """Plan PROBLEM in DOMAIN: the skeleton, then every continuous parameter bound by PMPNBP.
    With --gui the bound plan is then shown executing in a window, without noise."""
    remember_json(ctx, as_json)
    gui = display_available("plan", gui)
    t0 = time.perf_counter()
    deadline = budget_deadline(time_limit)
    memory = memory_budget(max_memory)
    task = with_robot(load_task(domain_file, problem_file), robot_name, REGISTRY)
    t_parse = time.perf_counter() - t0
    if gui:
        require_replayable(task)
    with live_progress():
        plan = plan_task(
            task,
            PMPNBPConfig(
                samples=samples,
                iterations=iterations,
                combine=combine,
                noise_subsamples=subsamples,
                subsample_weights=subsample_weights,
                window=window,
                window_commit=max(1, window // 2),
                warm_start=warm_start,
                forward_pass=forward_pass,
            ),
            seed=seed,
            noise=parse_noise(noise),
            planner=PlannerConfig(mode=mode, time_limit=time_limit, alias=alias),
            bind=not skeleton_only,
            validate=not no_validate,
            algorithm=algorithm,
            deadline=deadline,
            memory=memory,
            max_repairs=max_repairs,
        )
    if graph_file:
        if plan.network is None:
            raise InputError(
                "--graph needs a plan with continuous parameters (and no --skeleton-only)"
            )
        Path(graph_file).write_text(plan.network.to_dot())
    if snapshot_file:
        if not isinstance(plan.world, Snapshotting):
            raise InputError("--snapshot needs a world that renders (the kitchen) and a bound plan")
        plan.world.snapshot(snapshot_file)
    timing = {"parse": t_parse, **plan.timing, "total": time.perf_counter() - t0}
    if as_json:
        emit_json(plan_to_dict(plan, timing))
    else:
        _print_text(plan, timing)
    if gui and plan.inference is not None:
        if keep_open:
            click.echo("shycobra plan: close the window (or q, Esc) to exit", err=True)
        with python_output_only():  # the window's console noise stays off stdout
            replay(task, plan, Viewing(speed, keep_open))
    if plan.status == "timeout":
        ctx.exit(EXIT_TIMEOUT)
    if plan.status != "solved":
        ctx.exit(EXIT_UNSOLVABLE)

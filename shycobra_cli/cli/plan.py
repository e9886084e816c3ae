"""``shycobra plan DOMAIN PROBLEM``: the skeleton from Fast Downward, then the bindings."""

from __future__ import annotations

import time

import click

from ..errors import EXIT_UNSOLVABLE
from ..planner import PlannerConfig
from ..planner.symbolic import plan_skeleton
from ..task import load_task
from .common import emit_json, remember_json


@click.command("plan")
@click.argument("domain_file", metavar="DOMAIN", type=click.Path(dir_okay=False))
@click.argument("problem_file", metavar="PROBLEM", type=click.Path(dir_okay=False))
@click.option(
    "--optimal",
    is_flag=True,
    help="Admissible search: astar(lmcut()), or astar(hmax()) where lmcut cannot.",
)
@click.option(
    "--time-limit",
    type=click.FloatRange(min=1),
    default=60.0,
    show_default=True,
    help="Planner time limit in seconds.",
)
@click.option(
    "--alias",
    default="lama-first",
    show_default=True,
    help="Fast Downward alias when not --optimal.",
)
@click.option(
    "--skeleton-only",
    is_flag=True,
    help="Stop after Fast Downward: do not bind continuous parameters.",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")
@click.pass_context
def plan_command(
    ctx, domain_file, problem_file, optimal, time_limit, alias, skeleton_only, as_json
):
    """Plan PROBLEM in DOMAIN and print the plan."""
    remember_json(ctx, as_json)
    t0 = time.perf_counter()
    task = load_task(domain_file, problem_file)
    t_parse = time.perf_counter() - t0
    result = plan_skeleton(task, PlannerConfig(optimal=optimal, time_limit=time_limit, alias=alias))
    timing = {"parse": t_parse, **result.timing}
    timing["total"] = time.perf_counter() - t0
    if as_json:
        emit_json(
            {
                "status": result.status,
                "cost": result.skeleton.cost if result.skeleton else None,
                "planner": result.configuration,
                "assumed": [str(a) for a in result.projection.assumed],
                "steps": [
                    {
                        "action": s.name,
                        "args": list(s.args),
                        "continuous": [p.name for p in s.continuous],
                    }
                    for s in (result.skeleton.steps if result.skeleton else ())
                ],
                "timing": {k: round(v, 4) for k, v in timing.items()},
            }
        )
    else:
        if result.status != "solved":
            click.echo(f"; no plan: the goal is unreachable ({result.configuration})")
        else:
            for step in result.skeleton.steps:
                click.echo(str(step))
            click.echo(f"; cost = {result.skeleton.cost:g}")
        click.echo("; time " + " ".join(f"{k}={v:.3f}s" for k, v in timing.items()))
    if result.status != "solved":
        ctx.exit(EXIT_UNSOLVABLE)

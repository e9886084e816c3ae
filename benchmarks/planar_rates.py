"""Success rate and time of PMPNBP on the packaged planar problems, per combine rule.

    python benchmarks/planar_rates.py [--seeds 100] [--samples 100] [--iterations 10]

A run succeeds when every factor of the MAP assignment is within its tolerance. The skeleton
and network are built once per problem; each seed runs inference afresh.
"""

from __future__ import annotations

import argparse

import numpy as np
from rich.console import Console
from rich.table import Table

from shycobra_cli.binding import make_world
from shycobra_cli.inference import PMPNBPConfig, infer
from shycobra_cli.network import compile_network
from shycobra_cli.planner.symbolic import plan_skeleton
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

PROBLEMS = ("pick-place", "two-discs", "pillars")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=100)
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--iterations", type=int, default=10)
    args = parser.parse_args()
    table = Table(
        title=f"planar problems, M={args.samples}, K={args.iterations}, {args.seeds} seeds"
    )
    for col in ("problem", "factors", "combine", "solved", "mean s / run", "mean iterations"):
        table.add_column(col)
    for name in PROBLEMS:
        task = load_task(
            data_root() / "domains/planar/domain.pddl", data_root() / f"problems/planar/{name}.pddl"
        )
        net = compile_network(task.domain, task.problem, plan_skeleton(task).skeleton)
        world = make_world(task)
        for combine in ("union", "product"):
            cfg = PMPNBPConfig(samples=args.samples, iterations=args.iterations, combine=combine)
            solved, secs, its = 0, [], []
            for seed in range(args.seeds):
                res = infer(net, REGISTRY, world, "planar", np.random.default_rng(seed), cfg)
                solved += res.solved
                secs.append(sum(res.seconds.values()))
                its.append(res.iterations)
            table.add_row(
                name,
                str(len(net.factors)),
                combine,
                f"{solved}/{args.seeds}",
                f"{np.mean(secs):.3f}",
                f"{np.mean(its):.1f}",
            )
    Console().print(table)


if __name__ == "__main__":
    main()

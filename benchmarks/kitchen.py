"""Planning time per kitchen task, broken down by stage, with the paper's protocol
(M = 100 samples, K = 10 iterations).

    python benchmarks/kitchen.py [--tasks retrieve,wash,cook,serve-meal] [--seeds 3]
                                 [--algorithm shycobra|ss-replan]

Each run is a fresh process-free call of the library (world built anew each time). Prints,
per task: Fast Downward, compile (world + network), generators, PMPNBP, decode, validation,
total (median over seeds), and how many runs had every factor satisfied and passed the
physics validation.
"""

from __future__ import annotations

import argparse

import numpy as np
from rich.console import Console
from rich.table import Table

from shycobra_cli.binding import plan_task
from shycobra_cli.inference import PMPNBPConfig
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

STAGES = (
    "fast_downward",
    "compile",
    "generators",
    "warm_start",
    "pmpnbp",
    "decode",
    "sampling",  # SS-Replan*'s binding (--algorithm ss-replan)
    "validation",
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default="retrieve,wash,cook,serve-meal")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--algorithm", default="shycobra", choices=("shycobra", "ss-replan"))
    args = parser.parse_args()
    table = Table(
        title=f"kitchen planning time (s), {args.algorithm}, M=100, K=10, median over seeds"
    )
    table.add_column("task")
    table.add_column("steps", justify="right")
    table.add_column("factors", justify="right")
    for s in (*STAGES, "total"):
        table.add_column(s, justify="right")
    table.add_column("factors ok", justify="right")
    table.add_column("validated", justify="right")
    for name in args.tasks.split(","):
        task = load_task(
            data_root() / "domains/kitchen/domain.pddl",
            data_root() / f"problems/kitchen/{name}.pddl",
        )
        rows, solved, valid, steps, factors = [], 0, 0, 0, 0
        for seed in range(args.seeds):
            plan = plan_task(
                task,
                PMPNBPConfig(samples=100, iterations=10),
                seed=seed,
                algorithm=args.algorithm,
            )
            rows.append([plan.timing.get(s, 0.0) for s in STAGES])
            solved += plan.inference.solved
            valid += plan.validation is not None and plan.validation.ok
            problems = [f.label for f in plan.inference.violated]
            if plan.validation is not None:
                problems += [str(i) for i in plan.validation.issues]
            for problem in problems:
                Console(stderr=True).print(f"{name} seed {seed}: {problem}")
            steps, factors = len(plan.symbolic.skeleton), len(plan.network.factors)
        med = np.median(np.array(rows), axis=0)
        table.add_row(
            name,
            str(steps),
            str(factors),
            *(f"{v:.2f}" for v in med),
            f"{med.sum():.2f}",
            f"{solved}/{args.seeds}",
            f"{valid}/{args.seeds}",
        )
    Console(width=200).print(table)


if __name__ == "__main__":
    main()

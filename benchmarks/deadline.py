"""How far past its time limit ``shycobra plan --time-limit S`` ends (issue #15).

    python benchmarks/deadline.py [--tasks cook,serve-meal] [--limits 1,2,3] [--seeds 3]
                                  [--algorithms shycobra,ss-replan]

Each run is its own process, as a user runs it. Per task, algorithm and limit (over seeds):
the status, the PMPNBP iterations (SS-Replan*: batches) done, the overshoot past the limit —
``timing.total`` of the JSON (from the command's start, where the deadline starts, to its
report) minus the limit — and the process's wall time minus the limit (the overshoot plus
Python's start-up and exit), median and maximum.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections import Counter

import numpy as np
from rich.console import Console
from rich.table import Table

from shycobra_cli.resources import data_root


def run(task: str, algorithm: str, limit: float, seed: int) -> tuple[dict, float]:
    cmd = [
        sys.executable,
        "-m",
        "shycobra_cli",
        "plan",
        str(data_root() / "domains/kitchen/domain.pddl"),
        str(data_root() / f"problems/kitchen/{task}.pddl"),
        "--json",
        "--time-limit",
        f"{limit:g}",
        "--algorithm",
        algorithm,
        "--seed",
        str(seed),
    ]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    return json.loads(done.stdout), wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default="cook,serve-meal")
    parser.add_argument("--limits", default="1,2,3")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--algorithms", default="shycobra,ss-replan")
    args = parser.parse_args()
    table = Table(title="plan --time-limit S: overshoot (s) past S, median / max over seeds")
    for col in ("task", "algorithm", "S", "status", "iterations", "total − S", "wall − S"):
        table.add_column(col, justify="left" if col in ("task", "algorithm", "status") else "right")
    for task in args.tasks.split(","):
        for algorithm in args.algorithms.split(","):
            for limit in (float(x) for x in args.limits.split(",")):
                outs = [run(task, algorithm, limit, seed) for seed in range(args.seeds)]
                over = np.array([o["timing"]["total"] - limit for o, _ in outs])
                wall = np.array([w - limit for _, w in outs])
                statuses = Counter(o["status"] for o, _ in outs)
                table.add_row(
                    task,
                    algorithm,
                    f"{limit:g}",
                    " ".join(f"{s} {n}" for s, n in statuses.items()),
                    " ".join(str(o.get("iterations", "-")) for o, _ in outs),
                    f"{np.median(over):+.3f} / {over.max():+.3f}",
                    f"{np.median(wall):+.3f} / {wall.max():+.3f}",
                )
    Console(width=120).print(table)


if __name__ == "__main__":
    main()

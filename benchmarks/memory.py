"""The memory estimate (inference/memory.py) against what binding really takes.

    python benchmarks/memory.py [--quick]

For each (task, M, J) it runs ``shycobra plan … --no-validate`` in a fresh process and reads
that process's peak resident memory (ru_maxrss); the same plan at M = 2 is the process's own
(interpreter, numba, PyBullet), and the difference is what binding took. Prints it beside the
estimate and their ratio (above 1: the estimate is conservative).
"""

from __future__ import annotations

import argparse
import subprocess
import sys

from rich.console import Console
from rich.table import Table

from shycobra_cli.binding import execution_noise, plan_task
from shycobra_cli.inference import PMPNBPConfig
from shycobra_cli.inference.memory import estimate_memory, size_text
from shycobra_cli.inference.specs import factor_specs
from shycobra_cli.network import compile_network
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

CASES = {
    "planar/two-discs": [(2000, 16), (10000, 16), (20000, 16)],
    "kitchen/cook": [(100, 16), (400, 16), (1000, 16), (400, 64)],
}
QUICK = {"planar/two-discs": [(10000, 16)], "kitchen/cook": [(400, 64)]}

# one plan in a child process; prints its peak resident memory in bytes (Linux: KB)
CHILD = """
import resource, sys
from shycobra_cli.binding import plan_task
from shycobra_cli.inference import PMPNBPConfig
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task
world, name, m, j = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
root = data_root()
task = load_task(root / f"domains/{world}/domain.pddl", root / f"problems/{world}/{name}.pddl")
plan_task(task, PMPNBPConfig(samples=m, noise_subsamples=j), seed=0, validate=False)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def peak(world: str, name: str, m: int, j: int) -> int:
    done = subprocess.run(
        [sys.executable, "-c", CHILD, world, name, str(m), str(j)],
        capture_output=True,
        text=True,
        check=True,
    )
    return int(done.stdout.strip().splitlines()[-1])


def estimated(world: str, name: str, m: int, j: int) -> int:
    root = data_root()
    task = load_task(root / f"domains/{world}/domain.pddl", root / f"problems/{world}/{name}.pddl")
    plan = plan_task(task, seed=0, bind=False)
    net = compile_network(task.domain, task.problem, plan.symbolic.skeleton)
    expensive = [s.expensive for s in factor_specs(net, REGISTRY, task.problem.world.name)]
    config = PMPNBPConfig(samples=m, noise_subsamples=j)
    return estimate_memory(net, expensive, config, execution_noise(task)).bytes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one case a task")
    args = parser.parse_args()
    table = Table(title="binding's memory: measured peak above the process, and the estimate")
    for column in ("task", "M", "J", "measured", "estimated", "estimate / measured"):
        table.add_column(column, justify="right")
    for task, cases in (QUICK if args.quick else CASES).items():
        world, name = task.split("/")
        base = peak(world, name, 2, 1)
        for m, j in cases:
            grew = peak(world, name, m, j) - base
            guess = estimated(world, name, m, j)
            ratio = f"{guess / grew:.2f}" if grew > 0 else "-"
            table.add_row(task, str(m), str(j), size_text(grew), size_text(guess), ratio)
    Console().print(table)


if __name__ == "__main__":
    main()

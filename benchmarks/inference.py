"""PMPNBP cost per iteration against the number of samples M, network size and J.

    python benchmarks/inference.py [--repeats 3] [--only subsamples]

Prints three tables: (1) the planar two-discs network (18 factors, 15 variables) for
M = 25…400; (2) chains of 5…80 `Diff` factors (1-D variables) at M = 100; (3) the kitchen's
retrieve network under joint noise δc = 1 mrad with the pear's believed pose, for J = 1, 16
and 100 sub-samples of both sources in the robust weights: ms per iteration and per message
(a constraint → variable message, lazily evaluated expensive ones included). Every run does
all K iterations (no early stop); the time is the PMPNBP loop's, divided by K.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from rich.console import Console
from rich.table import Table

from shycobra_cli.binding import execution_noise, make_world
from shycobra_cli.inference import PMPNBPConfig, infer
from shycobra_cli.language.syntax import Gaussian, Known
from shycobra_cli.network import ConstraintNetwork, Factor, Variable, compile_network
from shycobra_cli.planner.symbolic import plan_skeleton
from shycobra_cli.plugins import REGISTRY, Registry
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

K = 10


def per_iteration(
    net, registry, world, world_name, m: int, repeats: int, j: int = 16, noise=None
) -> float:
    times = []
    for seed in range(repeats):
        cfg = PMPNBPConfig(samples=m, iterations=K, patience=10**6, noise_subsamples=j)
        res = infer(net, registry, world, world_name, np.random.default_rng(seed), cfg, noise)
        times.append(res.seconds["pmpnbp"] / res.iterations)
    return float(np.median(times))


def subsample_table(repeats: int) -> Table:
    """The kitchen's retrieve network, J = 1, 16, 100."""
    root = data_root()
    task = load_task(root / "domains/kitchen/domain.pddl", root / "problems/kitchen/retrieve.pddl")
    net = compile_network(task.domain, task.problem, plan_skeleton(task).skeleton)
    world = make_world(task)
    noise = execution_noise(task, {"conf": 0.001})
    believed = [
        v.name for v in net.variables if v.belief is not None and not isinstance(v.belief, Known)
    ]
    fixed = {i for i, v in enumerate(net.variables) if v.belief is not None}
    messages = sum(len(net.factors_of(i)) for i in range(len(net.variables)) if i not in fixed)
    table = Table(
        title=f"kitchen retrieve ({len(net.factors)} factors, {messages} messages an "
        f"iteration), M=100, K={K}, δc = 1 mrad, believed: {', '.join(believed)}"
    )
    for column in ("J", "ms / iteration", "ms / message"):
        table.add_column(column, justify="right")
    for j in (1, 16, 100):
        t = per_iteration(net, REGISTRY, world, "kitchen", 100, repeats, j, noise)
        table.add_row(str(j), f"{1e3 * t:.0f}", f"{1e3 * t / messages:.1f}")
    return table


class Line:
    def bounds(self, type_name):
        return np.array([-5.0]), np.array([5.0])


def line_registry() -> Registry:
    reg = Registry(loaded=True)

    @reg.constraint("Diff", world="line", args=("x", "x"), scale=0.2)
    def diff(world, a, b):
        return np.abs(b[:, 0] - a[:, 0] - 1.0)

    @reg.generator("x", world="line")
    def anywhere(world, rng, n, ctx):
        return rng.uniform(-5, 5, size=(n, 1))

    return reg


def chain(n_factors: int) -> ConstraintNetwork:
    variables = [Variable("x0", "x", 1, "prior", Gaussian("x0", (0.0,), (0.1,)))]
    variables += [Variable(f"x{k}", "x", 1, "free", step=k) for k in range(1, n_factors + 1)]
    factors = [Factor("Diff", (k, k + 1), k) for k in range(n_factors)]
    return ConstraintNetwork(variables, factors)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--only", choices=("subsamples",), help="Print only that table.")
    args = parser.parse_args()
    console = Console()
    if args.only == "subsamples":
        console.print(subsample_table(args.repeats))
        return

    task = load_task(
        data_root() / "domains/planar/domain.pddl", data_root() / "problems/planar/two-discs.pddl"
    )
    net = compile_network(task.domain, task.problem, plan_skeleton(task).skeleton)
    world = make_world(task)
    table = Table(title=f"two-discs network ({len(net.factors)} factors), K={K}")
    table.add_column("M", justify="right")
    table.add_column("ms / iteration", justify="right")
    table.add_column("µs / iteration / sample", justify="right")
    rows = []
    for m in (25, 50, 100, 200, 400):
        t = per_iteration(net, REGISTRY, world, "planar", m, args.repeats)
        rows.append((m, t))
        table.add_row(str(m), f"{1e3 * t:.1f}", f"{1e6 * t / m:.1f}")
    console.print(table)
    ms, ts = np.log([r[0] for r in rows]), np.log([r[1] for r in rows])
    console.print(f"fitted exponent in M (t ∝ M^a): a = {np.polyfit(ms, ts, 1)[0]:.2f}")

    reg, line = line_registry(), Line()
    table = Table(title=f"chains of Diff factors, M=100, K={K}")
    table.add_column("factors", justify="right")
    table.add_column("ms / iteration", justify="right")
    table.add_column("µs / iteration / factor", justify="right")
    rows = []
    start = time.perf_counter()
    for n in (5, 10, 20, 40, 80):
        t = per_iteration(chain(n), reg, line, "line", 100, args.repeats)
        rows.append((n, t))
        table.add_row(str(n), f"{1e3 * t:.1f}", f"{1e6 * t / n:.0f}")
    console.print(table)
    ns, ts = np.log([r[0] for r in rows]), np.log([r[1] for r in rows])
    console.print(f"fitted exponent in factors: a = {np.polyfit(ns, ts, 1)[0]:.2f}")
    console.print(f"(chains took {time.perf_counter() - start:.1f} s)")
    console.print(subsample_table(args.repeats))


if __name__ == "__main__":
    main()

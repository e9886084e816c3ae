"""The batched geometry layer measured in one fresh process: forward kinematics, collision
(per configuration and per path state), PyBullet's per-configuration check on the same
configurations, batched IK on reachable kitchen targets, and the agreement with PyBullet —
on random configurations and on the states of planned motions (``path_false_free``: every
packaged kitchen task planned at seeds 0-9 by both algorithms, each motion's states as the
physics replay checks them, with what the hand holds and what rides on it).

    python benchmarks/geometry.py           # a table, N = 1 … 10,000
    python benchmarks/geometry.py --json    # one JSON object (docs/kitchen.md, docs/benchmark.md)
    python benchmarks/geometry.py --path-seeds 0-1   # fewer plans for the planned paths

Times include nothing but the call (the numba kernel is compiled — or loaded from its cache —
before; the import and first-call times are reported separately as ``import_s`` and
``first_call_s``, as every bench run pays them once)."""

from __future__ import annotations

import argparse
import json
import time

T0 = time.perf_counter()
import numpy as np  # noqa: E402

from shycobra_cli.binding import make_world, plan_task  # noqa: E402
from shycobra_cli.resources import domain_file, problem_file  # noqa: E402
from shycobra_cli.task import load_task  # noqa: E402
from shycobra_cli.worlds.kitchen.agreement import measure, path_agreement  # noqa: E402
from shycobra_cli.worlds.kitchen.validation import validate  # noqa: E402
from shycobra_cli.worlds.kitchen.world import KitchenWorld  # noqa: E402

IMPORT_S = time.perf_counter() - T0


def per_config_us(fn, n: int, seconds: float = 0.3) -> float:
    start, calls = time.perf_counter(), 0
    while time.perf_counter() - start < seconds or calls == 0:
        fn()
        calls += 1
    return (time.perf_counter() - start) / calls / n * 1e6


TASKS = ("cook", "retrieve", "serve-meal", "wash")
ALGORITHMS = ("shycobra", "ss-replan")


def planned_path_agreement(seeds: list[int]):
    """Every packaged kitchen task planned at each seed by both algorithms (a fresh world a
    plan, as ``shycobra plan`` has; no repair: the bindings as first planned), each plan's
    motions replayed in physics and measured by the batched model."""
    rows, plans = [], 0
    for name in TASKS:
        task = load_task(domain_file("kitchen"), problem_file("kitchen", name))
        for algorithm in ALGORITHMS:
            for seed in seeds:
                world = make_world(task)
                plan = plan_task(task, seed=seed, algorithm=algorithm, world=world, validate=False)
                if plan.inference is None:
                    continue
                motions = []
                validate(world, task, plan, on_motion=motions.append)
                rows.extend(path_agreement(world, motions))
                plans += 1
    merged = {}
    for r in rows:
        m = merged.setdefault(r.held, [0, 0, 0, 0, -np.inf])
        m[0] += r.checked
        m[1] += r.near_contact
        m[2] += r.false_free
        m[3] += r.false_collision
        m[4] = max(m[4], r.worst_under)
    return plans, merged


def _seeds(text: str) -> list[int]:
    if "-" in text:
        low, high = (int(s) for s in text.split("-"))
        return list(range(low, high + 1))
    return [int(s) for s in text.split(",") if s.strip()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--configs", type=int, default=2000, help="per station state")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--path-seeds", default="0-9", help="plan seeds for the planned paths (A-B or a,b)"
    )
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    world = KitchenWorld.create()
    arm = world.arm
    start = time.perf_counter()
    arm.penetration(arm.home[None], "cabinet")
    first_call_s = time.perf_counter() - start
    sizes = (1, 10, 100, 1000, 10_000)
    rows = {}
    for n in sizes:
        q = rng.uniform(arm.lower, arm.upper, (n, arm.dof))
        paths = rng.uniform(arm.lower, arm.upper, (max(1, n // 25), 25, arm.dof))
        rows[n] = {
            "fk_us": per_config_us(lambda q=q: arm.chain.forward(q), n),
            "collision_us": per_config_us(lambda q=q: arm.penetration(q, "cabinet"), n),
            "path_state_us": per_config_us(
                lambda p=paths: arm.penetration(p, "cabinet"), paths.shape[0] * 25
            ),
        }
    q = rng.uniform(arm.lower, arm.upper, (1000, arm.dof))
    world.at_station("cabinet")
    start = time.perf_counter()
    for qi in q:
        world.penetration_at(qi)
    pybullet_us = (time.perf_counter() - start) / len(q) * 1e6
    # IK on reachable targets: the hands of clear random postures at the cabinet
    candidates = rng.uniform(arm.lower, arm.upper, (1000, arm.dof))
    clear = candidates[arm.penetration(candidates, "cabinet") == 0.0][:100]
    target = arm.tcp(clear, "cabinet")
    start = time.perf_counter()
    _, error = arm.inverse(*target, "cabinet", rng, restarts=4, clear_of=None)
    ik_ms = (time.perf_counter() - start) / len(clear) * 1e3
    agreement = measure(world, rng, args.configs)
    agreement += measure(world, rng, args.configs // 2, held="pear", path_states=12)
    checked = sum(a.checked for a in agreement)
    plans, paths = planned_path_agreement(_seeds(args.path_seeds))
    path_checked = sum(m[0] for m in paths.values())
    out = {
        "import_s": IMPORT_S,
        "first_call_s": first_call_s,
        "fk_us": rows[1000]["fk_us"],
        "collision_us": rows[1000]["collision_us"],
        "path_state_us": rows[1000]["path_state_us"],
        "pybullet_collision_us": pybullet_us,
        "ik_ms": ik_ms,
        "ik_success": float(np.mean(error < 0.002)),
        "false_free": sum(a.false_free for a in agreement) / checked,
        "false_collision": sum(a.false_collision for a in agreement) / checked,
        "agreement_checked": checked,
        "path_false_free": sum(m[2] for m in paths.values()) / max(path_checked, 1),
        "path_false_collision": sum(m[3] for m in paths.values()) / max(path_checked, 1),
        "path_states_checked": path_checked,
        "path_near_contact": sum(m[1] for m in paths.values()),
        "path_worst_under_mm": 1000 * max(m[4] for m in paths.values()),
        "path_plans": plans,
        "path_by_held": {
            k: {
                "checked": m[0],
                "near_contact": m[1],
                "false_free": m[2],
                "false_collision": m[3],
                "worst_under_mm": round(1000 * m[4], 2),
            }
            for k, m in paths.items()
        },
    }
    if args.json:
        print(json.dumps(out))
        return
    print(f"{'N':>7} {'fk µs':>8} {'collision µs':>13} {'path state µs':>14}")
    for n, r in rows.items():
        print(f"{n:>7} {r['fk_us']:8.2f} {r['collision_us']:13.2f} {r['path_state_us']:14.2f}")
    print(f"PyBullet, one configuration at a time: {pybullet_us:.1f} µs")
    print(f"IK: {ik_ms:.2f} ms a solution (batch of {len(clear)}), {out['ik_success']:.0%} ≤ 2 mm")
    print(f"{'station':>8} {'drawer':>8} {'held':>5} {'checked':>8} {'PyBullet hit':>12} "
          f"{'false-free':>10} {'false-coll':>10}")  # fmt: skip
    for a in agreement:
        print(
            f"{a.station:>8} {a.drawer or '-':>8} {a.held or '-':>5} {a.checked:8d} "
            f"{a.colliding / a.checked:12.1%} {a.false_free_rate:10.2%} "
            f"{a.false_collision_rate:10.2%}"
        )
    print(f"planned paths ({plans} plans): {'held':>14} {'states':>7} {'near':>6} "
          f"{'false-free':>10} {'false-coll':>10} {'worst under mm':>14}")  # fmt: skip
    for k, m in paths.items():
        print(f"{'':>22} {k:>14} {m[0]:7d} {m[1]:6d} {m[2] / m[0]:10.2%} "
              f"{m[3] / m[0]:10.2%} {1000 * m[4]:14.1f}")  # fmt: skip
    print(f"import {IMPORT_S:.2f} s, first call (compile or cache load) {first_call_s:.2f} s")


if __name__ == "__main__":
    main()

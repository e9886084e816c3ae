"""Every packaged kitchen task, seeds 0-9, both algorithms: is each plan solved and valid in
the physics replay, how many repairs did that take, how long did the plan take.

    python benchmarks/packaged_validity.py                 # the 80-plan matrix, a table
    python benchmarks/packaged_validity.py --json          # one JSON object instead
    python benchmarks/packaged_validity.py --tasks cook --seeds 3,8 --algorithms shycobra
    python benchmarks/packaged_validity.py --seeds 0-2 --plan-flag=--no-forward-pass

``--plan-flag`` (repeatable) passes a flag on to every ``plan`` (an ablation). The table ends
with each task's and algorithm's median ``timing.total`` and median binding time (SHY-COBRA:
generators + PMPNBP + decoding; SS-Replan*: its sampling), and the ratio of the medians.

Each plan is one ``shycobra plan DOMAIN PROBLEM --seed S [--algorithm A] --json`` process, as
a user runs it, one after another (the plans are not run in parallel: their times are what
one plan costs). ``status`` is the plan's; ``repairs`` how many times the physics replay
refused the binding and the planner rebound it with that finding (``--json``'s
``repairs``; ``refused``: what it refused); ``total_s`` the plan's own ``timing.total``."""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOMAIN = ROOT / "domains" / "kitchen" / "domain.pddl"
TASKS = ("cook", "retrieve", "serve-meal", "wash")
ALGORITHMS = ("shycobra", "ss-replan")


BINDING = ("generators", "warm_start", "pmpnbp", "decode", "sampling")  # timing's binding stages


def run_plan(
    task: str, seed: int, algorithm: str, time_limit: float | None, flags: tuple[str, ...] = ()
) -> dict:
    """One plan in its own process: its status, repairs, total and binding time, first issue."""
    problem = ROOT / "problems" / "kitchen" / f"{task}.pddl"
    cmd = [sys.executable, "-m", "shycobra_cli", "plan", str(DOMAIN), str(problem)]
    cmd += ["--seed", str(seed), "--algorithm", algorithm, "--json"]
    if time_limit is not None:
        cmd += ["--time-limit", str(time_limit)]
    cmd += list(flags)
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    row = {"task": task, "seed": seed, "algorithm": algorithm, "exit": done.returncode}
    try:
        plan = json.loads(done.stdout)
    except json.JSONDecodeError:
        tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return {
            **row,
            "status": "error",
            "repairs": None,
            "total_s": None,
            "binding_s": None,
            "issue": tail,
            "refused": [],
        }
    issues = (plan.get("validation") or {}).get("issues") or []
    return {
        **row,
        "status": plan.get("status", "error"),
        "repairs": plan.get("repairs", 0),
        "total_s": (plan.get("timing") or {}).get("total"),
        "binding_s": sum((plan.get("timing") or {}).get(k, 0.0) for k in BINDING),
        "issue": issues[0] if issues else "",
        "refused": plan.get("refused", []),
    }


def _csv(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default=",".join(TASKS))
    parser.add_argument("--seeds", default="0-9", help="a range A-B or a list 0,3,8")
    parser.add_argument("--algorithms", default=",".join(ALGORITHMS))
    parser.add_argument("--time-limit", type=float, default=None, help="plan's --time-limit")
    parser.add_argument("--json", action="store_true", help="one JSON object, no table")
    parser.add_argument(
        "--plan-flag", action="append", default=[], help="a flag passed on to every plan"
    )
    args = parser.parse_args()
    if "-" in args.seeds:
        low, high = (int(s) for s in args.seeds.split("-"))
        seeds = list(range(low, high + 1))
    else:
        seeds = [int(s) for s in _csv(args.seeds)]
    rows = []
    if not args.json:
        print(f"{'task':<11} {'algorithm':<10} {'seed':>4} {'status':<9} {'repairs':>7} "
              f"{'total s':>8}  first issue (or what the repairs refused)")  # fmt: skip
    for task in _csv(args.tasks):
        for algorithm in _csv(args.algorithms):
            for seed in seeds:
                row = run_plan(task, seed, algorithm, args.time_limit, tuple(args.plan_flag))
                rows.append(row)
                if not args.json:
                    total = "-" if row["total_s"] is None else f"{row['total_s']:.1f}"
                    print(
                        f"{task:<11} {algorithm:<10} {seed:>4} {row['status']:<9} "
                        f"{row['repairs'] if row['repairs'] is not None else '-':>7} "
                        f"{total:>8}  {row['issue'] or '; '.join(row['refused'])}",
                        flush=True,
                    )
    valid = sum(r["status"] == "solved" for r in rows)
    repairs = sum(r["repairs"] or 0 for r in rows)
    summary = {
        "plans": len(rows),
        "valid": valid,
        "repairs": repairs,
        "flags": args.plan_flag,
        "medians": medians(rows),
        "rows": rows,
    }
    if args.json:
        print(json.dumps(summary))
        return
    print(f"{valid}/{len(rows)} plans solved and physics-valid, {repairs} repairs in all")
    print(f"{'task':<11} {'algorithm':<10} {'solved':>6} {'median total s':>14} {'binding s':>9}")
    for m in summary["medians"]:
        print(
            f"{m['task']:<11} {m['algorithm']:<10} {m['solved']:>6} {m['total_s']:>14.2f} "
            f"{m['binding_s']:>9.2f}"
        )


def medians(rows: list[dict]) -> list[dict]:
    """Per task and algorithm: plans solved, the median total and binding seconds."""
    out = []
    for key in sorted({(r["task"], r["algorithm"]) for r in rows}):
        group = [r for r in rows if (r["task"], r["algorithm"]) == key]
        timed = [r for r in group if r["total_s"] is not None]
        out.append(
            {
                "task": key[0],
                "algorithm": key[1],
                "solved": f"{sum(r['status'] == 'solved' for r in group)}/{len(group)}",
                "total_s": statistics.median(r["total_s"] for r in timed)
                if timed
                else float("nan"),
                "binding_s": (
                    statistics.median(r["binding_s"] for r in timed) if timed else float("nan")
                ),
            }
        )
    return out


if __name__ == "__main__":
    main()

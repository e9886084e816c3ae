"""Regenerate the tables of docs/results/: each is one ``shycobra bench`` preset, written to
``docs/results/NAME.csv`` (with NAME.summary.csv and NAME.paired.csv beside it, and a plot
for the sweeps). Every row carries the commit and the command that made it.

    python benchmarks/results.py [--only NAME,…] [--jobs 2] [--resume] [--seed 0]
                                 [--problems 12] [--out-dir docs/results] [--dry-run]

``--resume`` keeps the rows a table already has for the same flags and runs the rest, so a
regeneration that was stopped goes on where it was. ``--dry-run`` prints the commands and
how many runs each makes, and runs nothing. A full regeneration is 840 runs at 12 problems,
several hours on two cores (3-40 s a run by task and noise); ``--only`` picks tables. The
benches run from the repository's root, so the commands in the rows name relative paths.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TASKS = "retrieve,wash,cook,serve-meal"


@dataclass(frozen=True)
class Preset:
    """One table: what it shows and the bench flags that make it."""

    name: str
    shows: str
    flags: tuple[str, ...]
    runs_a_problem: int  # runs for each of --problems (tasks x levels x algorithms)
    plot: bool = False


PRESETS = (
    Preset(
        "table1-defaults",
        "Table I at the default noise (δp 3 mm, δc 1 mrad), both algorithms",
        ("--tasks", TASKS),
        8,
    ),
    Preset(
        "table1-dc10",
        "Table I under joint noise (δc 10 mrad, δp 1 mm), both algorithms",
        ("--tasks", TASKS, "--joint-noise", "0.010", "--pose-noise", "0.001"),
        8,
    ),
    Preset(
        "table1-dp8",
        "Table I under a depth camera's noise (δp 8 mm, 3x along the ray), both algorithms",
        ("--tasks", TASKS, "--pose-noise", "0.008", "--ray-ratio", "3"),
        8,
    ),
    Preset(
        "ablation-J",
        "SHY-COBRA with J = 1 and J = 100 sub-samples at δc 10 mrad (J = 16 is table1-dc10)",
        (
            "--tasks",
            TASKS,
            "--joint-noise",
            "0.010",
            "--pose-noise",
            "0.001",
            "--algorithms",
            "shycobra",
            "--sweep",
            "subsamples=1,100",
        ),
        8,
    ),
    Preset(
        "ablation-serve-persource",
        "SHY-COBRA on serve-meal at the defaults with the picks' sampled weights (per-source)",
        ("--tasks", "serve-meal", "--algorithms", "shycobra", "--subsample-weights", "per-source"),
        1,
    ),
    Preset(
        "ablation-serve-j1",
        "SHY-COBRA on serve-meal at the defaults with J = 1 sub-sample",
        ("--tasks", "serve-meal", "--algorithms", "shycobra", "--subsamples", "1"),
        1,
    ),
    Preset(
        "sweep-joint",
        "Fig. 7: joint noise δc 1-15 mrad (δp 1 mm), retrieve and wash, both algorithms",
        (
            "--tasks",
            "retrieve,wash",
            "--pose-noise",
            "0.001",
            "--sweep",
            "joint-noise=0.001,0.004,0.007,0.010,0.015",
        ),
        20,
        plot=True,
    ),
    Preset(
        "sweep-camera",
        "Fig. 7: a depth camera's noise δp 1-8 mm, 3x along the ray (δc 1 mrad), retrieve and wash",
        (
            "--tasks",
            "retrieve,wash",
            "--ray-ratio",
            "3",
            "--sweep",
            "pose-noise=0.001,0.002,0.004,0.008",
        ),
        16,
        plot=True,
    ),
)


def command(preset: Preset, out_dir: Path, args: argparse.Namespace) -> list[str]:
    """The bench command of ``preset``, as an argument list."""
    out = out_dir / f"{preset.name}.csv"
    if out.is_absolute() and out.is_relative_to(ROOT):
        out = out.relative_to(ROOT)
    cmd = ["shycobra", "bench", *preset.flags, "--problems", str(args.problems)]
    cmd += ["--seed", str(args.seed), "--jobs", str(args.jobs), "--out", str(out)]
    if preset.plot:
        cmd += ["--plot", str(out.with_suffix(".png"))]
    if args.resume:
        cmd.append("--resume")
    return cmd


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    names = [p.name for p in PRESETS]
    parser.add_argument("--only", default=",".join(names), help="tables, comma-separated")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--problems", type=int, default=12)
    parser.add_argument("--out-dir", type=Path, default=ROOT / "docs" / "results")
    parser.add_argument("--dry-run", action="store_true")
    args = parser.parse_args(argv)
    args.out_dir = args.out_dir.resolve()
    chosen = [n.strip() for n in args.only.split(",") if n.strip()]
    unknown = [n for n in chosen if n not in names]
    if unknown:
        parser.error(f"unknown table {', '.join(unknown)}; choose from {', '.join(names)}")
    if args.jobs < 1 or args.problems < 1:
        parser.error("--jobs and --problems must be at least 1")
    shycobra = shutil.which("shycobra")
    if shycobra is None and not args.dry_run:
        parser.error("shycobra is not on PATH: pip install . first")
    for preset in (p for p in PRESETS if p.name in chosen):
        cmd = command(preset, args.out_dir, args)
        runs = preset.runs_a_problem * args.problems
        print(f"{preset.name} ({runs} runs): {preset.shows}\n  {' '.join(cmd)}", flush=True)
        if args.dry_run:
            continue
        done = subprocess.run([shycobra, *cmd[1:]], cwd=ROOT, check=False)
        if done.returncode != 0:
            print(f"{preset.name}: bench exited {done.returncode}", file=sys.stderr)
            return done.returncode
    return 0


if __name__ == "__main__":
    sys.exit(main())

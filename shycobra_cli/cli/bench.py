"""``shycobra bench``: the paper's experiments (Table I, the noise sweep) as CSV tables."""

from __future__ import annotations

import time
from pathlib import Path

import click
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from ..bench.executors import run_dask, run_local
from ..bench.interrupt import Interruption
from ..bench.outputs import require_own_csv
from ..bench.plot import plot_sweep, pyplot
from ..bench.problems import TASKS
from ..bench.provenance import command_line, source_commit
from ..bench.runs import COLUMNS, LATER, plan_runs, require_memory, row_key, typed_row
from ..bench.summary import (
    PAIRED_COLUMNS,
    SUMMARY_COLUMNS,
    SUMMARY_LATER,
    RowLog,
    paired,
    read_csv,
    summarize,
    summary_path,
    write_csv,
)
from ..binding import ALGORITHMS
from ..errors import InputError, Interrupted
from ..video import FORMATS, require_encoder
from ..worlds.robots.registry import DEFAULT, robot
from .bench_tables import paired_tables, summary_table
from .budgets import deadline_looks, max_memory_option, memory_budget
from .common import (
    budget_options,
    noise_options,
    record_format_options,
    sampling_options,
)
from .robots import robot_option

SWEEPABLE = {
    "pose-noise": "pose_noise",
    "joint-noise": "joint_noise",
    "ray-ratio": "ray_ratio",
    "subsamples": "subsamples",
}


def _names(allowed, option: str):
    def parse(ctx, param, value: str):
        names = [v.strip() for v in value.split(",") if v.strip()]
        unknown = [n for n in names if n not in allowed]
        if unknown or not names:
            raise click.BadParameter(
                f"unknown {', '.join(unknown) or '(none given)'}; choose from {', '.join(allowed)}",
                param_hint=option,
            )
        return names

    return parse


def _sweep(ctx, param, values):
    grid = {}
    for value in values:
        name, _, numbers = value.partition("=")
        if name not in SWEEPABLE:
            raise click.BadParameter(
                f"expected {'=V1,V2,… or '.join(SWEEPABLE)}=…, got {value!r}",
                param_hint="--sweep",
            )
        try:
            levels = [float(v) for v in numbers.split(",") if v.strip()]
        except ValueError:
            levels = []
        if name == "subsamples":
            good = all(v >= 1 and v == int(v) for v in levels)
            want = "whole numbers >= 1"
        elif name == "ray-ratio":
            good, want = all(v > 0 for v in levels), "numbers > 0"
        else:
            good, want = all(v >= 0 for v in levels), "non-negative numbers"
        if not levels or not good:
            raise click.BadParameter(
                f"{name}: expected {want} separated by commas, got {numbers!r}",
                param_hint="--sweep",
            )
        grid[SWEEPABLE[name]] = [int(v) for v in levels] if name == "subsamples" else levels
    return grid


@click.command("bench")
@click.option(
    "--tasks",
    default=",".join(TASKS),
    show_default=True,
    callback=_names(TASKS, "--tasks"),
    help="Kitchen tasks, comma-separated.",
)
@click.option(
    "--problems",
    type=click.IntRange(min=1),
    default=12,
    show_default=True,
    help="Random problems per task (shycobra generate).",
)
@click.option(
    "--algorithms",
    "--algorithm",
    default="shycobra,ss-replan",
    show_default=True,
    callback=_names(tuple(ALGORITHMS), "--algorithms"),
    help="Algorithms, comma-separated.",
)
@click.option(
    "--sweep",
    multiple=True,
    callback=_sweep,
    metavar="NOISE=V1,V2,…",
    help="Run every level of pose-noise, joint-noise, ray-ratio or subsamples (overrides "
    "the flag); repeatable.",
)
@click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Seeds every problem and run (docs/benchmark.md).",
)
@budget_options
@click.option(
    "--jobs",
    "-j",
    type=click.IntRange(min=1),
    default=1,
    show_default=True,
    help="Runs in parallel (one process each).",
)
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    help="Send the runs to this Dask scheduler (tcp://host:8786) instead of local processes.",
)
@click.option(
    "--out",
    type=click.Path(dir_okay=False),
    default="results.csv",
    show_default=True,
    help="Rows CSV; the summary goes beside it as NAME.summary.csv, the paired comparison "
    "of the algorithms as NAME.paired.csv.",
)
@click.option(
    "--resume",
    is_flag=True,
    help="Keep the rows of --out that this bench would run (same flags) and run the rest.",
)
@click.option("--plot", "plot_file", type=click.Path(dir_okay=False), help="Sweep plot (PNG).")
@click.option(
    "--record-failures",
    "record_dir",
    type=click.Path(file_okay=False),
    help="Write a video of every run that fails or makes an error to this directory, named "
    "after its CSV key (the CSV's recording column has the path).",
)
@click.option(
    "--record-format",
    type=click.Choice([f.lstrip(".") for f in FORMATS]),
    default="gif",
    show_default=True,
    help="Format of those videos (mp4: pip install 'shycobra[video]').",
)
@record_format_options
@max_memory_option(" With --jobs N each of the N runs at once has 1/N of it.")
@noise_options
@sampling_options
@robot_option
def bench_command(
    tasks,
    problems,
    algorithms,
    pose_noise,
    joint_noise,
    ray_ratio,
    camera,
    sweep,
    samples,
    iterations,
    subsamples,
    subsample_weights,
    seed,
    max_steps,
    time_budget,
    jobs,
    scheduler,
    out,
    resume,
    plot_file,
    record_dir,
    record_format,
    record_size,
    record_fps,
    record_frames,
    max_memory,
    robot_name,
):
    """Simulate PROBLEMS random problems of each task with each algorithm on the same
    problems, seeds and noise; write one CSV row per run, the paper's Table I (mean ± standard
    error of planning time and execution errors per task and algorithm) and the algorithms'
    paired difference in errors on the same problems."""
    if plot_file and not sweep:
        raise click.UsageError("--plot draws a --sweep; give one")
    robot_name = robot(robot_name or DEFAULT).name  # an unknown one: exit 2, before any run
    out_path = Path(out)
    # a user's file is never overwritten: --out and its summary are a bench's own, or new
    require_own_csv(out_path, COLUMNS, LATER, "a bench CSV")
    require_own_csv(summary_path(out_path), SUMMARY_COLUMNS, SUMMARY_LATER, "a bench summary")
    paired_path = summary_path(out_path, "paired")
    require_own_csv(paired_path, PAIRED_COLUMNS, (), "a bench's paired comparison")
    if plot_file:
        pyplot()  # matplotlib is an extra: say so before the runs, not after
    videos = {}
    if record_dir:  # the video libraries are an extra too
        folder = Path(record_dir).resolve()
        folder.mkdir(parents=True, exist_ok=True)
        require_encoder(folder / f"run.{record_format}")
        videos = dict(
            record_dir=str(folder),
            record_format=record_format,
            record_width=record_size[0],
            record_height=record_size[1],
            record_fps=record_fps,
            record_frames=record_frames,
        )
    specs = plan_runs(
        tasks,
        problems,
        algorithms,
        sweep.get("pose_noise", [pose_noise]),
        sweep.get("joint_noise", [joint_noise]),
        samples,
        iterations,
        seed,
        subsamples=sweep.get("subsamples", [subsamples]),
        ray_ratios=sweep.get("ray_ratio", [ray_ratio]),
        camera=camera,
        weights=subsample_weights,
        max_steps=max_steps,
        time_budget_s=time_budget,
        robot=robot_name,
        commit=source_commit(),
        command=command_line(),
        deadline_looks=deadline_looks(),
        **_memory_limits(max_memory, 1 if scheduler else jobs),
        **videos,
    )
    kept = _kept_rows(out_path) if resume else {}
    keys = [row_key(s) for s in specs]
    todo = [s for s, key in zip(specs, keys) if key not in kept]
    for task in dict.fromkeys(s.task for s in todo):  # before any run: one plan a task
        require_memory(next(s for s in todo if s.task == task))
    err = Console(stderr=True)
    if kept:
        err.print(
            f"resuming {out_path}: {len(specs) - len(todo)} of {len(specs)} runs kept",
            soft_wrap=True,
        )
    t0 = time.perf_counter()
    with (
        RowLog(out_path, COLUMNS, [kept[key] for key in keys if key in kept]) as log,
        Progress(
            TextColumn("[bold]bench[/]"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("{task.description}"),
            console=err,
        ) as progress,
    ):
        bar = progress.add_task("", total=len(todo))

        def done(spec, row):
            log.add(row)
            verdict = "ok" if row["success"] else "failed"
            progress.update(
                bar,
                advance=1,
                description=f"{spec.task} #{spec.problem} {spec.algorithm}: {verdict}",
            )

        interruption = Interruption(lambda line: err.print(line, soft_wrap=True), bool(scheduler))
        with interruption.handling():
            if scheduler:
                ran = run_dask(todo, scheduler, done, interruption)
            else:
                ran = run_local(todo, jobs, done, interruption)
    if interruption.presses:
        finished = sum(row is not None for row in ran)
        raise Interrupted(
            f"interrupted: {finished} of the {len(todo)} runs to do finished; every finished "
            f"row is in {out_path} (--resume runs the rest)"
        )
    ran_by_key = {row_key(s): row for s, row in zip(todo, ran)}
    rows = [kept.get(key) or ran_by_key[key] for key in keys]
    write_csv(out_path, rows, COLUMNS)  # in the runs' order, not the order they finished
    summary = summarize(rows)
    write_csv(summary_path(out_path), summary, SUMMARY_COLUMNS)
    pairs = paired(rows)
    write_csv(summary_path(out_path, "paired"), pairs, PAIRED_COLUMNS)
    title = f"shycobra bench — {len(rows)} runs, {time.perf_counter() - t0:.0f} s"
    Console().print(summary_table(summary, title))
    for table in paired_tables(pairs):
        Console().print(table)
    err.print(
        f"wrote {out_path}, {summary_path(out_path)} and {summary_path(out_path, 'paired')}",
        soft_wrap=True,
    )
    recorded = [r["recording"] for r in rows if r["recording"]]
    if record_dir:
        err.print(
            f"{len(recorded)} runs that failed or made errors recorded in {record_dir}",
            soft_wrap=True,
        )
    if plot_file:
        plot_sweep(summary, next(iter(sweep)), Path(plot_file), pairs)
        err.print(f"wrote {plot_file}", soft_wrap=True)


def _memory_limits(max_memory: str | None, runs: int) -> dict:
    """RunSpec's memory fields: each run's share of --max-memory (or of the default)."""
    budget = memory_budget(max_memory, runs)
    return {"max_memory": budget.bytes, "memory_source": budget.source}


def _kept_rows(path: Path) -> dict[tuple, dict]:
    """The rows of an earlier bench's CSV, by run (none if the file is not there)."""
    if not path.exists():
        return {}
    try:
        rows = [typed_row(r) for r in read_csv(path)]
    except (KeyError, ValueError) as err:
        raise InputError(f"{path}: not a bench CSV to resume ({err})") from err
    return {row_key(r): r for r in rows}

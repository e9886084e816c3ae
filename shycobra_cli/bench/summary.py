"""The paper's Table I from bench rows: per task and algorithm (and noise level), the mean,
standard deviation and standard error of planning time and of the number of execution errors
(N.E); and, where two algorithms ran on the same problems, their paired difference."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np

from .error_kinds import CASCADE

GROUP = ("task", "algorithm", "pose_noise", "joint_noise", "ray_ratio", "subsamples", "weights")
SUMMARY_COLUMNS = (
    *GROUP,
    "runs",
    "successes",
    "success_rate",
    "planning_time_mean_s",
    "planning_time_std_s",
    "planning_time_se_s",
    "errors_mean",
    "errors_std",
    "errors_se",
    "replans_mean",
    "cascades",  # runs with CASCADE or more errors of one kind in a row (of those recorded)
)
# summary columns added since the first benches (an older summary lacks them)
SUMMARY_LATER = (
    "ray_ratio",
    "subsamples",
    "weights",
    "planning_time_se_s",
    "errors_se",
    "cascades",
)


def summarize(rows: list[dict]) -> list[dict]:
    """One summary row per (task, algorithm, noise level, J), in first-seen order.
    Standard deviations are the sample's (ddof 1; a single run: 0), standard errors the
    standard deviation over the square root of the runs."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in GROUP), []).append(row)
    out = []
    for key, members in groups.items():
        time = np.array([float(r["planning_time_s"]) for r in members])
        errors = np.array([float(r["errors"]) for r in members])
        replans = np.array([float(r["replans"]) for r in members])
        successes = sum(_truth(r["success"]) for r in members)
        recorded = [int(r["cascade"]) for r in members if str(r.get("cascade", "")) != ""]
        ddof = 1 if len(members) > 1 else 0
        root = math.sqrt(len(members))
        out.append(
            {
                **dict(zip(GROUP, key)),
                "runs": len(members),
                "successes": successes,
                "success_rate": round(successes / len(members), 3),
                "planning_time_mean_s": round(float(time.mean()), 3),
                "planning_time_std_s": round(float(time.std(ddof=ddof)), 3),
                "planning_time_se_s": round(float(time.std(ddof=ddof)) / root, 3),
                "errors_mean": round(float(errors.mean()), 3),
                "errors_std": round(float(errors.std(ddof=ddof)), 3),
                "errors_se": round(float(errors.std(ddof=ddof)) / root, 3),
                "replans_mean": round(float(replans.mean()), 3),
                "cascades": sum(c >= CASCADE for c in recorded) if recorded else "",
            }
        )
    return out


# one level of a paired comparison: everything but the algorithm (and J, which the baseline
# does not use, so a J sweep of SHY-COBRA pairs each level with the same baseline runs)
LEVEL = ("task", "pose_noise", "joint_noise", "ray_ratio", "weights")
PROBLEM = ("problem", "problem_seed", "seed")
PAIRED_COLUMNS = (
    *LEVEL,
    "algorithm",
    "subsamples",
    "against",
    "pairs",
    "errors_diff_mean",
    "errors_diff_se",
    "fewer_errors",
    "more_errors",
    "sign_test_p",
    "successes",
    "against_successes",
    "planning_time_ratio",
)


def paired(rows: list[dict]) -> list[dict]:
    """Each algorithm against each other one on the same problems (task, noise level,
    problem and run seeds): the mean difference in errors a run (this one minus the other)
    with its standard error over the pairs, how many problems it made fewer and more errors
    on, the two-sided sign test's p over those (ties left out), both success counts, and the
    ratio of mean planning times. Empty when no problem ran under two algorithms."""
    by_level: dict[tuple, dict[tuple, dict[tuple, dict]]] = {}
    for row in rows:
        level = tuple(row[k] for k in LEVEL)
        arm = (row["algorithm"], row["subsamples"])
        by_level.setdefault(level, {}).setdefault(arm, {})[tuple(row[k] for k in PROBLEM)] = row
    out = []
    for level, arms in by_level.items():
        names = list(arms)
        count = {name: sum(n[0] == name for n in names) for name, _ in names}
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                # one algorithm at two J is a sweep, not a comparison; two algorithms pair at
                # the same J, or at any where one of them ran at one J only (the baseline,
                # which has no J, against each J of a SHY-COBRA sweep)
                if a[0] == b[0] or (a[1] != b[1] and min(count[a[0]], count[b[0]]) > 1):
                    continue
                first, second = (a, b) if a[0] != "ss-replan" else (b, a)
                common = [k for k in arms[first] if k in arms[second]]
                if not common:
                    continue
                out.append(_pair(level, first, second, arms[first], arms[second], common))
    return out


def _pair(level, first, second, rows_a, rows_b, common) -> dict:
    ea = np.array([float(rows_a[k]["errors"]) for k in common])
    eb = np.array([float(rows_b[k]["errors"]) for k in common])
    diff = ea - eb
    se = float(diff.std(ddof=1)) / math.sqrt(len(diff)) if len(diff) > 1 else 0.0
    fewer, more = int((diff < 0).sum()), int((diff > 0).sum())
    ta = np.mean([float(rows_a[k]["planning_time_s"]) for k in common])
    tb = np.mean([float(rows_b[k]["planning_time_s"]) for k in common])
    return {
        **dict(zip(LEVEL, level)),
        "algorithm": first[0],
        "subsamples": first[1],
        "against": second[0],
        "pairs": len(common),
        "errors_diff_mean": round(float(diff.mean()), 3),
        "errors_diff_se": round(se, 3),
        "fewer_errors": fewer,
        "more_errors": more,
        "sign_test_p": round(sign_test(fewer, more), 4),
        "successes": sum(_truth(rows_a[k]["success"]) for k in common),
        "against_successes": sum(_truth(rows_b[k]["success"]) for k in common),
        "planning_time_ratio": round(float(ta / tb), 3) if tb > 0 else float("nan"),
    }


def sign_test(wins: int, losses: int) -> float:
    """Two-sided exact sign test: the probability under a fair coin of a split at least as
    uneven as ``wins`` against ``losses`` (1 when there are none)."""
    n = wins + losses
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, k) for k in range(min(wins, losses) + 1)) / 2**n
    return min(1.0, 2 * tail)


def _truth(value) -> bool:
    return value is True or str(value).lower() == "true"


def write_csv(path: Path, rows: list[dict], columns) -> None:
    """The rows as a CSV at ``path``, whole or not at all: written beside it and renamed over
    it, so a write cut short (Ctrl-C) leaves the file as it was."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.partial")
    with partial.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(partial, path)


class RowLog:
    """A CSV written row by row as runs finish (flushed each time), so an interrupted bench
    keeps what it measured; ``with RowLog(path, columns, first_rows) as log: log.add(row)``.
    The first rows (a resumed bench's) are written whole first (``write_csv``)."""

    def __init__(self, path: Path, columns, rows=()) -> None:
        write_csv(path, rows, columns)
        self._handle = path.open("a", newline="")
        self._writer = csv.DictWriter(self._handle, fieldnames=list(columns))

    def add(self, row: dict) -> None:
        self._writer.writerow(row)
        self._handle.flush()

    def __enter__(self) -> RowLog:
        return self

    def __exit__(self, *exc) -> None:
        self._handle.close()


def read_csv(path: Path) -> list[dict]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def summary_path(out: Path, kind: str = "summary") -> Path:
    """``results.csv`` → ``results.summary.csv`` (or ``results.paired.csv``)."""
    return out.with_name(f"{out.stem}.{kind}{out.suffix or '.csv'}")

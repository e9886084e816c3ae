"""The paper's Table I from bench rows: per task and algorithm (and noise level), the mean ±
standard deviation of planning time and of the number of execution errors (N.E)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from .runs import CASCADE

GROUP = ("task", "algorithm", "pose_noise", "joint_noise", "ray_ratio", "subsamples", "weights")
SUMMARY_COLUMNS = (
    *GROUP,
    "runs",
    "successes",
    "success_rate",
    "planning_time_mean_s",
    "planning_time_std_s",
    "errors_mean",
    "errors_std",
    "replans_mean",
    "cascades",  # runs with CASCADE or more errors of one kind in a row (of those recorded)
)


def summarize(rows: list[dict]) -> list[dict]:
    """One summary row per (task, algorithm, noise level, J), in first-seen order.
    Standard deviations are the sample's (ddof 0 for a single run: 0)."""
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
        out.append(
            {
                **dict(zip(GROUP, key)),
                "runs": len(members),
                "successes": successes,
                "success_rate": round(successes / len(members), 3),
                "planning_time_mean_s": round(float(time.mean()), 3),
                "planning_time_std_s": round(float(time.std(ddof=ddof)), 3),
                "errors_mean": round(float(errors.mean()), 3),
                "errors_std": round(float(errors.std(ddof=ddof)), 3),
                "replans_mean": round(float(replans.mean()), 3),
                "cascades": sum(c >= CASCADE for c in recorded) if recorded else "",
            }
        )
    return out


def _truth(value) -> bool:
    return value is True or str(value).lower() == "true"


def write_csv(path: Path, rows: list[dict], columns) -> None:
    with RowLog(path, columns, rows):
        pass


class RowLog:
    """A CSV written row by row as runs finish (flushed each time), so an interrupted bench
    keeps what it measured; ``with RowLog(path, columns, first_rows) as log: log.add(row)``."""

    def __init__(self, path: Path, columns, rows=()) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self._handle = path.open("w", newline="")
        self._writer = csv.DictWriter(self._handle, fieldnames=list(columns))
        self._writer.writeheader()
        for row in rows:
            self.add(row)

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


def summary_path(out: Path) -> Path:
    """``results.csv`` → ``results.summary.csv``."""
    return out.with_name(out.stem + ".summary" + (out.suffix or ".csv"))

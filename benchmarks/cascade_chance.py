"""How many cascades independent pick misses give: for each algorithm of a bench CSV and each
pick action, the miss rate p (misses over misses plus the runs that need that pick once),
and the runs with 4 or more misses in a row that misses drawn independently at p would give
(runs × p⁴), against the runs the CSV has with such a cascade.

    python benchmarks/cascade_chance.py docs/results/table1-dc10.csv

Where the noise is drawn afresh at every motion (the joint noise), each retry of a pick is
a new draw: runs of misses at the predicted count are chance, not one binding tried again.
A pick a task needs once: from the drawer (every task), from the basin (cook, serve-meal),
from the saucepan and from the tray (serve-meal)."""

from __future__ import annotations

import argparse
import csv
from collections import Counter
from pathlib import Path

CASCADE = 4  # errors of one kind in a row that count as a cascade (the bench's)
# the kitchen tasks that pick from each place once
PICKS = {
    "pick-from-drawer": ("retrieve", "wash", "cook", "serve-meal"),
    "pick-from-basin": ("cook", "serve-meal"),
    "pick-from-saucepan": ("serve-meal",),
    "pick-from-tray": ("serve-meal",),
}


def chances(rows: list[dict]) -> list[tuple[str, str, int, int, float, float, int]]:
    """Per (algorithm, pick): misses, runs needing it, p, predicted and observed cascades."""
    out = []
    for algorithm in sorted({r["algorithm"] for r in rows}):
        mine = [r for r in rows if r["algorithm"] == algorithm]
        misses: Counter = Counter()
        cascades: Counter = Counter()
        for r in mine:
            kinds = {k: int(n) for k, n in (t.rsplit(":", 1) for t in r["error_steps"].split())}
            for kind, n in kinds.items():
                if kind.endswith("/grasp"):
                    misses[kind.split("/")[0]] += n
            if int(r["cascade"] or 0) >= CASCADE:
                cascades[max(kinds, key=kinds.get).split("/")[0]] += 1
        for pick, tasks in PICKS.items():
            runs = sum(r["task"] in tasks for r in mine)
            if not runs:
                continue
            p = misses[pick] / (misses[pick] + runs)
            out.append((algorithm, pick, misses[pick], runs, p, runs * p**CASCADE, cascades[pick]))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("csv", type=Path, help="a bench's rows (shycobra bench --out)")
    args = parser.parse_args()
    with args.csv.open(newline="") as f:
        rows = list(csv.DictReader(f))
    print("algorithm   pick                 misses  runs     p  predicted  observed")
    totals: dict[str, list[float]] = {}
    for algorithm, pick, misses, runs, p, predicted, observed in chances(rows):
        print(
            f"{algorithm:11s} {pick:19s} {misses:7d} {runs:5d} {p:5.2f} {predicted:10.2f} {observed:9d}"
        )
        total = totals.setdefault(algorithm, [0.0, 0])
        total[0] += predicted
        total[1] += observed
    for algorithm, (predicted, observed) in totals.items():
        print(f"{algorithm:11s} {'all picks':19s} {'':13s} {'':5s} {predicted:10.2f} {observed:9d}")


if __name__ == "__main__":
    main()

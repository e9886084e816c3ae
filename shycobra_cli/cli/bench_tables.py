"""The tables ``shycobra bench`` prints at its end: the summary as the paper's Table I and
the paired comparisons, in rich tables that fit an 80-column terminal."""

from __future__ import annotations

from rich import box
from rich.table import Table

from ..bench.error_kinds import CASCADE


def _table(title: str, columns) -> Table:
    """A table without side borders and with the padding collapsed, so it fits an 80-column
    terminal."""
    table = Table(
        title=title,
        box=box.SIMPLE_HEAD,
        show_edge=False,
        pad_edge=False,
        collapse_padding=True,
        padding=(0, 0),  # the columns one space apart: Table I with its cascades in 80
    )
    for column in columns:
        table.add_column(column, no_wrap=True)
    return table


def _noise(row: dict) -> tuple[str, str]:
    """δp with the ray ratio beside it where one is not 1 ("0.01×3": 3 times that along the
    ray), and δc."""
    ratio = float(row["ray_ratio"])
    pose = f"{float(row['pose_noise']):g}" + (f"×{ratio:g}" if ratio != 1.0 else "")
    return pose, f"{float(row['joint_noise']):g}"


def summary_table(summary: list[dict], title: str) -> Table:
    """The summary rows as the paper's Table I, mean ± standard error."""
    # ≥4: runs with a cascade (CASCADE or more errors of one kind in a row)
    columns = ("task", "algorithm", "δp", "δc", "J", "ok", "planning (s)", "N.E", f"≥{CASCADE}")
    table = _table(title, columns)
    for s in summary:
        table.add_row(
            s["task"],
            s["algorithm"],
            *_noise(s),
            str(s["subsamples"]),
            f"{s['successes']}/{s['runs']}",
            f"{s['planning_time_mean_s']:.1f} ± {s['planning_time_se_s']:.1f}",
            f"{s['errors_mean']:.2f} ± {s['errors_se']:.2f}",
            str(s["cascades"]),
        )
    return table


def paired_table(pairs: list[dict]) -> Table:
    """The paired comparison: errors a run, one algorithm minus the other on the same
    problems, ± its standard error; the problems with fewer / more errors, the sign test's p,
    and both success counts. The two algorithms are named in the title (each pair of them
    gets a table of its own: ``paired_tables``)."""
    first = pairs[0]
    table = _table(
        f"paired by problem: {first['algorithm']} − {first['against']}",
        ("task", "δp", "δc", "J", "ΔN.E", "fewer/more", "p", "ok"),
    )
    for s in pairs:
        table.add_row(
            s["task"],
            *_noise(s),
            str(s["subsamples"]),
            f"{s['errors_diff_mean']:+.2f} ± {s['errors_diff_se']:.2f}",
            f"{s['fewer_errors']}/{s['more_errors']}",
            f"{s['sign_test_p']:.2g}",
            f"{s['successes']}/{s['against_successes']}",
        )
    return table


def paired_tables(pairs: list[dict]) -> list[Table]:
    """One ``paired_table`` for each pair of algorithms compared."""
    by_pair: dict[tuple[str, str], list[dict]] = {}
    for s in pairs:
        by_pair.setdefault((s["algorithm"], s["against"]), []).append(s)
    return [paired_table(rows) for rows in by_pair.values()]

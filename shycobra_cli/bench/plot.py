"""The noise sweep (paper Fig. 7): planning time and execution errors against noise, one line
per task and algorithm, from the summary rows. Needs matplotlib (``pip install '.[plot]'``)."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError

MARKERS = {"shycobra": "o", "ss-replan": "s"}


def pyplot():
    """matplotlib's pyplot (headless), or a one-line error naming the extra to install; the
    bench asks before it runs anything."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise InputError("--plot needs matplotlib: pip install 'shycobra[plot]'") from err
    return plt


def bars(means: list[float], errors: list[float]) -> list[list[float]]:
    """Error bars of mean ± standard error for quantities that cannot be negative (seconds,
    errors): the lower bar stops at zero."""
    return [[min(m, s) for m, s in zip(means, errors)], list(errors)]


# a level as the axis shows it: noise in mm and mrad, so the ticks read 1, 4, 7 and not 0.001
AXES = {
    "pose_noise": ("pose noise δp (mm)", 1000.0),
    "joint_noise": ("joint noise δc (mrad)", 1000.0),
    "ray_ratio": ("perception std along the ray / across it", 1.0),
    "subsamples": ("sub-samples J", 1.0),
}


def plot_sweep(summary: list[dict], key: str, path: Path, pairs: list[dict] = ()) -> None:
    """Draw ``sweep_figure`` into the PNG ``path``."""
    plt = pyplot()
    fig = sweep_figure(summary, key, pairs)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def sweep_figure(summary: list[dict], key: str, pairs: list[dict] = ()):
    """The sweep over ``key`` (``pose_noise``, ``joint_noise``, ``ray_ratio`` or
    ``subsamples``) as a matplotlib figure: planning time and errors a run (mean ± standard
    error) against the level, one line per task and algorithm, and, given the paired
    comparison (``summary.paired``), a third panel of each task's difference in errors
    (SHY-COBRA minus the baseline on the same problems, ± its standard error)."""
    plt = pyplot()
    label, unit = AXES[key]
    panels = 3 if pairs else 2
    fig, axes = plt.subplots(1, panels, figsize=(5 * panels, 4))
    ax_time, ax_err = axes[0], axes[1]
    lines: dict[tuple[str, str], list[dict]] = {}
    for row in summary:
        lines.setdefault((row["task"], row["algorithm"]), []).append(row)
    levels: set[float] = set()
    for (task, algorithm), rows in lines.items():
        rows = sorted(rows, key=lambda r: float(r[key]))
        x = [float(r[key]) * unit for r in rows]
        levels.update(x)
        style = {
            "marker": MARKERS.get(algorithm, "^"),
            "capsize": 3,
            "label": f"{task} — {algorithm}",
        }
        for ax, mean_key, se_key in (
            (ax_time, "planning_time_mean_s", "planning_time_se_s"),
            (ax_err, "errors_mean", "errors_se"),
        ):
            means = [float(r[mean_key]) for r in rows]
            ax.errorbar(x, means, yerr=bars(means, [float(r[se_key]) for r in rows]), **style)
    ax_time.set(xlabel=label, ylabel="planning time a run (s)", title="Planning time")
    ax_err.set(xlabel=label, ylabel="execution errors a run (N.E)", title="Execution errors")
    ax_err.legend(fontsize="small")
    if pairs:
        ax_diff = axes[2]
        by_task: dict[str, list[dict]] = {}
        for row in pairs:
            by_task.setdefault(f"{row['algorithm']} − {row['against']}: {row['task']}", []).append(
                row
            )
        for name, rows in by_task.items():
            rows = sorted(rows, key=lambda r: float(r[key]))
            x = [float(r[key]) * unit for r in rows]
            ax_diff.errorbar(
                x,
                [float(r["errors_diff_mean"]) for r in rows],
                yerr=[float(r["errors_diff_se"]) for r in rows],
                marker="o",
                capsize=3,
                label=name,
            )
        ax_diff.axhline(0.0, color="black", linewidth=0.8)
        ax_diff.set(xlabel=label, ylabel="Δ errors a run, paired", title="Paired difference")
        ax_diff.legend(fontsize="small")
    for ax in axes:
        ax.set_xticks(sorted(levels))
        ax.set_xticklabels([f"{v:g}" for v in sorted(levels)], rotation=0)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig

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


def bars(means: list[float], stds: list[float]) -> list[list[float]]:
    """Error bars of mean ± std for quantities that cannot be negative (seconds, errors): the
    lower bar stops at zero."""
    return [[min(m, s) for m, s in zip(means, stds)], list(stds)]


def plot_sweep(summary: list[dict], key: str, path: Path) -> None:
    """Draw the sweep over ``key`` (``pose_noise``, ``joint_noise``, ``ray_ratio`` or
    ``subsamples``) into the PNG ``path``."""
    plt = pyplot()
    fig, (ax_time, ax_err) = plt.subplots(1, 2, figsize=(10, 4))
    lines: dict[tuple[str, str], list[dict]] = {}
    for row in summary:
        lines.setdefault((row["task"], row["algorithm"]), []).append(row)
    for (task, algorithm), rows in lines.items():
        rows = sorted(rows, key=lambda r: float(r[key]))
        x = [float(r[key]) for r in rows]
        style = {
            "marker": MARKERS.get(algorithm, "^"),
            "capsize": 3,
            "label": f"{task} — {algorithm}",
        }
        for ax, name in ((ax_time, "planning_time"), (ax_err, "errors")):
            mean_key, std_key = (
                ("planning_time_mean_s", "planning_time_std_s")
                if name == "planning_time"
                else ("errors_mean", "errors_std")
            )
            means = [float(r[mean_key]) for r in rows]
            ax.errorbar(x, means, yerr=bars(means, [float(r[std_key]) for r in rows]), **style)
    label = {
        "pose_noise": "pose noise δp (m)",
        "joint_noise": "joint noise δc (rad)",
        "ray_ratio": "perception std along the ray / across it",
        "subsamples": "sub-samples J",
    }[key]
    ax_time.set(xlabel=label, ylabel="planning time (s)", title="Planning time")
    ax_err.set(xlabel=label, ylabel="execution errors (N.E)", title="Execution errors")
    ax_err.legend(fontsize="small")
    for ax in (ax_time, ax_err):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)

"""The progress of a command as one live line on a terminal's stderr (rich): the plan, the
stage, the PMPNBP iteration and its best joint log weight, the decoding sweep, the step being
executed, and how long it has all taken. Nothing at all when stderr is not a terminal, so
``--json`` and piped output stay as they are."""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.live import Live
from rich.spinner import Spinner
from rich.table import Table
from rich.text import Text

from .. import progress

STAGES = {
    "fast_downward": "Fast Downward",
    "compile": "compiling the network",
    "generators": "generators (initial samples)",
    "binding": "binding (SS-Replan*)",
    "validation": "validating in physics",
}


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class LiveLine(progress.Reporter):
    """A ``progress.Reporter`` that renders itself (rich calls ``__rich__`` on every refresh,
    so the clocks run between events)."""

    def __init__(self) -> None:
        self.start = self.since = time.perf_counter()
        self.plan = ""  # e.g. "plan 2"
        self.what = "starting"
        self.sweeps = 0
        self.spinner = Spinner("dots", style="cyan")

    def _set(self, what: str) -> None:
        self.what, self.since, self.sweeps = what, time.perf_counter(), 0

    def stage(self, name: str, detail: str = "") -> None:
        if name == "plan":
            self.plan = detail
            self._set("planning")
        else:
            self._set(STAGES.get(name, name) + (f": {detail}" if detail else ""))

    def iteration(self, k: int, total: int, best_log_weight: float) -> None:
        self._set(f"PMPNBP iteration {k}/{total}, best joint log weight {best_log_weight:.2f}")

    def decode_sweep(self, refine: bool, total: int) -> None:
        if refine:  # not the one sweep each iteration makes
            sweeps = self.sweeps + 1
            self._set(f"decoding, sweep {sweeps}/{total}")
            self.sweeps = sweeps

    def step(self, index: int, name: str) -> None:
        self.plan = ""
        self._set(f"executing step {index}: {name}")

    def text(self) -> str:
        now = time.perf_counter()
        head = f"{self.plan}: " if self.plan else ""
        return f"{head}{self.what} · {now - self.since:.0f} s · total {now - self.start:.0f} s"

    def __rich__(self) -> Table:
        grid = Table.grid(padding=(0, 1))
        grid.add_column(no_wrap=True)
        grid.add_column(no_wrap=True, overflow="ellipsis")
        grid.add_row(self.spinner, Text(self.text(), style="dim"))
        return grid


@contextmanager
def live_progress(console: Console | None = None) -> Iterator[LiveLine | None]:
    """Show the block's progress on stderr when stderr is a terminal (else do nothing). Lines
    printed on stdout meanwhile appear above the live line when stdout is the terminal too;
    redirected, they go to their file untouched."""
    if not _isatty(sys.stderr):
        yield None
        return
    line = LiveLine()
    live = Live(
        line,
        console=console or Console(stderr=True),
        refresh_per_second=4,
        transient=True,
        redirect_stdout=_isatty(sys.stdout),
        redirect_stderr=False,
    )
    with live, progress.reporting(line):
        yield line

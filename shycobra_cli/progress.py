"""Progress of a long run, reported to whoever listens: the planning stage (Fast Downward,
compile, generators, a PMPNBP iteration with the best joint log weight so far, a decoding
sweep) and the step being executed.

The library calls the module's functions (``stage``, ``iteration``, ``decode_sweep``,
``step``); they go to the ``Reporter`` installed in a context variable, which by default does
nothing. A front end installs its own for a block::

    with progress.reporting(MyReporter()):
        simulate(task)

This module imports nothing but the standard library: the inference core calls it from its
inner loops.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar


class Reporter:
    """What a run reports as it goes; every method does nothing here (override what you
    show)."""

    def stage(self, name: str, detail: str = "") -> None:
        """A stage starts: ``fast_downward``, ``compile``, ``generators``, ``pmpnbp``,
        ``decode``, ``validation``, ``executing`` (with ``detail``: what of it)."""

    def iteration(self, k: int, total: int, best_log_weight: float) -> None:
        """PMPNBP starts iteration ``k`` of at most ``total``; the best joint log weight of
        an assignment so far (the initial samples' before the first)."""

    def decode_sweep(self, refine: bool, total: int) -> None:
        """A coordinate-ascent sweep of decoding starts (at most ``total``); ``refine``: the
        final decoding, not the one sweep each PMPNBP iteration makes."""

    def step(self, index: int, name: str) -> None:
        """A step of the plan starts executing (1-based over the whole run)."""


_SILENT = Reporter()
_CURRENT: ContextVar[Reporter] = ContextVar("shycobra_progress", default=_SILENT)


def current() -> Reporter:
    return _CURRENT.get()


@contextmanager
def reporting(reporter: Reporter) -> Iterator[Reporter]:
    """Send the progress of the block to ``reporter``."""
    token = _CURRENT.set(reporter)
    try:
        yield reporter
    finally:
        _CURRENT.reset(token)


def stage(name: str, detail: str = "") -> None:
    _CURRENT.get().stage(name, detail)


def iteration(k: int, total: int, best_log_weight: float) -> None:
    _CURRENT.get().iteration(k, total, best_log_weight)


def decode_sweep(refine: bool, total: int) -> None:
    _CURRENT.get().decode_sweep(refine, total)


def step(index: int, name: str) -> None:
    _CURRENT.get().step(index, name)

"""Watching a run: a window that shows it (``Viewing``, ``--gui``), a video of it
(``Recording``, ``--record``), and the ``Watcher`` interface through which a world's executor
lets them see each state it puts the simulation in.

A watcher only looks: it renders the state the executor made, it never steps the physics
or moves anything, so a run watched or recorded has the outcome it has unwatched.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Viewing:
    """How the window shows a run: at ``speed`` × real time (motions at the arm's speed,
    physics at its own clock), and held open at the end until it is closed."""

    speed: float = 1.0
    keep_open: bool = True


@dataclass(frozen=True)
class Recording:
    """A video of the run: ``path`` (.gif or .mp4) at ``width`` × ``height`` and ``fps``;
    ``motion_frames`` frames per arm motion, ``contact_frames`` per physics phase of a pick
    or a placement (the fingers closing, the lift, the settling after a release); each plan
    and each step's end held ``hold_s`` seconds (the end of the run twice as long)."""

    path: Path
    width: int = 480
    height: int = 360
    fps: float = 10.0
    motion_frames: int = 4
    contact_frames: int = 4
    hold_s: float = 0.8

    def __post_init__(self) -> None:
        object.__setattr__(self, "path", Path(self.path))


def spread(count: int, frames: int) -> frozenset[int]:
    """The indices (0-based, of ``count``) at which ``frames`` frames are taken, evenly spread
    and ending at the last: all of them when there are fewer."""
    if count <= 0 or frames <= 0:
        return frozenset()
    if frames >= count:
        return frozenset(range(count))
    return frozenset(int(np.ceil((j + 1) * count / frames)) - 1 for j in range(frames))


class Watcher:
    """What a world's executor tells its watchers, and what the run tells them; every method
    does nothing here."""

    def event(self, kind: str, record) -> None:
        """The run's events: ``"plan"`` (a ReplanRecord), ``"step"`` (a StepRecord, after the
        step)."""

    def begin(self, index: int, name: str) -> None:
        """Step ``index`` (1-based over the run) starts executing."""

    def station(self, name: str) -> None:
        """The base now stands at station ``name``."""

    def motion(self, q: np.ndarray, index: int, count: int) -> None:
        """The arm is at state ``index`` of ``count`` of a motion (configuration ``q``)."""

    def physics(self, phase: str, index: int, count: int) -> None:
        """Physics step ``index`` of ``count`` of a phase (``grasp``, ``lift``,
        ``settle``) has run."""

    def settled(self) -> None:
        """The step is over; the simulation is in the true state."""

    def finish(self, report) -> None:
        """The run is over (``report``: its SimulationReport)."""

"""A video of a run in the kitchen (``--record``): frames rendered by PyBullet's software
renderer from the state the executor put the simulation in (no display needed, nothing
stepped), through the camera framing the station the robot works at, each captioned with
the step, its outcome and the replan count.

Frames: one per plan (held), ``motion_frames`` along each arm motion, ``contact_frames``
along each physics phase of a pick or a placement, one at the end of each step (held), and
one at the end of the run (held twice as long). A step's frames are captioned when its
outcome is known.
"""

from __future__ import annotations

import numpy as np

from ...execution.watching import Recording, Watcher, spread
from ...video import Caption, VideoWriter, captioned
from .camera import render, station_camera


class FrameRecorder(Watcher):
    def __init__(self, client: int, stations, station: str, recording: Recording) -> None:
        self.client, self.stations, self.cfg = client, stations, recording
        self.writer = VideoWriter(recording.path, recording.fps)
        self.camera = station_camera(stations[station])
        self.plans = 0
        self.clock = 0.0  # s of video so far
        self.title = ""
        self.pending: list[np.ndarray] = []  # the current step's frames, not yet captioned
        self.end: np.ndarray | None = None

    def _frame(self) -> np.ndarray:
        return render(self.client, self.camera, self.cfg.width, self.cfg.height)

    def _add(self, frame: np.ndarray, caption: Caption, seconds: float) -> None:
        decimals = 1 if self.cfg.fps <= 10 else 2
        right = f"replans {max(0, self.plans - 1)} · {self.clock:.{decimals}f} s"
        caption = Caption(caption.title, caption.outcome, caption.kind, right)
        self.writer.add(captioned(frame, caption), seconds)
        self.clock += seconds

    def _flush(self, outcome: str, kind: str) -> None:
        """The current step's frames, captioned with its outcome, then its end (held)."""
        caption = Caption(self.title, outcome, kind)
        for frame in self.pending:
            self._add(frame, caption, 1.0 / self.cfg.fps)
        if self.end is not None:
            self._add(self.end, caption, self.cfg.hold_s)
        self.pending, self.end = [], None

    # ------------------------------------------------------------ Watcher
    def event(self, kind: str, record) -> None:
        if kind == "plan":
            self.plans += 1
            status = record.status if record.plan_length else "no plan"
            title = f"plan {self.plans}: {record.plan_length} steps, {status}"
            if record.after_step:
                title += f" (after step {record.after_step})"
            title += f", {record.planning_time_s:.1f} s"
            outcome = "" if record.after_step == 0 else f"replanned: {record.reason}"
            tint = "error" if status in ("unsolvable", "no plan") else "unexpected"
            self._add(
                self._frame(), Caption(title, outcome, tint if outcome else ""), self.cfg.hold_s
            )
        elif kind == "step":
            detail = f"{record.outcome}: {record.detail}" if record.detail else record.outcome
            self._flush(detail, record.outcome)

    def begin(self, index: int, name: str) -> None:
        self.title, self.pending, self.end = f"step {index} {name}", [], None

    def station(self, name: str) -> None:
        self.camera = station_camera(self.stations[name])

    def motion(self, q: np.ndarray, index: int, count: int) -> None:
        if index in spread(count, self.cfg.motion_frames):
            self.pending.append(self._frame())

    def physics(self, phase: str, index: int, count: int) -> None:
        if index in spread(count, self.cfg.contact_frames):
            self.pending.append(self._frame())

    def settled(self) -> None:
        self.end = self._frame()

    def finish(self, report) -> None:
        if self.pending or self.end is not None:  # a step the run did not see the end of
            self._flush("interrupted", "error")
        if report is None:
            caption = Caption("the run stopped", "interrupted", "error")
        else:
            verdict = "success" if report.success else "failure"
            caption = Caption(
                f"{verdict}: {report.reason}",
                f"{len(report.steps)} steps, {report.errors} errors, {report.replans} replans",
                "ok" if report.success else "error",
            )
        self._add(self._frame(), caption, 2 * self.cfg.hold_s)
        self.writer.close()

"""The PyBullet window of a run worth watching (``--gui``): the debug panels off, the camera
framing the station the robot works at and panning to the next when the base moves, motions
paced in real time (× ``Viewing.speed``), nothing drawn while the robot plans (rendering is
off between steps: planning moves the arm through thousands of configurations), and the
window held open at the end until it is closed; then it is disconnected (quietly: PyBullet
prints as its window goes)."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from ...execution.watching import Viewing, Watcher
from .bullet import pb, quiet_stdout
from .camera import Camera, station_camera

JOINT_SPEED = 1.0  # rad/s of the fastest joint along a shown motion
PHYSICS_DT = 1 / 240  # s of one physics step (PyBullet's default)
DISPLAY_HZ = 60.0  # arm states shown per second along a motion (interpolated)
PAN_S = 1.0  # s the camera takes to the next station
MAX_LAG = 0.25  # s behind the clock before pacing gives up catching up
FIRST_FRAME_S = 0.5  # s the window draws before it is frozen for the first plan
PANELS = ("COV_ENABLE_GUI", "COV_ENABLE_RGB_BUFFER_PREVIEW", "COV_ENABLE_DEPTH_BUFFER_PREVIEW")
PANELS += ("COV_ENABLE_SEGMENTATION_MARK_PREVIEW",)


class Pacer:
    """Sleeps so that wall time follows a clock advanced by simulated seconds / speed
    (``now`` and ``sleep``: the wall clock and how to wait on it)."""

    def __init__(
        self,
        speed: float,
        now: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        self.speed, self.now, self.sleep = speed, now, sleep
        self.restart()

    def restart(self) -> None:
        self.start, self.clock = self.now(), 0.0

    def advance(self, seconds: float) -> None:
        self.clock += seconds / self.speed
        lag = self.start + self.clock - self.now()
        if lag > 0:
            self.sleep(lag)
        elif lag < -MAX_LAG:  # rendering is slower than the clock: do not race to catch up
            self.restart()


def connected(client: int) -> bool:
    try:
        return bool(pb.getConnectionInfo(client)["isConnected"])
    except pb.error:
        return False


class GuiViewer(Watcher):
    """Shows the run in the world's window. ``show(q)``: put the arm (and what it holds) at
    configuration q — used only between the executor's own states, which it restores, to
    draw a motion smoothly."""

    def __init__(
        self, client: int, stations, station: str, viewing: Viewing, show: Callable
    ) -> None:
        self.client, self.stations, self.viewing, self.show = client, stations, viewing, show
        self.pacer = Pacer(viewing.speed)
        self.camera = station_camera(stations[station])
        self.previous: np.ndarray | None = None
        for panel in PANELS:
            self._configure(getattr(pb, panel), 0)
        self._look(self.camera)
        time.sleep(FIRST_FRAME_S)  # the window redraws itself so, then freezes while planning
        self._rendering(False)

    def _configure(self, flag: int, value: int) -> None:
        if connected(self.client):
            pb.configureDebugVisualizer(flag, value, physicsClientId=self.client)

    def _rendering(self, on: bool) -> None:
        self._configure(pb.COV_ENABLE_RENDERING, int(on))

    def _look(self, camera: Camera) -> None:
        if connected(self.client):
            pb.resetDebugVisualizerCamera(
                camera.distance,
                camera.yaw,
                camera.pitch,
                list(camera.target),
                physicsClientId=self.client,
            )

    # ------------------------------------------------------------ Watcher
    def begin(self, index: int, name: str) -> None:
        self._rendering(True)
        self.pacer.restart()
        self.previous = None

    def settled(self) -> None:
        self._rendering(False)

    def station(self, name: str) -> None:
        target = station_camera(self.stations[name])
        frames = max(1, int(PAN_S * DISPLAY_HZ))
        for k in range(1, frames + 1):
            self._look(self.camera.towards(target, k / frames))
            self.pacer.advance(PAN_S / frames)
        self.camera = target

    def motion(self, q: np.ndarray, index: int, count: int) -> None:
        if self.previous is not None:
            seconds = float(np.max(np.abs(q - self.previous))) / JOINT_SPEED
            between = int(seconds * DISPLAY_HZ / self.viewing.speed)
            for k in range(1, between):  # states drawn between the executor's two
                self.show(self.previous + (q - self.previous) * (k / between))
                self.pacer.advance(seconds / between)
            self.show(q)  # the executor's state, exactly as it was
            self.pacer.advance(seconds / max(1, between))
        self.previous = np.array(q, float)

    def physics(self, phase: str, index: int, count: int) -> None:
        self.pacer.advance(PHYSICS_DT)

    def finish(self, report) -> None:
        self._rendering(True)
        if report is not None and self.viewing.keep_open:
            self._wait()
        if connected(self.client):
            with quiet_stdout():
                pb.disconnect(physicsClientId=self.client)

    def _wait(self) -> None:
        """Until the window is closed, q or Esc is pressed in it, or Ctrl-C."""
        try:
            while connected(self.client):
                keys = pb.getKeyboardEvents(physicsClientId=self.client)
                if any(k in keys for k in (ord("q"), 27)):
                    return
                time.sleep(0.05)
        except (KeyboardInterrupt, pb.error):  # Ctrl-C, or the window went away meanwhile
            return

"""Ctrl-C during a bench. The first says, in one line, that the runs in flight are finishing
and no more start: their rows are written as they end, and ``--resume`` runs the rest. The
second abandons them: their processes are killed and their rows not written, every row
already finished is kept.

Each run's process is in its own session (runs.run_isolated), so a Ctrl-C at the terminal
reaches the bench's process only, which decides what the runs do."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import threading
from collections.abc import Callable, Iterator


class Interruption:
    """What Ctrl-C has asked of a running bench; ``say`` prints a line for the user. The
    local runs register their processes (``started``/``finished``); with ``remote`` runs
    (a Dask cluster) the second Ctrl-C stops the bench where it waits
    (KeyboardInterrupt)."""

    def __init__(self, say: Callable[[str], None], remote: bool = False) -> None:
        self.say, self.remote = say, remote
        self.presses = 0
        self._lock = threading.RLock()  # the handler may interrupt the thread holding it
        self._in_flight = 0  # runs admitted and not finished
        self._running: set[subprocess.Popen] = set()
        self._abandoned: set[int] = set()  # pids of the runs' processes killed
        self._lines: list[str] = []  # to say, in order (``_tell``)
        self._telling = False

    @property
    def stopping(self) -> bool:
        """No run starts any more (after the first Ctrl-C)."""
        return self.presses >= 1

    def admit(self) -> bool:
        """Whether a run may start (then it is in flight until ``finished``)."""
        with self._lock:
            if self.stopping:
                return False
            self._in_flight += 1
            return True

    def started(self, proc: subprocess.Popen) -> None:
        """The process of an admitted run (killed at once if it is already abandoned)."""
        with self._lock:
            self._running.add(proc)
            if self.presses >= 2:
                self._kill(proc)

    def finished(self, proc: subprocess.Popen | None) -> bool:
        """An admitted run has ended (``proc``: its process, None if it never started);
        whether by itself (False: it was abandoned)."""
        with self._lock:
            self._in_flight -= 1
            self._running.discard(proc)
            return proc is None or proc.pid not in self._abandoned

    def _kill(self, proc: subprocess.Popen) -> None:
        self._abandoned.add(proc.pid)
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)

    def press(self, signum=None, frame=None) -> None:
        """The SIGINT handler."""
        with self._lock:
            self.presses += 1
            n = self._in_flight
            if self.presses >= 2:
                for proc in list(self._running):
                    self._kill(proc)
        runs = "the runs in flight" if self.remote else _runs(n)
        if self.presses == 1:
            if n or self.remote:
                verb = "is" if n == 1 else "are"
                them = "it" if n == 1 else "them"
                self._tell(
                    f"shycobra bench: interrupted: {runs} {verb} finishing and no more start, "
                    f"their rows kept (Ctrl-C again abandons {them})"
                )
            else:
                self._tell("shycobra bench: interrupted: no more runs start")
            return
        self._tell(
            f"shycobra bench: abandoning {runs}: their rows are not written, the finished "
            "ones are kept (--resume runs the rest)"
        )
        if self.remote:
            raise KeyboardInterrupt

    def _tell(self, line: str) -> None:
        """Say ``line`` after what is being said. A second Ctrl-C can come while the first's
        line is being printed: its handler runs inside that print, and printing there would
        write the first line's buffer twice; it leaves its line to the first handler."""
        self._lines.append(line)
        if self._telling:
            return
        self._telling = True
        try:
            while self._lines:
                self.say(self._lines.pop(0))
        finally:
            self._telling = False

    @contextlib.contextmanager
    def handling(self) -> Iterator[Interruption]:
        """This object answers SIGINT within the block (the previous handler after it)."""
        previous = signal.signal(signal.SIGINT, self.press)
        try:
            yield self
        finally:
            signal.signal(signal.SIGINT, previous)


def _runs(n: int) -> str:
    return "the 1 run in flight" if n == 1 else f"the {n} runs in flight"


__all__ = ["Interruption"]

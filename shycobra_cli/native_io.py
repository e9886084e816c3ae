"""Keeping native libraries' console output off a command's own: PyBullet's window prints
OpenGL and thread messages from its threads (``ven = Mesa…``, ``semaphore destroyed``) on file
descriptors 1 and 2, which would land among the report or inside ``--json``."""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import sys
from collections.abc import Iterator

_LIBC = ctypes.CDLL(None)


@contextlib.contextmanager
def python_output_only() -> Iterator[None]:
    """For the block, what native code writes on descriptors 1 and 2 goes to /dev/null,
    while Python's ``sys.stdout`` and ``sys.stderr`` keep writing where they did (through
    copies of the descriptors). Streams without descriptors (a test's captured output) are
    left as they are."""
    try:
        fds = (sys.stdout.fileno(), sys.stderr.fileno())
    except (AttributeError, ValueError, io.UnsupportedOperation):
        yield
        return
    if fds != (1, 2):
        yield
        return
    streams = (sys.stdout, sys.stderr)
    for stream in streams:
        stream.flush()
    _LIBC.fflush(None)
    copies = [os.dup(1), os.dup(2)]
    wrapped = [
        open(fd, "w", buffering=1, encoding=s.encoding, errors=s.errors, closefd=True)  # noqa: SIM115
        for fd, s in zip(copies, streams)
    ]
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    sys.stdout, sys.stderr = wrapped
    try:
        yield
    finally:
        for stream in wrapped:
            with contextlib.suppress(OSError, ValueError):
                stream.flush()
        _LIBC.fflush(None)
        sys.stdout, sys.stderr = streams
        os.dup2(copies[0], 1)
        os.dup2(copies[1], 2)
        for stream in wrapped:
            stream.close()
        os.close(devnull)

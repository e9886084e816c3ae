"""The one place shycobra imports PyBullet: quietly (its C library prints a banner when it
loads, which would corrupt ``--json`` output), and with a helper for private DIRECT
clients."""

from __future__ import annotations

import ctypes
import os
from contextlib import contextmanager

_LIBC = ctypes.CDLL(None)


@contextmanager
def quiet_stdout():
    """Send what C code prints on file descriptors 1 and 2 to /dev/null for the duration."""
    _LIBC.fflush(None)
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
        _LIBC.fflush(None)
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with quiet_stdout():
    import pybullet as pb
    import pybullet_data


def connect(gui: bool = False) -> int:
    """A new physics client of its own (DIRECT unless ``gui``); never the global default."""
    with quiet_stdout():
        client = pb.connect(pb.GUI if gui else pb.DIRECT)
    if client < 0:
        raise RuntimeError("PyBullet could not open a physics client")
    pb.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    return client


__all__ = ["connect", "pb", "pybullet_data", "quiet_stdout"]

"""A headless picture of a PyBullet scene (ER_TINY_RENDERER), written as PNG with the
standard library only (no imaging dependency)."""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np

from .bullet import pb

EYE, TARGET = [2.6, 2.4, 3.0], [0.0, 0.0, 0.6]  # the kitchen seen from above its sink corner


def render(client: int, width: int = 640, height: int = 480) -> np.ndarray:
    """The scene as an (height, width, 3) uint8 RGB image."""
    view = pb.computeViewMatrix(EYE, TARGET, [0, 0, 1], physicsClientId=client)
    proj = pb.computeProjectionMatrixFOV(60, width / height, 0.1, 20, physicsClientId=client)
    _, _, rgba, _, _ = pb.getCameraImage(
        width, height, view, proj, renderer=pb.ER_TINY_RENDERER, physicsClientId=client
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """An 8-bit RGB PNG: one IDAT chunk of zlib-compressed, unfiltered scanlines."""
    height, width, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data).to_bytes(4, "big")
        return len(data).to_bytes(4, "big") + kind + data + crc

    header = width.to_bytes(4, "big") + height.to_bytes(4, "big") + b"\x08\x02\x00\x00\x00"
    png = (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(raw, 6))
        + chunk(b"IEND", b"")
    )
    Path(path).write_bytes(png)

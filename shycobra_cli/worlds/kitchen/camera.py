"""Where a camera looks at the robot working at a station: from behind and to the left of
the base, above it, at the area in front of the arm — the same framing for the window
(``--gui``) and the video (``--record``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .bullet import pb

if TYPE_CHECKING:
    from .scene import Station

AHEAD = 0.55  # m in front of the base: where the hand works
HEIGHT = 0.75  # m: about the counters' height
DISTANCE = 2.0  # m from that point
PITCH = -38.0  # degrees (looking down)
SIDE = -60.0  # degrees about the vertical from straight behind the base
FOV = 55.0  # vertical field of view of the video, degrees


@dataclass(frozen=True)
class Camera:
    """A PyBullet camera: the point it looks at, its distance, yaw and pitch (degrees)."""

    target: tuple[float, float, float]
    distance: float
    yaw: float
    pitch: float

    def towards(self, other: Camera, share: float) -> Camera:
        """The camera ``share`` (0..1) of the way to ``other`` (the yaw the short way)."""
        turn = (other.yaw - self.yaw + 180.0) % 360.0 - 180.0
        t = np.add(self.target, share * np.subtract(other.target, self.target))
        return Camera(
            (float(t[0]), float(t[1]), float(t[2])),
            self.distance + share * (other.distance - self.distance),
            self.yaw + share * turn,
            self.pitch + share * (other.pitch - self.pitch),
        )

    def view_matrix(self, client: int):
        return pb.computeViewMatrixFromYawPitchRoll(
            list(self.target), self.distance, self.yaw, self.pitch, 0.0, 2, physicsClientId=client
        )


def station_camera(station: Station) -> Camera:
    """The camera framing the robot at ``station`` and the area its arm reaches."""
    target = (
        station.x + AHEAD * float(np.cos(station.yaw)),
        station.y + AHEAD * float(np.sin(station.yaw)),
        HEIGHT,
    )
    # PyBullet's camera yaw 0 looks along +y; the base faces +x of its station
    return Camera(target, DISTANCE, float(np.degrees(station.yaw)) - 90.0 + SIDE, PITCH)


def render(client: int, camera: Camera, width: int, height: int) -> np.ndarray:
    """What ``camera`` sees, (height, width, 3) uint8 RGB, from PyBullet's own software
    renderer (works without a display; renders the state, steps nothing)."""
    proj = pb.computeProjectionMatrixFOV(FOV, width / height, 0.05, 20.0, physicsClientId=client)
    _, _, rgba, _, _ = pb.getCameraImage(
        width,
        height,
        camera.view_matrix(client),
        proj,
        renderer=pb.ER_TINY_RENDERER,
        physicsClientId=client,
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]

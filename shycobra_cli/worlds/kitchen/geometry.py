"""Pose arithmetic and containment tests of the kitchen, vectorized with numpy."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .scene import Block, Container


def placement_value(
    p: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    z: float,
    radius: float,
    edge: float,
    saturation: float,
) -> np.ndarray:
    """How well bottom-centre poses ``p`` (M, 3+) rest at height z with the whole footprint
    (``radius``) inside the box [low, high], keeping a margin: inside, from 0 for a footprint
    at least ``saturation`` (or as far as the box allows) from every side to ``edge`` at a
    side; outside, ``edge`` plus the distance beyond; plus the height error (m)."""
    lo, hi = low + radius, np.maximum(high - radius, low + radius)
    room = min(saturation, float(np.min(hi - lo)) / 2)
    margin = np.min(np.minimum(p[:, :2] - lo, hi - p[:, :2]), axis=-1)
    beyond = np.linalg.norm(
        np.maximum(0.0, lo - p[:, :2]) + np.maximum(0.0, p[:, :2] - hi), axis=-1
    )
    return _margin_value(margin, room, edge, beyond) + np.abs(p[:, 2] - z)


def disc_placement_value(off_centre: np.ndarray, room: float, edge: float, saturation: float):
    """The same for a footprint whose centre must stay within ``room`` of a disc's centre."""
    margin = room - off_centre
    return _margin_value(margin, min(saturation, room), edge, np.maximum(0.0, -margin))


def _margin_value(margin, room: float, edge: float, beyond) -> np.ndarray:
    room = max(room, 1e-9)
    used = edge * (1.0 - np.minimum(np.maximum(margin, 0.0), room) / room)
    return np.where(margin >= 0.0, used, edge + beyond)


def container_floor(c: Container) -> tuple[np.ndarray, np.ndarray, float]:
    x, y, z = c.floor
    w, d, _ = c.inner
    return np.array([x - w / 2, y - d / 2]), np.array([x + w / 2, y + d / 2]), z


def surface_top(b: Block) -> tuple[np.ndarray, np.ndarray, float]:
    low, high = b.xy_bounds()
    return low, high, b.top


def quaternion_from_matrix(r: np.ndarray) -> np.ndarray:
    """(x, y, z, w) quaternion of a 3×3 rotation matrix (Shepperd's method)."""
    t = np.trace(r)
    if t > 0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = s / 4
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def matrix_from_quaternion(q) -> np.ndarray:
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def yaw_matrices(yaw: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.zeros((len(yaw), 3, 3))
    out[:, 0, 0], out[:, 0, 1], out[:, 1, 0], out[:, 1, 1], out[:, 2, 2] = c, -s, s, c, 1.0
    return out


def yaw_matrix(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def axis_angle_matrix(axis, angle: float) -> np.ndarray:
    """Rotation by ``angle`` about the unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    cross = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * cross + (1 - np.cos(angle)) * cross @ cross


def in_frame_of(pt: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World (x, y) of points given as (x, y) in the frames of poses pt (rows of x, y, z, yaw;
    ``local`` one point or one a row)."""
    local = np.broadcast_to(local, (len(pt), 2))
    c, s = np.cos(pt[:, 3]), np.sin(pt[:, 3])
    x, y = local[:, 0], local[:, 1]
    return np.stack([pt[:, 0] + c * x - s * y, pt[:, 1] + s * x + c * y], axis=-1)


def carried_pose(p: np.ndarray, pt: np.ndarray, pt2: np.ndarray) -> np.ndarray:
    """Where an object at p on a tray at pt is once the tray is at pt2 (rows of x, y, z, yaw)."""
    turn = pt2[:, 3] - pt[:, 3]
    c, s = np.cos(turn), np.sin(turn)
    d = p[:, :3] - pt[:, :3]
    moved = np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1], d[:, 2]], axis=-1)
    return np.concatenate([pt2[:, :3] + moved, (p[:, 3] + turn)[:, None]], axis=1)


@dataclass(frozen=True)
class Frame:
    """A rigid transform: position and rotation matrix."""

    position: np.ndarray
    rotation: np.ndarray

    def __mul__(self, other: Frame) -> Frame:
        return Frame(self.position + self.rotation @ other.position, self.rotation @ other.rotation)

    def inverse(self) -> Frame:
        rt = self.rotation.T
        return Frame(-rt @ self.position, rt)

    @property
    def quaternion(self) -> np.ndarray:
        return quaternion_from_matrix(self.rotation)

    def position_and_quaternion(self) -> tuple[np.ndarray, np.ndarray]:
        return self.position, self.quaternion

    @classmethod
    def of(cls, position, quaternion) -> Frame:
        return cls(np.asarray(position, dtype=float), matrix_from_quaternion(quaternion))

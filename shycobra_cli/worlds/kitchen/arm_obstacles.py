"""The movables as obstacles of the arm, batched: a part of the kitchen's arm model
(``arm.KitchenArm`` inherits it), split off by concern — each movable's shape as the obstacle
kernel takes it (``robots.collision.Obstacle``), and the arm's and its load's deepest
penetration into one at a pose a path (``movable_collisions``: the Clear constraints)."""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property

import numpy as np

from ..robots.collision import Boxes, Held, Obstacle
from .geometry import yaw_matrices
from .shapes import carrier_part_boxes

REACH = 1.5  # m from the root beyond which no box can touch the arm or what it holds


class ArmObstacles:
    def obstacle(self, obj: str) -> Obstacle:
        """The movable as an obstacle, its frame: a solid cylinder, or a carrier's floor (a
        disc) with the boxes of its rim and handle (``shapes.carrier_boxes``, as PyBullet
        has it)."""
        if obj not in self._obstacles:
            m = self.movable(obj)
            if not m.rim:
                self._obstacles[obj] = Obstacle(cylinder=(m.radius, m.height))
            else:
                centre, rotation, half = carrier_part_boxes(m)
                boxes = Boxes(centre, rotation, half, np.zeros(len(half), dtype=np.int64))
                self._obstacles[obj] = Obstacle((m.radius - m.rim / 2, m.floor), boxes)
        return self._obstacles[obj]

    def obstacle_penetration(
        self,
        paths: np.ndarray,
        station: str,
        obj: str,
        poses: np.ndarray,
        held: tuple[str, np.ndarray] | Held | None = None,
        exempt: np.ndarray | None = None,
        cap: float = np.inf,
        fingers: bool | None = None,
    ) -> np.ndarray:
        """Deepest penetration (m) of the arm — and of ``held`` — along each path (N, S, dof)
        at the station into the movable ``obj`` standing at ``poses`` (N, 4) (x, y, z, yaw of
        its bottom centre, world), a pose a path; a path's states from ``exempt`` (N,) on
        are not checked; ``fingers`` True: the fingers alone, False: all but them (None:
        everything). Objects out of the arm's reach cost nothing."""
        paths = np.asarray(paths, dtype=float)
        if paths.ndim == 2:
            paths = paths[:, None]
        poses = np.broadcast_to(np.asarray(poses, float), (len(paths), 4))
        r, t = self.to_root(station)
        position = poses[:, :3] @ r.T + t
        rotation = np.einsum("ij,njk->nik", r, yaw_matrices(poses[:, 3]))
        obstacle = self.obstacle(obj)
        points = held if held is None or isinstance(held, Held) else self.held_points(*held)
        near = self.within_reach(station, obj, poses, points)
        out = np.zeros(len(paths))
        if not near.any():
            return out
        if points is not None:
            rows = np.flatnonzero(near)
            points = replace(
                points,
                rotation=np.broadcast_to(points.rotation, (len(paths), 3, 3))[rows],
                offset=np.broadcast_to(points.offset, (len(paths), 3))[rows],
            )
        out[near] = self.model.obstacle_penetration(
            paths[near],
            rotation[near],
            position[near],
            obstacle,
            points,
            None if exempt is None else np.asarray(exempt)[near],
            cap,
            None if fingers is None else self._finger_links == fingers,
        )
        return out

    def within_reach(self, station: str, obj: str, poses: np.ndarray, held=None) -> np.ndarray:
        """(N,) whether the movable at each pose (N, 4) is near enough the station's arm
        (REACH, and the reach of what it holds) for any part of them to meet."""
        r, t = self.to_root(station)
        position = np.asarray(poses, float)[:, :3] @ r.T + t
        extra = 0.0
        if held is not None:
            points = held if isinstance(held, Held) else self.held_points(held[0], np.zeros(2))
            extra = float(np.max(np.linalg.norm(points.points, axis=1)))
        return np.linalg.norm(position, axis=1) <= REACH + self.obstacle(obj).reach + extra

    @cached_property
    def _finger_links(self) -> np.ndarray:
        """(L + 1,) whether each link (kernel positions: the root first) is a finger."""
        out = np.zeros(len(self.model.first) - 1, dtype=bool)
        out[[j + 1 for j in self.chain.held]] = True  # the joints held at a value: the fingers
        return out


__all__ = ["ArmObstacles"]

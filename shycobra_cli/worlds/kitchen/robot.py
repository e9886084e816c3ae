"""The Franka Panda (from pybullet_data) on a mobile base: kinematics, IK and collision checks.

The base stands at a station's pose (chosen per region, see the scene); a configuration is the
7 arm joint angles. Collision checks set the joints with ``resetJointStatesMultiDof``, call
``performCollisionDetection`` and read the contact points: self-collision is on, with adjacent
links, the finger pair and the hand-finger pairs filtered out. This is the physics and the
oracle the batched model (``arm.KitchenArm``) is tested against; inference does not call it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .arm import ARM, FINGERS, HAND, HOME, IGNORED_PAIRS, OPEN, TCP, URDF
from .bullet import pb
from .scene import BASE_HEIGHT, Station


@dataclass
class Panda:
    client: int
    body: int
    base: int
    lower: np.ndarray
    upper: np.ndarray
    station: Station | None = None

    @classmethod
    def load(cls, client: int) -> Panda:
        half = [0.25, 0.25, BASE_HEIGHT / 2]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        vis = pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.25, 0.25, 0.3, 1], physicsClientId=client
        )
        base = pb.createMultiBody(
            0, col, vis, basePosition=[0, 0, BASE_HEIGHT / 2], physicsClientId=client
        )
        # self-collision between every pair of links but parent and child (Bullet's default)
        # and IGNORED_PAIRS; EXCLUDE_ALL_PARENTS would exclude every pair of a serial chain
        body = pb.loadURDF(
            URDF,
            [0, 0, BASE_HEIGHT],
            useFixedBase=True,
            flags=pb.URDF_USE_SELF_COLLISION,
            physicsClientId=client,
        )
        for a, b in sorted(IGNORED_PAIRS):
            pb.setCollisionFilterPair(body, body, a, b, 0, physicsClientId=client)
        # link0 stands on the base; every other link is checked against it
        pb.setCollisionFilterPair(body, base, -1, -1, 0, physicsClientId=client)
        lower = np.array([pb.getJointInfo(body, j, physicsClientId=client)[8] for j in ARM])
        upper = np.array([pb.getJointInfo(body, j, physicsClientId=client)[9] for j in ARM])
        robot = cls(client, body, base, lower, upper)
        robot.set_arm(HOME)
        robot.set_fingers(OPEN)
        return robot

    # ------------------------------------------------------------ state
    def set_station(self, station: Station) -> None:
        orn = pb.getQuaternionFromEuler([0, 0, station.yaw])
        pb.resetBasePositionAndOrientation(
            self.base, [station.x, station.y, BASE_HEIGHT / 2], orn, physicsClientId=self.client
        )
        # PyBullet places a base by its inertial frame, 5 cm above panda_link0's frame: offset
        # it so that link0's frame — the arm's root — stands on the base's top, BASE_HEIGHT up
        inertial = np.array(pb.getDynamicsInfo(self.body, -1, physicsClientId=self.client)[3])
        c, s = np.cos(station.yaw), np.sin(station.yaw)
        offset = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ inertial
        root = np.array([station.x, station.y, BASE_HEIGHT])
        pb.resetBasePositionAndOrientation(
            self.body, (root + offset).tolist(), orn, physicsClientId=self.client
        )
        self.station = station

    def set_arm(self, q) -> None:
        pb.resetJointStatesMultiDof(
            self.body, ARM, [[float(v)] for v in q], physicsClientId=self.client
        )

    def set_fingers(self, width: float) -> None:
        pb.resetJointStatesMultiDof(
            self.body, FINGERS, [[width], [width]], physicsClientId=self.client
        )

    def fingers(self) -> np.ndarray:
        return np.array(
            [s[0] for s in pb.getJointStates(self.body, FINGERS, physicsClientId=self.client)]
        )

    def arm(self) -> np.ndarray:
        return np.array(
            [s[0] for s in pb.getJointStates(self.body, ARM, physicsClientId=self.client)]
        )

    # ------------------------------------------------------------ kinematics
    def tcp_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion of the grasp point at configuration q."""
        self.set_arm(q)
        position, orientation = self.tcp_link()
        return np.array(position), np.array(orientation)

    def tcp_link(self) -> tuple[tuple, tuple]:
        """World position and quaternion of the grasp point where the arm is now."""
        state = pb.getLinkState(
            self.body, TCP, computeForwardKinematics=True, physicsClientId=self.client
        )
        return state[4], state[5]

    def tcp_poses(self, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pos = np.empty((len(qs), 3))
        orn = np.empty((len(qs), 4))
        for i, q in enumerate(qs):
            pos[i], orn[i] = self.tcp_pose(q)
        return pos, orn

    def inverse(
        self,
        position,
        orientation,
        rng: np.random.Generator,
        restarts: int = 6,
        tol: float = 0.004,
        near=None,
        accept=None,
    ):
        """IK by PyBullet's damped least squares from rest postures (``near`` first, if given,
        else the home posture, then random ones), clipped to the joint limits and verified by
        forward kinematics. With ``accept`` (q -> bool, e.g. collision-free), a solution it
        rejects counts as a miss by ``tol`` and the restarts go on. Returns (q, error)."""
        best_q, best_err = None, np.inf
        ranges = (self.upper - self.lower).tolist()
        for k in range(restarts):
            first = HOME if near is None else np.asarray(near)
            rest = first if k == 0 else rng.uniform(self.lower, self.upper)
            self.set_arm(rest)
            sol = pb.calculateInverseKinematics(
                self.body,
                TCP,
                list(position),
                list(orientation),
                lowerLimits=self.lower.tolist(),
                upperLimits=self.upper.tolist(),
                jointRanges=ranges,
                restPoses=list(rest),
                maxNumIterations=200,
                residualThreshold=1e-5,
                physicsClientId=self.client,
            )
            q = np.clip(np.array(sol[:7]), self.lower, self.upper)
            pos, orn = self.tcp_pose(q)
            err = np.linalg.norm(pos - position) + 0.05 * quaternion_angle(orn, orientation)
            if err < tol and accept is not None and not accept(q):
                err += tol
            if err < best_err:
                best_q, best_err = q, err
            if err < tol:
                break
        return best_q, best_err

    def backed_off(self, q, distance: float, rng: np.random.Generator):
        """A configuration near q with the hand moved ``distance`` back along its approach
        axis (the gripper's z), same orientation: the pre-grasp / retreat posture of q."""
        pos, orn = self.tcp_pose(q)
        axis = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
        back, err = self.inverse(pos - distance * axis, orn, rng, restarts=2, near=q)
        return back if err < 0.01 else None

    # ------------------------------------------------------------ collisions
    def penetration(
        self,
        ignore: set[int] = frozenset(),
        touchable: int | None = None,
        zones: np.ndarray | None = None,
    ) -> float:
        """Deepest penetration (m, ≥ 0) of the robot into anything, itself and its base
        included, in the current state; bodies in ``ignore`` do not count, nor do the hand and
        fingers touching the links (not the base) of ``touchable`` inside one of ``zones``
        (K, 2, 3: low and high corners, world) — the handle bars the hand grasps; elsewhere
        a drawer's floor and walls are walls."""
        pb.performCollisionDetection(physicsClientId=self.client)
        deepest = 0.0
        for c in pb.getContactPoints(bodyA=self.body, physicsClientId=self.client):
            if c[2] in ignore:
                continue
            if c[2] == touchable and c[4] >= 0 and c[3] in (HAND, *FINGERS):
                at = np.asarray(c[6])
                if zones is None or np.any(np.all((zones[:, 0] <= at) & (at <= zones[:, 1]), 1)):
                    continue
            deepest = max(deepest, -c[8])
        return deepest

    def body_penetration(self, body: int, ignore: set[int]) -> float:
        """Deepest penetration of ``body`` into anything but ``ignore`` (and the robot's hand)."""
        deepest = 0.0
        for c in pb.getContactPoints(bodyA=body, physicsClientId=self.client):
            if c[2] in ignore or (c[2] == self.body and c[4] >= HAND - 1):
                continue
            deepest = max(deepest, -c[8])
        return deepest


def quaternion_angle(a, b) -> float:
    """Angle (rad) between two orientations given as (x, y, z, w) quaternions."""
    d = abs(float(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return 2.0 * np.arccos(min(1.0, d))

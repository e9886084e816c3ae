"""The robot (a ``RobotSpec``: its URDF, from pybullet_data for the Panda) on a mobile base
in PyBullet: kinematics, IK, the gripper's joints, collision checks.

The base stands at a station's pose (chosen per region, see the scene); a configuration is the
arm's joint angles (the robot's DOF). The gripper is one drive value: every coupled joint is
set to, and driven towards, its multiplier times it (PyBullet does not enforce a URDF's mimic
joints, so each is driven). Collision checks set the joints with ``resetJointStatesMultiDof``, call
``performCollisionDetection`` and read the contact points: self-collision is on, with adjacent
links, the finger pair and the hand-finger pairs filtered out. This is the physics and the
oracle the batched model (``arm.KitchenArm``) is tested against; inference does not call it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..robots.spec import RobotSpec
from .bullet import pb
from .scene import BASE_HEIGHT, Station

ARM_FORCE = 500.0  # N·m (N for a prismatic joint) each arm joint's motor drives with


@dataclass
class BulletArm:
    client: int
    body: int
    base: int
    lower: np.ndarray
    upper: np.ndarray
    spec: RobotSpec
    station: Station | None = None
    # the coupled gripper's followers now (joint -> (driver, multiplier ratio)): ``follow``
    following: dict[int, tuple[int, float]] = field(default_factory=dict)

    @classmethod
    def load(cls, client: int, spec: RobotSpec) -> BulletArm:
        half = [0.25, 0.25, BASE_HEIGHT / 2]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        vis = pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.25, 0.25, 0.3, 1], physicsClientId=client
        )
        base = pb.createMultiBody(
            0, col, vis, basePosition=[0, 0, BASE_HEIGHT / 2], physicsClientId=client
        )
        # self-collision between every pair of links but parent and child (Bullet's default)
        # and the robot's ignored_pairs; EXCLUDE_ALL_PARENTS would exclude every pair of a
        # serial chain
        body = pb.loadURDF(
            str(spec.urdf),
            [0, 0, BASE_HEIGHT],
            useFixedBase=True,
            flags=pb.URDF_USE_SELF_COLLISION,
            physicsClientId=client,
        )
        for a, b in sorted(spec.physics_ignored_pairs):
            pb.setCollisionFilterPair(body, body, a, b, 0, physicsClientId=client)
        for pad in spec.pad_links if spec.pad_contact else ():
            pb.changeDynamics(body, pad, **spec.pad_contact, physicsClientId=client)
        # the root link stands on the base; every other link is checked against it
        pb.setCollisionFilterPair(body, base, -1, -1, 0, physicsClientId=client)
        arm = spec.arm_joints
        lower = np.array([pb.getJointInfo(body, j, physicsClientId=client)[8] for j in arm])
        upper = np.array([pb.getJointInfo(body, j, physicsClientId=client)[9] for j in arm])
        robot = cls(client, body, base, lower, upper, spec)
        robot.set_arm(spec.home)
        robot.set_fingers(spec.gripper.open)
        return robot

    @property
    def _touching(self) -> tuple[int, ...]:
        """The hand and the pads: the links that may touch a handle bar."""
        return (self.spec.hand_link, *self.spec.pad_links)

    @property
    def pads(self) -> tuple[int, ...]:
        """The links whose contacts are the gripper's touch (``Gripper.pads``)."""
        return self.spec.pad_links

    # ------------------------------------------------------------ state
    def set_station(self, station: Station) -> None:
        orn = pb.getQuaternionFromEuler([0, 0, station.yaw])
        pb.resetBasePositionAndOrientation(
            self.base, [station.x, station.y, BASE_HEIGHT / 2], orn, physicsClientId=self.client
        )
        # PyBullet places a base by its inertial frame (5 cm above panda_link0's frame):
        # offset it so that the root link's frame stands ``mount`` from the base's top centre
        inertial = np.array(pb.getDynamicsInfo(self.body, -1, physicsClientId=self.client)[3])
        c, s = np.cos(station.yaw), np.sin(station.yaw)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        offset = turn @ inertial
        root = np.array([station.x, station.y, BASE_HEIGHT])
        if self.spec.mount.any():
            root = root + turn @ self.spec.mount
        pb.resetBasePositionAndOrientation(
            self.body, (root + offset).tolist(), orn, physicsClientId=self.client
        )
        self.station = station

    def set_arm(self, q) -> None:
        pb.resetJointStatesMultiDof(
            self.body, list(self.spec.arm_joints), [[float(v)] for v in q],
            physicsClientId=self.client,
        )  # fmt: skip

    def drive_arm(self, target) -> None:
        """The arm's motors driving towards ``target`` (position control, ARM_FORCE each)."""
        pb.setJointMotorControlArray(
            self.body,
            list(self.spec.arm_joints),
            pb.POSITION_CONTROL,
            targetPositions=list(target),
            forces=[ARM_FORCE] * self.spec.dof,
            physicsClientId=self.client,
        )

    def set_fingers(self, drive: float) -> None:
        """Every gripper joint at its multiplier × the drive value, at once."""
        values = self.spec.gripper_values(drive)
        pb.resetJointStatesMultiDof(
            self.body, list(values), [[v] for v in values.values()], physicsClientId=self.client
        )

    def hold_fingers(self, drive: float, force: float | None = None, grips: str = "objects"):
        """The gripper's motors driving it to the drive value, with ``force`` N (N·m) each
        (None: PyBullet's default): every joint to its multiplier × the drive — or, for a
        coupled gripper (``Gripper.coupling``), its drivers for what it ``grips``
        ("objects", "handles") so and its followers after their drivers (``follow``)."""
        coupling = self.spec.gripper.coupling
        values = self.spec.gripper_values(drive)
        self.following = {}
        if coupling is not None:
            index = self.spec.joint
            multiplier = self.spec.gripper.joints
            for follower, driver in coupling.followers(grips).items():
                ratio = multiplier[follower] / multiplier[driver]
                self.following[index(follower)] = (index(driver), ratio)
            for joint, value in values.items():
                if joint in self.following:
                    continue
                pb.setJointMotorControl2(
                    self.body, joint, pb.POSITION_CONTROL, targetPosition=value,
                    maxVelocity=coupling.drive_speed, physicsClientId=self.client,
                    **({} if force is None else {"force": force}),
                )  # fmt: skip
            self.follow()
            return
        forces = {} if force is None else {"forces": [force] * len(values)}
        pb.setJointMotorControlArray(
            self.body,
            list(values),
            pb.POSITION_CONTROL,
            targetPositions=list(values.values()),
            physicsClientId=self.client,
            **forces,
        )

    def follow(self) -> None:
        """Each follower of a coupled gripper driven to its multiplier × its driver's value
        now (the executor calls this every physics step; nothing for a gripper without a
        coupling)."""
        if not self.following:
            return
        coupling = self.spec.gripper.coupling
        joints = list(self.following)
        drivers = [d for d, _ in self.following.values()]
        now = pb.getJointStates(self.body, drivers, physicsClientId=self.client)
        targets = [s[0] * r for s, (_, r) in zip(now, self.following.values(), strict=True)]
        pb.setJointMotorControlArray(
            self.body, joints, pb.POSITION_CONTROL, targetPositions=targets,
            forces=[coupling.force] * len(joints),
            positionGains=[coupling.position_gain] * len(joints), physicsClientId=self.client,
        )  # fmt: skip

    def fingers(self) -> np.ndarray:
        """The gripper's joints' values, in the order ``Gripper.joints`` names them."""
        joints = list(self.spec.gripper_joints)
        return np.array(
            [s[0] for s in pb.getJointStates(self.body, joints, physicsClientId=self.client)]
        )

    def drive(self) -> float:
        """The gripper's drive value now: the most open of its joints' values over their
        multipliers (a joint whose multiplier is 0 says nothing)."""
        gripper, values = self.spec.gripper, self.fingers()
        multipliers = np.array(list(self.spec.gripper_joints.values()))
        some = multipliers != 0
        drives = values[some] / multipliers[some]
        return float(drives.max() if gripper.open >= gripper.closed else drives.min())

    def arm(self) -> np.ndarray:
        joints = list(self.spec.arm_joints)
        return np.array(
            [s[0] for s in pb.getJointStates(self.body, joints, physicsClientId=self.client)]
        )

    # ------------------------------------------------------------ kinematics
    def tcp_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """World position and quaternion of the grasp point at configuration q."""
        self.set_arm(q)
        position, orientation = self.tcp_link()
        return np.array(position), np.array(orientation)

    def link_frame(self, link: int) -> tuple[tuple, tuple]:
        """World position and quaternion of ``link``'s URDF frame where the arm is now."""
        state = pb.getLinkState(
            self.body, link, computeForwardKinematics=True, physicsClientId=self.client
        )
        return state[4], state[5]

    def tcp_link(self) -> tuple[tuple, tuple]:
        """World position and quaternion of the grasp point where the arm is now."""
        position, orientation = self.link_frame(self.spec.tcp_link)
        return tool_point(position, orientation, self.spec.tool.xyz), orientation

    def touching(self, body: int) -> list[bool]:
        """Whether each pad (``pads``) touches ``body`` now."""
        return [
            bool(pb.getContactPoints(self.body, body, linkIndexA=f, physicsClientId=self.client))
            for f in self.pads
        ]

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
        forward kinematics. PyBullet's IK moves a link's origin: the target given it is where
        that link must be for the tool point to reach ``position``. With ``accept`` (q -> bool, e.g. collision-free), a solution it
        rejects counts as a miss by ``tol`` and the restarts go on. Returns (q, error)."""
        best_q, best_err = None, np.inf
        ranges = (self.upper - self.lower).tolist()
        link_target = tool_point(position, orientation, -self.spec.tool.xyz)
        for k in range(restarts):
            first = self.spec.home if near is None else np.asarray(near)
            rest = first if k == 0 else rng.uniform(self.lower, self.upper)
            self.set_arm(rest)
            sol = pb.calculateInverseKinematics(
                self.body,
                self.spec.tcp_link,
                list(link_target),
                list(orientation),
                lowerLimits=self.lower.tolist(),
                upperLimits=self.upper.tolist(),
                jointRanges=ranges,
                restPoses=list(rest),
                maxNumIterations=200,
                residualThreshold=1e-5,
                physicsClientId=self.client,
            )
            q = np.clip(np.array(sol[: self.spec.dof]), self.lower, self.upper)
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
            if c[2] == touchable and c[4] >= 0 and c[3] in self._touching:
                at = np.asarray(c[6])
                if zones is None or np.any(np.all((zones[:, 0] <= at) & (at <= zones[:, 1]), 1)):
                    continue
            deepest = max(deepest, -c[8])
        return deepest

    def body_penetration(self, body: int, ignore: set[int]) -> float:
        """Deepest penetration of ``body`` into anything but ``ignore`` (and the links that
        hold it, ``holds_with``)."""
        deepest = 0.0
        holding = self.spec.holding_links
        for c in pb.getContactPoints(bodyA=body, physicsClientId=self.client):
            if c[2] in ignore or (c[2] == self.body and c[4] in holding):
                continue
            deepest = max(deepest, -c[8])
        return deepest


def tool_point(position, orientation, xyz: np.ndarray) -> tuple:
    """The point ``xyz`` of the frame at ``position`` / ``orientation`` (x, y, z, w), world."""
    if not np.any(xyz):
        return tuple(position)
    rotation = np.array(pb.getMatrixFromQuaternion(orientation)).reshape(3, 3)
    return tuple(np.asarray(position, dtype=float) + rotation @ xyz)


def quaternion_angle(a, b) -> float:
    """Angle (rad) between two orientations given as (x, y, z, w) quaternions."""
    d = abs(float(np.dot(a, b)) / (np.linalg.norm(a) * np.linalg.norm(b)))
    return 2.0 * np.arccos(min(1.0, d))

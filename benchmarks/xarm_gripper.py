"""The xArm6's linkage gripper in PyBullet (``xarm/xarm6_with_gripper.urdf``): loading the
arm, the gripper's geometry from its meshes, the parallelogram's loop, the self-collision
pairs at rest, and couplings of its mimic joints. Used by ``gripper_hold.py``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as pb
import pybullet_data

URDF = "xarm/xarm6_with_gripper.urdf"
ARM = [f"joint{i}" for i in range(1, 7)]
DRIVE = "drive_joint"
MIMIC = {
    "left_finger_joint": 1.0,
    "left_inner_knuckle_joint": 1.0,
    "right_outer_knuckle_joint": 1.0,
    "right_finger_joint": 1.0,
    "right_inner_knuckle_joint": 1.0,
}
CLOSED = 0.85
RIGHT_DRIVE = "right_outer_knuckle_joint"  # the right side's own drive in the "sides" coupling
SIDE_FOLLOWERS = ("left_finger_joint", "left_inner_knuckle_joint", "right_finger_joint",
                  "right_inner_knuckle_joint")  # fmt: skip
DRIVE_SPEED = 2.0  # rad/s, the drive joint's URDF velocity limit
HAND = "xarm_gripper_base_link"
FINGERS = ("left_finger", "right_finger")
# pairs whose hulls touch at rest at every opening (the linkage's; self_contacts), and the
# fingers at drive 0.85: PyBullet's self-collision would push them apart
IGNORED_IN_PHYSICS = (
    ("left_finger", "left_inner_knuckle"),
    ("left_outer_knuckle", "left_inner_knuckle"),
    ("right_finger", "right_inner_knuckle"),
    ("right_outer_knuckle", "right_inner_knuckle"),
    ("left_finger", "right_finger"),
)
# IK restarts (PyBullet's damped least squares from where the arm is sometimes stalls)
RESTARTS = (
    [0, -0.5, -1.0, 0, 1.5, 0],
    [0, -0.462, -1.653, 0, 2.115, 0],
    [1, -0.3, -1.2, 1, 1.0, -1],
)
ARM_FORCE = 500.0  # N m the arm's joints hold with (the kitchen's executor, execution.py)
SPHERES = (
    Path(__file__).resolve().parent.parent / "shycobra_cli/worlds/robots/data/xarm6_spheres.json"
)


def read_stl(path: Path) -> np.ndarray:
    """A binary STL's triangle corners (the xArm gripper's meshes are binary)."""
    data = path.read_bytes()
    count = int(np.frombuffer(data, "<u4", 1, 80)[0])
    record = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    return np.unique(np.frombuffer(data, record, count, 84)["v"].reshape(-1, 3), axis=0)


def rotation(q) -> np.ndarray:
    return np.array(pb.getMatrixFromQuaternion(q)).reshape(3, 3)


@dataclass
class Robot:
    client: int
    body: int
    joint: dict[str, int]
    link: dict[str, int]

    @classmethod
    def load(cls, client: int, self_collision: bool = False) -> Robot:
        """The arm on a fixed base; with ``self_collision`` as the kitchen loads its robot
        (URDF_USE_SELF_COLLISION), the pairs in IGNORED_IN_PHYSICS filtered out."""
        path = str(Path(pybullet_data.getDataPath()) / URDF)
        flags = pb.URDF_USE_SELF_COLLISION if self_collision else 0
        body = pb.loadURDF(path, useFixedBase=True, flags=flags, physicsClientId=client)
        joint, link = {}, {}
        for j in range(pb.getNumJoints(body, physicsClientId=client)):
            info = pb.getJointInfo(body, j, physicsClientId=client)
            joint[info[1].decode()] = j
            link[info[12].decode()] = j
        if self_collision:
            for a, b in IGNORED_IN_PHYSICS:
                pb.setCollisionFilterPair(body, body, link[a], link[b], 0, physicsClientId=client)
        return cls(client, body, joint, link)

    def frame(self, link: str) -> tuple[np.ndarray, np.ndarray]:
        s = pb.getLinkState(
            self.body, self.link[link], computeForwardKinematics=True, physicsClientId=self.client
        )
        return np.array(s[4]), rotation(s[5])

    def in_hand(self, link: str, points: np.ndarray) -> np.ndarray:
        hp, hr = self.frame(HAND)
        lp, lr = self.frame(link)
        return (points @ lr.T + lp - hp) @ hr

    def set_gripper(self, drive: float) -> None:
        pb.resetJointState(self.body, self.joint[DRIVE], drive, physicsClientId=self.client)
        for name, m in MIMIC.items():
            pb.resetJointState(self.body, self.joint[name], m * drive, physicsClientId=self.client)

    def gripper(self) -> dict[str, float]:
        names = [DRIVE, *MIMIC]
        states = pb.getJointStates(
            self.body, [self.joint[n] for n in names], physicsClientId=self.client
        )
        return {n: s[0] for n, s in zip(names, states, strict=True)}

    def set_arm(self, q) -> None:
        for name, v in zip(ARM, q, strict=True):
            pb.resetJointState(self.body, self.joint[name], v, physicsClientId=self.client)

    def arm(self) -> np.ndarray:
        ids = [self.joint[n] for n in ARM]
        return np.array(
            [s[0] for s in pb.getJointStates(self.body, ids, physicsClientId=self.client)]
        )

    def hold_arm(self, q) -> None:
        pb.setJointMotorControlArray(
            self.body, [self.joint[n] for n in ARM], pb.POSITION_CONTROL, targetPositions=list(q),
            forces=[ARM_FORCE] * 6, physicsClientId=self.client,
        )  # fmt: skip

    def inverse(self, position, quaternion, tcp: np.ndarray) -> tuple[np.ndarray, float]:
        """Arm joints putting the TCP (``tcp`` in the hand frame) at the pose; the error (m)."""
        target = np.asarray(position) - rotation(quaternion) @ tcp
        lower = [
            pb.getJointInfo(self.body, self.joint[n], physicsClientId=self.client)[8] for n in ARM
        ]
        upper = [
            pb.getJointInfo(self.body, self.joint[n], physicsClientId=self.client)[9] for n in ARM
        ]
        best: tuple[np.ndarray, float] = (self.arm(), np.inf)
        for start in (self.arm(), *RESTARTS):  # from where the arm is, then fixed restarts
            self.set_arm(start)
            for _ in range(20):
                full = pb.calculateInverseKinematics(
                    self.body, self.link[HAND], list(target), list(quaternion),
                    maxNumIterations=200, residualThreshold=1e-6, physicsClientId=self.client,
                )  # fmt: skip
                q = np.clip(np.array(full[:6]), lower, upper)
                self.set_arm(q)
                err = float(np.linalg.norm(self.frame(HAND)[0] - target))
                if err < 1e-4:
                    break
            if err < best[1]:
                best = (q, err)
            if err < 1e-4:
                break
        self.set_arm(best[0])
        return best


# --------------------------------------------------------------------------- geometry


@dataclass(frozen=True)
class Geometry:
    opening: float  # m between the pads' faces, fully open (mesh)
    closed_gap: float  # ... fully closed
    pad_half_width: float  # along the hand's x
    pad_height: float  # along its z
    fingertip: float  # m the fingertips reach beyond the pads' centre (open)
    tcp: np.ndarray  # the pads' centre midway between them, open, hand frame
    tcp_closed: np.ndarray
    margin: float  # m PyBullet's contact surface stands off a pad's mesh face


def pads(robot: Robot, finger: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The inner faces of the left and right finger (vertices within 0.5 mm of the innermost)."""
    left = robot.in_hand("left_finger", finger["left_finger"])
    right = robot.in_hand("right_finger", finger["right_finger"])
    return left[left[:, 1] < left[:, 1].min() + 5e-4], right[right[:, 1] > right[:, 1].max() - 5e-4]


def measure_geometry(robot: Robot) -> Geometry:
    meshes = Path(pybullet_data.getDataPath()) / "xarm/xarm_gripper/meshes"
    finger = {f: read_stl(meshes / f"{f}.STL") for f in FINGERS}
    robot.set_gripper(0.0)
    left, right = pads(robot, finger)
    tip = robot.in_hand("left_finger", finger["left_finger"])[:, 2].max()
    centre = 0.5 * (left.mean(axis=0) + right.mean(axis=0))
    centre[2] = 0.5 * (left[:, 2].min() + left[:, 2].max())
    opening = float(left[:, 1].min() - right[:, 1].max())
    # PyBullet's pad surface: a static box between the open pads, its closest distance to each
    half = 0.03
    box = pb.createMultiBody(
        0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.005, half, 0.005], physicsClientId=robot.client),
        basePosition=list(robot.frame(HAND)[0] + robot.frame(HAND)[1] @ centre), physicsClientId=robot.client,
    )  # fmt: skip
    gaps = [
        min(c[8] for c in pb.getClosestPoints(box, robot.body, 0.05, linkIndexB=robot.link[f], physicsClientId=robot.client))
        for f in FINGERS
    ]  # fmt: skip
    pb.removeBody(box, physicsClientId=robot.client)
    margin = opening / 2 - half - float(np.mean(gaps))
    robot.set_gripper(CLOSED)
    cl, cr = pads(robot, finger)
    closed = 0.5 * (cl.mean(axis=0) + cr.mean(axis=0))
    closed[2] = 0.5 * (cl[:, 2].min() + cl[:, 2].max())
    robot.set_gripper(0.0)
    return Geometry(
        opening=opening,
        closed_gap=float(cl[:, 1].min() - cr[:, 1].max()),
        pad_half_width=float(0.5 * (left[:, 0].max() - left[:, 0].min())),
        pad_height=float(left[:, 2].max() - left[:, 2].min()),
        fingertip=float(tip - centre[2]),
        tcp=centre,
        tcp_closed=closed,
        margin=margin,
    )


PALM_LINKS = ("xarm_gripper_base_link", "left_inner_knuckle", "right_inner_knuckle",
              "left_outer_knuckle", "right_outer_knuckle")  # fmt: skip


def palm_depth(
    robot: Robot, geometry: Geometry, radius: float, length: float | None = None
) -> float:
    """How far (m) behind the TCP, along the approach, the hand's other links (the base and the
    knuckles, their meshes with PyBullet's margin) come over a round object of ``radius`` as
    the fingers close on it: an object's top must stay that far from the TCP. With
    ``length``: over a bar ``radius`` half-thick across the closing axis and ``length`` half
    long along the hand's x."""
    meshes = Path(pybullet_data.getDataPath()) / "xarm/xarm_gripper/meshes"
    names = {"xarm_gripper_base_link": "base_link"}
    vertices = {n: read_stl(meshes / f"{names.get(n, n)}.STL") for n in PALM_LINKS}
    nearest = -np.inf
    for drive in np.linspace(0.0, CLOSED, 86):
        robot.set_gripper(drive)
        left = robot.in_hand("left_finger", read_stl(meshes / "left_finger.STL"))
        if left[:, 1].min() - geometry.margin < radius:
            break  # the pads have reached the object
        for name, v in vertices.items():
            h = robot.in_hand(name, v)
            if length is None:
                over = h[np.hypot(h[:, 0], h[:, 1]) < radius]
            else:
                over = h[(np.abs(h[:, 1]) < radius) & (np.abs(h[:, 0]) < length)]
            if len(over):
                nearest = max(nearest, float(over[:, 2].max()))
    robot.set_gripper(0.0)
    return float(geometry.tcp[2] - nearest - geometry.margin)


def loop_points(robot: Robot) -> dict[str, np.ndarray]:
    """Per side, the point of the finger the inner knuckle's far end meets, in the finger's
    frame (found at drive 0, where the URDF's joint origins make the parallelogram)."""
    robot.set_gripper(0.0)
    out = {}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        tip = np.array([0.0, sign * 0.035465, 0.042039])  # the outer knuckle's length
        kp, kr = robot.frame(f"{side}_inner_knuckle")
        fp, fr = robot.frame(f"{side}_finger")
        out[side] = (kp + kr @ tip - fp) @ fr
    return out


def close_loops(robot: Robot) -> list[int]:
    """A JOINT_POINT2POINT constraint per side pinning the inner knuckle's far end to its point
    on the finger (constraint frames are the links' inertial frames)."""
    points = loop_points(robot)
    cid, out = robot.client, []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        tip = np.array([0.0, sign * 0.035465, 0.042039])
        knuckle, finger = robot.link[f"{side}_inner_knuckle"], robot.link[f"{side}_finger"]
        k_com = np.array(pb.getDynamicsInfo(robot.body, knuckle, physicsClientId=cid)[3])
        f_com = np.array(pb.getDynamicsInfo(robot.body, finger, physicsClientId=cid)[3])
        c = pb.createConstraint(
            robot.body, knuckle, robot.body, finger, pb.JOINT_POINT2POINT, [0, 0, 0],
            list(tip - k_com), list(points[side] - f_com), physicsClientId=cid,
        )  # fmt: skip
        pb.changeConstraint(c, maxForce=1000.0, physicsClientId=cid)
        out.append(c)
    return out


def loop_gap(robot: Robot, points: dict[str, np.ndarray]) -> float:
    """The worst distance (m) between each inner knuckle's far end and its point on the finger."""
    worst = 0.0
    for side, sign in (("left", 1.0), ("right", -1.0)):
        tip = np.array([0.0, sign * 0.035465, 0.042039])
        kp, kr = robot.frame(f"{side}_inner_knuckle")
        fp, fr = robot.frame(f"{side}_finger")
        worst = max(worst, float(np.linalg.norm(kp + kr @ tip - (fp + fr @ points[side]))))
    return worst


# --------------------------------------------------------------------------- coupling


class Coupling:
    """Drives the gripper to a drive-joint target with a force, its mimic joints following."""

    def __init__(
        self, robot: Robot, kind: str, force: float, follow_force: float, loop: bool
    ) -> None:
        self.robot, self.kind, self.force, self.follow_force = robot, kind, force, follow_force
        self.target = 0.0
        self.gain = 0.1  # PyBullet's default position gain
        self.constraints: list[int] = []
        r = robot
        if loop:
            self.constraints += close_loops(robot)
        if kind == "gear":
            ids = [r.joint[n] for n in MIMIC]
            pb.setJointMotorControlArray(
                r.body, ids, pb.VELOCITY_CONTROL, forces=[0.0] * len(ids), physicsClientId=r.client
            )
            for name, m in MIMIC.items():
                c = pb.createConstraint(
                    r.body, r.joint[DRIVE], r.body, r.joint[name], pb.JOINT_GEAR, [1, 0, 0],
                    [0, 0, 0], [0, 0, 0], physicsClientId=r.client,
                )  # fmt: skip
                # gearRatio g: the constraint holds g * q_drive + q_mimic = 0 about the axis
                pb.changeConstraint(
                    c, gearRatio=-m, maxForce=follow_force, erp=0.2, physicsClientId=r.client
                )
                self.constraints.append(c)

    def drive(self, target: float) -> None:
        """Drive the gripper towards ``target``; ``follow`` re-aims the mimic joints at the
        drive joint's measured angle: call it every physics step."""
        r = self.robot
        self.target = target
        if self.kind == "position":
            names = [DRIVE, *MIMIC]
            targets = [target] + [m * target for m in MIMIC.values()]
            pb.setJointMotorControlArray(
                r.body, [r.joint[n] for n in names], pb.POSITION_CONTROL,
                targetPositions=targets, forces=[self.force] * len(names), physicsClientId=r.client,
            )  # fmt: skip
            return
        pb.setJointMotorControl2(
            r.body, r.joint[DRIVE], pb.POSITION_CONTROL, targetPosition=target,
            force=self.force, maxVelocity=DRIVE_SPEED, physicsClientId=r.client,
        )  # fmt: skip
        if self.kind == "sides":  # the right side's outer knuckle is driven as well
            pb.setJointMotorControl2(
                r.body, r.joint[RIGHT_DRIVE], pb.POSITION_CONTROL, targetPosition=target,
                force=self.force, maxVelocity=DRIVE_SPEED, physicsClientId=r.client,
            )  # fmt: skip
        self.follow()

    def followers(self) -> dict[str, str]:
        """Each following joint's driver: ``follow``, the drive joint for all five; ``sides``,
        each side's outer knuckle for its finger and inner knuckle."""
        if self.kind == "sides":
            return {n: DRIVE if n.startswith("left") else RIGHT_DRIVE for n in SIDE_FOLLOWERS}
        return dict.fromkeys(MIMIC, DRIVE)

    def follow(self) -> None:
        """Aim each following joint at multiplier x its driver's measured angle."""
        if self.kind not in ("follow", "sides"):
            return
        r = self.robot
        follows = self.followers()
        q = self.robot.gripper()
        pb.setJointMotorControlArray(
            r.body, [r.joint[n] for n in follows], pb.POSITION_CONTROL,
            targetPositions=[MIMIC[n] * q[d] for n, d in follows.items()],
            forces=[self.follow_force] * len(follows), positionGains=[self.gain] * len(follows),
            physicsClientId=r.client,
        )  # fmt: skip

    def error(self) -> float:
        """The worst mimic joint's distance from multiplier x drive (rad)."""
        q = self.robot.gripper()
        return max(abs(q[n] - MIMIC[n] * q[d]) for n, d in self.followers().items())


# --------------------------------------------------------------------------- self-collision


def self_contacts(q, drives) -> tuple[dict[tuple[str, str], float], dict[tuple[str, str], float]]:
    """Link pairs in contact at arm posture ``q`` with the gripper at each of ``drives``, not
    parent and child: by PyBullet (URDF_USE_SELF_COLLISION, the meshes' hulls: the deepest
    distance, m, of pairs within 1 mm) and by the sphere model (``xarm6_spheres.json``: the
    deepest overlap of two links' spheres, m, positive)."""
    import json

    cid = pb.connect(pb.DIRECT)
    try:
        path = str(Path(pybullet_data.getDataPath()) / URDF)
        body = pb.loadURDF(path, useFixedBase=True, flags=pb.URDF_USE_SELF_COLLISION,
                           physicsClientId=cid)  # fmt: skip
        robot = Robot(cid, body, {}, {})
        parent = {}
        for j in range(pb.getNumJoints(body, physicsClientId=cid)):
            info = pb.getJointInfo(body, j, physicsClientId=cid)
            robot.joint[info[1].decode()] = j
            robot.link[info[12].decode()] = j
            parent[j] = info[16]
        name = {j: n for n, j in robot.link.items()}
        spheres = json.loads(SPHERES.read_text())["links"]
        robot.set_arm(q)
        mesh: dict[tuple[str, str], float] = {}
        ball: dict[tuple[str, str], float] = {}
        for drive in drives:
            robot.set_gripper(drive)
            pb.performCollisionDetection(physicsClientId=cid)
            for c in pb.getClosestPoints(body, body, 0.001, physicsClientId=cid):
                a, b = sorted((c[3], c[4]))
                if a == b or a < 0 or parent[b] == a or parent[a] == b:
                    continue
                key = (name[a], name[b])
                mesh[key] = min(mesh.get(key, np.inf), c[8])
            placed = {}
            for link, rows in spheres.items():
                p, r = robot.frame(link)
                arr = np.array(rows)
                placed[robot.link[link]] = (arr[:, :3] @ r.T + p, arr[:, 3])
            for a in placed:
                for b in placed:
                    if a >= b or parent[b] == a or parent[a] == b:
                        continue
                    (ca, ra), (cb, rb) = placed[a], placed[b]
                    depth = (ra[:, None] + rb - np.linalg.norm(ca[:, None] - cb, axis=2)).max()
                    if depth > 0:
                        key = (name[a], name[b])
                        ball[key] = max(ball.get(key, 0.0), float(depth))
        return mesh, ball
    finally:
        pb.disconnect(cid)

"""Does the xArm6's linkage gripper hold in PyBullet? Its geometry, and the kitchen's pick
procedure (``worlds/kitchen/object_steps.py``) with the xArm's hand.

python benchmarks/gripper_hold.py [--coupling position|gear] [--force N] [--trials N]
                                  [--seed S] [--object pear|cup]

``xarm/xarm6_with_gripper.urdf`` (pybullet_data) drives the gripper with ``drive_joint`` (0 open
.. 0.85 rad closed); five joints carry ``<mimic multiplier="1">``, which PyBullet does not
enforce. With every multiplier 1 the outer knuckle, inner knuckle and finger of each side form
a parallelogram: the fingers stay parallel and their inner faces (the pads) close on the hand's
y axis. Couplings tried:

* ``position``: every gripper joint position-controlled to multiplier x the drive's target,
  each with ``--force`` N m (the kinematic loop finger-inner knuckle is closed only by the
  motors agreeing; its error is measured);
* ``gear``: the drive joint position-controlled, each mimic joint tied to it by a
  ``JOINT_GEAR`` constraint (its motor off), with maxForce ``--force``.

Geometry (printed first, in ``xarm_gripper_base_link``'s frame, from the finger meshes placed
by PyBullet at drive 0 and 0.85; the meshes' collision origins are the link frames): the
opening between the pads, the pads' half-width and height, how far the fingertips reach
beyond the pads' centre, the TCP (midway between the pads at their centre, fully open) and
the pads' effective surface by PyBullet's getClosestPoints (its collision margin).

Picks: the arm (fixed base at the origin, on a ground plane) is set by IK to put the TCP at
the grasp point, the hand pointing down (the cup: horizontal, from its side), the object
standing on the ground at a random offset inside its capture region (closing axis: the open
pads' clearance; across: r sin(atan mu) + the pads' half-width, as ``capture.py`` has it for
the Panda; vertically: its grasp band). Then the executor's pick: the arm held by position
control (500 N m), the drive closed for GRASP_STEPS with the coupling, held only if both
fingers touch, the hand raised LIFT by IK over LIFT_STEPS (rising, then still) and the object
rising with it (LIFT_SHARE of the hand's rise); then held 1 s more (slip). Reported per
trial and summed: held, the object's rise and tilt, the pads' normal force, the coupling's
worst error (a mimic joint from multiplier x drive; the parallelogram's loop gap).
"""

from __future__ import annotations

import argparse
import math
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
DRIVE_SPEED = 2.0  # rad/s, the drive joint's URDF velocity limit
HAND = "xarm_gripper_base_link"
FINGERS = ("left_finger", "right_finger")
# the executor's pick (worlds/kitchen/object_steps.py, execution.py)
GRASP_STEPS = 120
LIFT = 0.03
LIFT_STEPS = 120
LIFT_SHARE = 0.8
HOLD_STEPS = 240
ARM_FORCE = 500.0
# the kitchen's pear and cup (worlds/kitchen/scene.py): radius, height, mass, grasp band, mu
OBJECTS = {
    "pear": (0.035, 0.09, 0.15, (0.05, 0.08), 1.0),
    "cup": (0.035, 0.10, 0.10, (0.05, 0.08), 1.0),
}
# franka_panda/panda.urdf's <contact> on its fingers (the xArm's URDF has none: PyBullet's
# defaults, lateral friction 0.5, rigid contact)
PANDA_PADS = {
    "lateralFriction": 1.0,
    "spinningFriction": 0.1,
    "contactStiffness": 30000.0,
    "contactDamping": 1000.0,
    "frictionAnchor": 1,
}
REACH = 0.40  # m in front of the arm's base where the object stands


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
    def load(cls, client: int) -> Robot:
        path = str(Path(pybullet_data.getDataPath()) / URDF)
        body = pb.loadURDF(path, useFixedBase=True, physicsClientId=client)
        joint, link = {}, {}
        for j in range(pb.getNumJoints(body, physicsClientId=client)):
            info = pb.getJointInfo(body, j, physicsClientId=client)
            joint[info[1].decode()] = j
            link[info[12].decode()] = j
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
        q = self.arm()
        for _ in range(20):
            full = pb.calculateInverseKinematics(
                self.body, self.link[HAND], list(target), list(quaternion), maxNumIterations=200,
                residualThreshold=1e-6, physicsClientId=self.client,
            )  # fmt: skip
            q = np.clip(np.array(full[:6]), lower, upper)
            self.set_arm(q)
            err = float(np.linalg.norm(self.frame(HAND)[0] - target))
            if err < 1e-4:
                break
        return q, err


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


def palm_depth(robot: Robot, geometry: Geometry, radius: float) -> float:
    """How far (m) behind the TCP, along the approach, the hand's other links (the base and the
    knuckles, their meshes with PyBullet's margin) come over a round object of ``radius`` as
    the fingers close on it: an object's top must stay that far from the TCP."""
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
            over = h[np.hypot(h[:, 0], h[:, 1]) < radius]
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
                    c, gearRatio=-m, maxForce=force, erp=0.2, physicsClientId=r.client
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
        if self.kind == "follow":
            self.follow()

    def follow(self) -> None:
        if self.kind != "follow":
            return
        r = self.robot
        drive = pb.getJointState(r.body, r.joint[DRIVE], physicsClientId=r.client)[0]
        pb.setJointMotorControlArray(
            r.body, [r.joint[n] for n in MIMIC], pb.POSITION_CONTROL,
            targetPositions=[m * drive for m in MIMIC.values()],
            forces=[self.follow_force] * len(MIMIC), positionGains=[self.gain] * len(MIMIC),
            physicsClientId=r.client,
        )  # fmt: skip

    def error(self) -> float:
        """The worst mimic joint's distance from multiplier x drive (rad)."""
        q = self.robot.gripper()
        return max(abs(q[n] - m * q[DRIVE]) for n, m in MIMIC.items())


# --------------------------------------------------------------------------- picks


def quaternion(matrix: np.ndarray) -> list[float]:
    """(x, y, z, w) of a rotation matrix."""
    m = matrix
    w = math.sqrt(max(0.0, 1 + m[0, 0] + m[1, 1] + m[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + m[0, 0] - m[1, 1] - m[2, 2])) / 2, m[2, 1] - m[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] + m[1, 1] - m[2, 2])) / 2, m[0, 2] - m[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - m[0, 0] - m[1, 1] + m[2, 2])) / 2, m[1, 0] - m[0, 1])
    return [x, y, z, w]


# hand frames (columns: its x, y = the closing axis, z = the approach) in the world
TOP = np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]])  # pointing down, closing along world y
SIDE = np.array([[0, 0, 1.0], [0, 1, 0], [-1, 0, 0]])  # horizontal, towards +x


@dataclass
class Trial:
    offset: np.ndarray  # hand-frame offset of the TCP from the object's axis (x, y), and height
    held: bool
    touching: tuple[bool, bool]
    rose: float
    hand_rose: float
    kept: bool  # still at its lifted height after HOLD_STEPS more
    tilt: float
    pad_force: float
    coupling_error: float
    loop_gap: float
    ik_error: float
    drive: float
    final_error: float  # coupling error and loop gap at the end of the hold
    final_gap: float


def pick(robot: Robot, coupling: Coupling, geometry: Geometry, obj: str, offset: np.ndarray,
         loops: dict[str, np.ndarray]) -> Trial:  # fmt: skip
    """One pick: the TCP placed by offset (hand x, hand y, height of the grasp point above the
    object's bottom), the fingers closed, the hand lifted, the object watched."""
    cid = robot.client
    radius, height, mass, _, mu = OBJECTS[obj]
    shape = pb.createCollisionShape(
        pb.GEOM_CYLINDER, radius=radius, height=height, physicsClientId=cid
    )
    body = pb.createMultiBody(mass, shape, basePosition=[REACH, 0, height / 2], physicsClientId=cid)
    pb.changeDynamics(body, -1, lateralFriction=mu, physicsClientId=cid)
    hand = TOP if obj == "pear" else SIDE
    quat = quaternion(hand)
    # the pear: offset[0] along the hand's x (across the closing axis); the cup, held from its
    # side with the TCP on its axis (worlds/kitchen/arm.py grasp_frames): along the approach
    across_axis = hand[:, 0] if obj == "pear" else hand[:, 2]
    grasp = np.array([REACH, 0.0, offset[2]]) + across_axis * offset[0] + hand[:, 1] * offset[1]
    robot.set_gripper(0.0)
    q, ik = robot.inverse(grasp, quat, geometry.tcp)
    robot.set_arm(q)
    robot.hold_arm(q)
    coupling.drive(CLOSED)
    worst, gap = 0.0, 0.0
    for _ in range(GRASP_STEPS):
        coupling.follow()
        pb.stepSimulation(physicsClientId=cid)
        worst, gap = max(worst, coupling.error()), max(gap, loop_gap(robot, loops))
    touching = tuple(
        bool(pb.getContactPoints(robot.body, body, linkIndexA=robot.link[f], physicsClientId=cid))
        for f in FINGERS
    )
    force = sum(
        c[9] for f in FINGERS
        for c in pb.getContactPoints(robot.body, body, linkIndexA=robot.link[f], physicsClientId=cid)
    )  # fmt: skip
    start = robot.frame(HAND)[0]
    before = np.array(pb.getBasePositionAndOrientation(body, physicsClientId=cid)[0])
    up, _ = robot.inverse(grasp + [0, 0, LIFT], quat, geometry.tcp)
    robot.set_arm(q)
    for k in range(LIFT_STEPS + HOLD_STEPS):
        f = min(1.0, (k + 1) / (LIFT_STEPS // 2))
        robot.hold_arm(q + f * (up - q))
        coupling.follow()
        pb.stepSimulation(physicsClientId=cid)
        worst, gap = max(worst, coupling.error()), max(gap, loop_gap(robot, loops))
        if k == LIFT_STEPS - 1:
            lifted = robot.frame(HAND)[0][2] - start[2]
            rose = pb.getBasePositionAndOrientation(body, physicsClientId=cid)[0][2] - before[2]
    pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=cid)
    kept = pos[2] - before[2] > LIFT_SHARE * lifted
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, rotation(orn)[2, 2]))))
    drive = robot.gripper()[DRIVE]
    final_error, final_gap = coupling.error(), loop_gap(robot, loops)
    pb.removeBody(body, physicsClientId=cid)
    held = all(touching) and lifted >= LIFT / 2 and rose >= LIFT_SHARE * lifted
    return Trial(
        offset, held, touching, rose, lifted, kept, tilt, force, worst, gap, ik, drive,
        final_error, final_gap,
    )  # fmt: skip


def capture(geometry: Geometry, obj: str) -> tuple[float, float, tuple[float, float]]:
    """The region the TCP may land in (hand x, hand y each way, heights): as capture.py has it
    for the Panda, with the xArm's pads."""
    radius, _, _, band, mu = OBJECTS[obj]
    closing = geometry.opening / 2 - geometry.margin - radius
    across = radius * math.sin(math.atan(mu)) + geometry.pad_half_width
    return across, closing, band


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coupling", choices=("position", "follow", "gear"), default="follow")
    parser.add_argument("--follow-force", type=float, default=50.0, help="N m, follow's mimics")
    parser.add_argument("--gain", type=float, default=0.1, help="follow's mimic position gain")
    parser.add_argument(
        "--pad-contact", action="store_true", help="the Panda fingers' <contact> on the xArm's"
    )
    parser.add_argument("--clip-band", action="store_true", help="grasp band above the palm")
    parser.add_argument("--loop", action="store_true", help="close the four-bar loops (P2P)")
    parser.add_argument("--force", type=float, default=10.0, help="N m per gripper joint")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--object", choices=tuple(OBJECTS), default="pear")
    parser.add_argument("--scale", type=float, default=1.0, help="of the capture region sampled")
    args = parser.parse_args()
    cid = pb.connect(pb.DIRECT)
    pb.setGravity(0, 0, -9.81, physicsClientId=cid)
    pb.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"), physicsClientId=cid)
    robot = Robot.load(cid)
    g = measure_geometry(robot)
    print(
        f"opening {1000 * g.opening:.1f} mm (closed {1000 * g.closed_gap:.1f}); pad half-width "
        f"{1000 * g.pad_half_width:.1f} mm, height {1000 * g.pad_height:.1f} mm; fingertip "
        f"{1000 * g.fingertip:.1f} mm beyond the pads' centre; TCP {np.round(g.tcp, 5).tolist()} "
        f"(closed {np.round(g.tcp_closed, 5).tolist()}); PyBullet's margin {1000 * g.margin:.2f} mm"
    )
    loops = loop_points(robot)
    for d in (0.0, 0.4, 0.85):
        robot.set_gripper(d)
        print(f"  kinematic loop gap at drive {d}: {1e3 * loop_gap(robot, loops):.3f} mm")
    if args.pad_contact:
        for f in FINGERS:
            pb.changeDynamics(robot.body, robot.link[f], physicsClientId=cid, **PANDA_PADS)
    coupling = Coupling(robot, args.coupling, args.force, args.follow_force, args.loop)
    coupling.gain = args.gain
    across, closing, band = capture(g, args.object)
    palm = palm_depth(robot, g, OBJECTS[args.object][0])
    top = OBJECTS[args.object][1] - palm
    print(f"palm depth over a {1000 * OBJECTS[args.object][0]:.0f} mm radius: {1000 * palm:.1f} mm"
          f" behind the TCP: grasp heights above {1000 * top:.1f} mm keep it off the top")  # fmt: skip
    if args.clip_band and args.object == "pear":
        band = (max(band[0], top), band[1])
    print(f"capture region: across ±{1000 * across:.1f} mm, closing ±{1000 * closing:.1f} mm, "
          f"band {band}; sampled x{args.scale}")  # fmt: skip
    rng = np.random.default_rng(args.seed)
    trials = []
    for _ in range(args.trials):
        offset = np.array([
            args.scale * rng.uniform(-across, across),
            args.scale * rng.uniform(-closing, closing),
            rng.uniform(*band),
        ])  # fmt: skip
        t = pick(robot, coupling, g, args.object, offset, loops)
        trials.append(t)
        print(
            f"  offset {np.round(1000 * offset, 1).tolist()} mm: {'HELD' if t.held else 'miss'}"
            f" touching {t.touching} rose {1000 * t.rose:.1f}/{1000 * t.hand_rose:.1f} mm kept "
            f"{t.kept} tilt {t.tilt:.1f}° pad force {t.pad_force:.1f} N drive {t.drive:.3f} "
            f"coupling err {t.coupling_error:.4f} (end {t.final_error:.4f}) rad loop gap "
            f"{1000 * t.loop_gap:.2f} (end {1000 * t.final_gap:.2f}) mm "
            f"ik {1000 * t.ik_error:.2f} mm"
        )
    held = sum(t.held for t in trials)
    kept = sum(t.held and t.kept for t in trials)
    print(
        f"{args.object} {args.coupling} {args.force} N m (follow {args.follow_force}, loop "
        f"{args.loop}, Panda pads {args.pad_contact}): held {held}/{len(trials)}, kept 1 s "
        f"{kept}/{len(trials)}; worst coupling error "
        f"{max(t.coupling_error for t in trials):.4f} rad, loop gap "
        f"{1000 * max(t.loop_gap for t in trials):.2f} mm (at the end: "
        f"{max(t.final_error for t in trials):.4f} rad, "
        f"{1000 * max(t.final_gap for t in trials):.2f} mm); pad force median "
        f"{np.median([t.pad_force for t in trials]):.1f} N"
    )
    pb.disconnect(cid)


if __name__ == "__main__":
    main()

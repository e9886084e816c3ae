"""Does the xArm6's linkage gripper hold in PyBullet? Its geometry, and the kitchen's pick
procedure (``worlds/kitchen/object_steps.py``) with the xArm's hand.

python benchmarks/gripper_hold.py [--coupling position|follow|sides|gear] [--force N]
    [--gain G] [--follow-force N] [--loop] [--pad-contact] [--self-collision] [--clip-band]
    [--object pear|cup] [--trials N] [--seed S] [--scale X]

``xarm/xarm6_with_gripper.urdf`` (pybullet_data) drives the gripper with ``drive_joint`` (0 open
.. 0.85 rad closed); five joints carry ``<mimic multiplier="1">``, which PyBullet does not
enforce. With every multiplier 1 the outer knuckle, inner knuckle and finger of each side form
a parallelogram: the fingers stay parallel and their inner faces (the pads) close on the hand's
y axis. Couplings (``xarm_gripper.Coupling``): ``position``, every joint position-controlled to
multiplier x the target; ``follow``, the drive joint to the target with ``--force`` N m, the
five others every step to multiplier x the drive's measured angle (``--follow-force``,
``--gain``); ``sides``, each side's outer knuckle driven, its finger and inner knuckle
following it; ``gear``, JOINT_GEAR constraints from the drive to each. ``--loop`` adds
JOINT_POINT2POINT constraints closing each parallelogram; ``--pad-contact`` gives the pads the
Panda fingers' ``<contact>``; ``--self-collision`` loads with URDF_USE_SELF_COLLISION, the
linkage's pairs filtered; ``--clip-band`` keeps the pear's grasp heights clear of the palm.

Geometry (printed first, in ``xarm_gripper_base_link``'s frame, from the finger meshes placed
by PyBullet at drive 0 and 0.85; the meshes' collision origins are the link frames): the
opening between the pads, the pads' half-width and height, how far the fingertips reach
beyond the pads' centre, the TCP (midway between the pads at their centre, fully open) and
the pads' effective surface by PyBullet's getClosestPoints (its collision margin).

Picks (the object on the ground 0.4 m ahead): the arm (fixed base at the origin) is set by
IK to put the TCP at the grasp point, the hand pointing down (the cup: horizontal, from its side), the object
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
from xarm_gripper import (
    CLOSED,
    DRIVE,
    FINGERS,
    HAND,
    Coupling,
    Geometry,
    Robot,
    loop_gap,
    loop_points,
    measure_geometry,
    palm_depth,
    rotation,
)

# the executor's pick (worlds/kitchen/object_steps.py, execution.py)
GRASP_STEPS = 120
LIFT = 0.03
LIFT_STEPS = 120
LIFT_SHARE = 0.8
HOLD_STEPS = 240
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
    parser.add_argument(
        "--coupling", choices=("position", "follow", "sides", "gear"), default="follow"
    )
    parser.add_argument(
        "--follow-force",
        type=float,
        default=50.0,
        help="N m: follow's mimic motors, gear's constraints",
    )
    parser.add_argument("--gain", type=float, default=0.1, help="follow's mimic position gain")
    parser.add_argument(
        "--pad-contact", action="store_true", help="the Panda fingers' <contact> on the xArm's"
    )
    parser.add_argument(
        "--self-collision", action="store_true", help="URDF_USE_SELF_COLLISION, linkage filtered"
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
    robot = Robot.load(cid, args.self_collision)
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
        f"{args.loop}, Panda pads {args.pad_contact}, self-collision {args.self_collision}): held {held}/{len(trials)}, kept 1 s "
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

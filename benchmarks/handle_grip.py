"""Does the xArm6's gripper grip the kitchen's drawer handle? The executor's grip
(``worlds/kitchen/fixture_steps.py``: close the fingers on the bar, gripped if both touch it;
the pull that follows is kinematic) with the xArm's hand.

python benchmarks/handle_grip.py [--trials N] [--seed S] [--force N]

The bar (``scene.handle_bar``: 60 mm proud of the drawer's front, 100 mm long, 20 mm thick) is
static, 0.45 m ahead of the arm and 0.3 m above its root; the hand is set by IK horizontal
towards it, the fingers closing vertically, its TCP sent HANDLE_DEPTH = 10 mm in from the
bar's end and offset at random inside the region ``capture.py`` gives the Panda's, with the
xArm's pads: along the bar its half length plus a pad's half-width, across (the closing axis)
the bar's half thickness, along the approach from half the fingertips' reach outwards to the
palm meeting the bar's end inwards. The gripper closes by the ``follow`` coupling
(``xarm_gripper.py``) with the Panda's pad contact, for the executor's CLOSE_STEPS; reported:
gripped, the drive where it stopped, the pads' force, the coupling's error.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pybullet as pb
import pybullet_data
from gripper_hold import PANDA_PADS, quaternion
from xarm_gripper import (
    CLOSED,
    DRIVE,
    FINGERS,
    Coupling,
    Robot,
    loop_gap,
    loop_points,
    measure_geometry,
    palm_depth,
)

CLOSE_STEPS = 120  # the executor's (fixture_steps.py: CLOSE_STEPS, 0.5 s)
HANDLE_DEPTH = 0.01  # scene.py
BAR = (0.06, 0.10, 0.02)  # scene.handle_bar: depth along the approach, length, thickness
AHEAD, UP = 0.45, 0.30  # m: the bar's outer end ahead of the arm's root, and its height
# the hand horizontal towards +x (its z), the fingers closing vertically (its y)
TOWARDS = np.array([[0, 0, 1.0], [1, 0, 0], [0, 1, 0]])


def grip(robot: Robot, coupling: Coupling, tcp: np.ndarray, offset: np.ndarray, loops) -> dict:
    cid = robot.client
    half = [b / 2 for b in BAR]
    shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid)
    bar = pb.createMultiBody(0, shape, basePosition=[AHEAD + half[0], 0, UP], physicsClientId=cid)
    target = np.array([AHEAD + HANDLE_DEPTH, 0.0, UP]) + TOWARDS @ offset
    robot.set_gripper(0.0)
    robot.set_arm([0, -0.5, -1.0, 0, 1.5, 0])
    q, ik = robot.inverse(target, quaternion(TOWARDS), tcp)
    robot.set_arm(q)
    robot.hold_arm(q)
    coupling.drive(CLOSED)
    worst = 0.0
    for _ in range(CLOSE_STEPS):
        coupling.follow()
        pb.stepSimulation(physicsClientId=cid)
        worst = max(worst, coupling.error())
    contacts = [
        pb.getContactPoints(robot.body, bar, linkIndexA=robot.link[f], physicsClientId=cid)
        for f in FINGERS
    ]
    out = {
        "gripped": all(contacts),
        "drive": robot.gripper()[DRIVE],
        "force": sum(c[9] for cs in contacts for c in cs),
        "coupling": worst,
        "loop_mm": 1000 * loop_gap(robot, loops),
        "ik_mm": 1000 * ik,
    }
    pb.removeBody(bar, physicsClientId=cid)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--force", type=float, default=2.2, help="N m at the drive joint")
    parser.add_argument("--coupling", choices=("follow", "sides"), default="follow")
    args = parser.parse_args()
    cid = pb.connect(pb.DIRECT)
    pb.setGravity(0, 0, -9.81, physicsClientId=cid)
    pb.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"), physicsClientId=cid)
    robot = Robot.load(cid, self_collision=True)
    g = measure_geometry(robot)
    palm = palm_depth(robot, g, BAR[2] / 2, BAR[1] / 2)
    for f in FINGERS:
        pb.changeDynamics(robot.body, robot.link[f], physicsClientId=cid, **PANDA_PADS)
    coupling = Coupling(robot, args.coupling, args.force, 50.0, False)
    coupling.gain = 1.0
    loops = loop_points(robot)
    along = BAR[1] / 2 + g.pad_half_width
    across = BAR[2] / 2
    outwards, inwards = HANDLE_DEPTH + g.fingertip / 2, palm - HANDLE_DEPTH
    print(f"region: along ±{1000 * along:.1f} mm, across ±{1000 * across:.1f} mm, approach "
          f"-{1000 * outwards:.1f}..+{1000 * inwards:.1f} mm (palm {1000 * palm:.1f} mm)")  # fmt: skip
    rng = np.random.default_rng(args.seed)
    results = []
    for _ in range(args.trials):
        offset = np.array([rng.uniform(-along, along), rng.uniform(-across, across),
                           rng.uniform(-outwards, inwards)])  # fmt: skip
        r = grip(robot, coupling, g.tcp, offset, loops)
        results.append(r)
        print(f"  offset {np.round(1000 * offset, 1).tolist()} mm: "
              f"{'GRIPPED' if r['gripped'] else 'miss'} drive {r['drive']:.3f} force "
              f"{r['force']:.1f} N coupling {r['coupling']:.3f} rad loop {r['loop_mm']:.2f} mm "
              f"ik {r['ik_mm']:.2f} mm")  # fmt: skip
    print(
        f"handle {args.coupling} {args.force} N m: gripped {sum(r['gripped'] for r in results)}/{len(results)}"
    )
    pb.disconnect(cid)


if __name__ == "__main__":
    main()

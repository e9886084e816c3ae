"""How well Grip's declared success predicts picks in physics: for grasps of the pear on the
stove's counter at several heights and yaws, and several levels of joint noise δc and pose
noise δp, the probability ``grip_success`` predicts against the share of N picks that held in
PyBullet, each pick with fresh joint noise (the whole motion off by it, as the executor moves
it) and the pear's true position off the believed one
by the belief's error (x, y; its height is known), from a posture whose approach is clear (as
every plan's pick's is). The approach is driven in physics as the
executor drives it (``KitchenExecutor._grasp``). Prints a table (predicted, held ± its
binomial standard error) and the mean absolute error over the cases at the band's middle and
near its edges.

python benchmarks/grip_success.py [--picks 200] [--seed 0] [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.plugins import REGISTRY, Spread
from shycobra_cli.worlds.kitchen.approach import approach_into
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.world import KitchenWorld

PEAR = np.array([0.42, -1.72, 0.9, 0.0])  # its bottom centre on the stove's counter, yaw
GRASPS = [(0.0, 0.065), (1.2, 0.065), (2.4, 0.072), (0.6, 0.058), (1.8, 0.052), (0.3, 0.078)]
NOISE = [(0.001, 0.003), (0.003, 0.002), (0.010, 0.001)]  # (δc rad, δp m)


def planned_posture(world, position, rotation, rng, tries: int = 20):
    """An IK posture (1, n) for the hand's target whose approach is clear (the Approach
    constraint, which every plan's pick satisfies), or None."""
    approach = REGISTRY.find_constraint("Approach", "kitchen")
    for _ in range(tries):
        q, err = world.arm.inverse(position, rotation, "stove", rng, restarts=8)
        if err[0] < 0.002 and approach.function(world, "stove", q)[0] <= approach.tolerance:
            return q
    return None


def case(world, grip, rng, grasp, joint: float, pose: float, picks: int) -> dict:
    g = np.array([grasp], float)
    position, rotation = world.arm.tcp_targets("pear", PEAR[None], g)
    q = planned_posture(world, position, rotation, rng)
    if q is None:
        raise SystemExit(f"no posture for the grasp {grasp} whose approach is clear")
    spread = Spread({2: joint**2 * np.eye(q.shape[1]), 3: np.diag([pose**2, pose**2, 0, 0])})
    predicted = float(grip.success(world, "stove", "pear", q, PEAR[None], g, spread=spread)[0])
    # the executor's approach: from the pre-grasp the Approach check found for the commanded
    # posture, the whole motion moved by its joint noise (arm_motions.ArmMotions._move)
    planned = approach_into(
        world.arm, "stove", np.random.default_rng(0), q[0], shared_restarts=True
    )
    held = 0
    for _ in range(picks):
        true = PEAR.copy()
        true[:2] += pose * rng.standard_normal(2)
        world.place_object("pear", true[:3])
        off = joint * rng.standard_normal(q.shape[1])  # the motion's joint noise
        back, path = planned[0] + off, planned[1] + off
        executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, back.copy(), "stove")
        executor.restore(save=True)
        held += bool(executor._grasp("pear", path).ok)
    rate = held / picks
    return {
        "yaw": grasp[0],
        "height": grasp[1],
        "joint_noise": joint,
        "pose_noise": pose,
        "predicted": round(predicted, 3),
        "held": round(rate, 3),
        "se": round(float(np.sqrt(rate * (1 - rate) / picks)), 3),
        "picks": picks,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--picks", type=int, default=200, help="picks a case")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args()
    world = KitchenWorld.create(poses={"pear": tuple(PEAR)})
    world.at_station("stove")
    grip = REGISTRY.find_constraint("Grip", "kitchen")
    rng = np.random.default_rng(args.seed)
    rows = [
        case(world, grip, rng, grasp, joint, pose, args.picks)
        for joint, pose in NOISE
        for grasp in GRASPS
    ]
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print("yaw  height  δc (mrad) δp (mm) predicted held (± SE)")
    for r in rows:
        print(
            f"{r['yaw']:<4} {1000 * r['height']:<7.0f} {1000 * r['joint_noise']:<9.0f} "
            f"{1000 * r['pose_noise']:<7.0f} {r['predicted']:<9.2f} {r['held']:.2f} ± {r['se']:.2f}"
        )
    for name, keep in (
        ("the band's middle (58-72 mm)", lambda r: 0.055 < r["height"] < 0.075),
        ("near its edges", lambda r: not 0.055 < r["height"] < 0.075),
    ):
        chosen = [r for r in rows if keep(r)]
        error = np.mean([abs(r["predicted"] - r["held"]) for r in chosen])
        bias = np.mean([r["predicted"] - r["held"] for r in chosen])
        print(f"{name}: mean |predicted - held| {error:.3f}, mean predicted - held {bias:+.3f}")


if __name__ == "__main__":
    main()

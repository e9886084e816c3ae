"""Cost of the kitchen's PyBullet primitives (the physics side: execution and validation) — a
collision check, an IK solve — and of a motion plan on the batched model inference uses
(``benchmarks/geometry.py`` measures that model itself).

python benchmarks/kitchen_primitives.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from shycobra_cli.worlds.kitchen.arm import DOWN
from shycobra_cli.worlds.kitchen.generators import FreeSpace
from shycobra_cli.worlds.kitchen.motion import plan_path
from shycobra_cli.worlds.kitchen.world import KitchenWorld


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    rng = np.random.default_rng(0)
    world = KitchenWorld.create()
    robot = world.robot
    HOME = world.arm.home
    world.at_station("cabinet")
    ignore = set(world.bodies.movables.values())

    n = 2000
    qs = np.clip(HOME + 0.3 * rng.standard_normal((n, world.arm.dof)), robot.lower, robot.upper)
    t0 = time.perf_counter()
    for q in qs:
        robot.set_arm(q)
        robot.penetration(ignore)
    check = (time.perf_counter() - t0) / n
    print(
        f"collision check (reset joints + performCollisionDetection + contacts): {1e6 * check:.0f} µs"
    )

    targets = [
        np.array([1.0 + 0.3 * rng.random(), 0.4 * rng.random() - 0.2, 0.8 + 0.2 * rng.random()])
        for _ in range(200)
    ]
    t0 = time.perf_counter()
    errors = [robot.inverse(p, DOWN, rng)[1] for p in targets]
    ik = (time.perf_counter() - t0) / len(targets)
    ok = np.mean(np.array(errors) < 0.004)
    print(
        f"IK with FK verification (up to 6 restarts): {1e3 * ik:.2f} ms a solve, {100 * ok:.0f}% within 4 mm"
    )

    free = FreeSpace(world, "cabinet", "drawer2")
    arm = world.arm
    t0, solved, runs = time.perf_counter(), 0, 20
    down = np.diag([1.0, -1.0, -1.0])
    for _ in range(runs):
        goal, _ = arm.inverse(np.array([[1.27, 0.0, 0.84]]), down[None], "cabinet", rng)
        solved += plan_path(HOME, goal[0], arm.lower, arm.upper, free.states, rng) is not None
    print(
        f"motion plan HOME → into the open drawer (straight line first, RRT-Connect): "
        f"{1e3 * (time.perf_counter() - t0) / runs:.0f} ms, {solved}/{runs} found"
    )


if __name__ == "__main__":
    main()

"""How picks lift in physics: each movable grasped where it stands (the tray also with the
pear in its load area), the closed hand raised 3 cm by the executor's pick; how far the object
rose with it, how far it tilted and turned, and what the executor decided.

python benchmarks/lift.py [--grip N]   (N: every object's grip force instead of its own)
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.geometry import carried_pose
from shycobra_cli.worlds.kitchen.scene import default_scene
from shycobra_cli.worlds.kitchen.world import KitchenWorld

# object, station, where it stands (bottom centre, yaw; None: the scene's start pose), grasp
CASES = [
    ("pear", "stove", (0.42, -1.72, 0.9, 0.0), (0.0, 0.06)),
    ("cup", "sink", None, (0.0, 0.065)),
    ("tray", "stove", None, (0.0, 0.045)),
    ("tray+pear", "stove", None, (0.0, 0.045)),
]


def lift(world: KitchenWorld, obj: str, station: str, pose, g, loaded: bool) -> dict:
    if pose is not None:
        world.place_object(obj, pose)
    p = world.object_pose(obj)
    world.at_station(station)
    clear = lambda q: world.penetration_at(q) < 0.002  # noqa: E731
    g = np.array(g)
    q, err = world.robot.inverse(
        *world.tcp_target(obj, p, g), np.random.default_rng(1), restarts=20, accept=clear
    )
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), np.random.default_rng(0), q, station)
    if loaded:
        t = world.movable(obj)
        x, y, _ = t.load_disc()
        on = carried_pose(np.array([[x, y, t.load_height, 0.0]]), np.zeros((1, 4)), p[None])
        world.place_object("pear", on[0])
        executor.riders[obj] = [("pear", world.frame_on(obj, "pear"))]
    executor.restore(save=True)
    before = world.object_frame(obj)
    outcome = executor._grasp(obj)
    after = world.object_frame(obj)
    turn = after.rotation @ before.rotation.T
    return {
        "ik_mm": 1000 * err,
        "rose_mm": 1000 * (after.position[2] - before.position[2]),
        "tilt_deg": float(np.degrees(np.arccos(np.clip(after.rotation[2, 2], -1, 1)))),
        "turn_mrad": 1000 * float(np.arctan2(turn[1, 0], turn[0, 0])),
        "outcome": outcome.detail,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grip", type=float, help="grip force (N a finger) for every object")
    args = parser.parse_args()
    scene = default_scene()
    if args.grip is not None:
        movables = {
            n: dataclasses.replace(m, grip_force=args.grip) for n, m in scene.movables.items()
        }
        scene = dataclasses.replace(scene, movables=movables)
    print(f"{'object':<10} {'IK mm':>6} {'rose mm':>8} {'tilt °':>7} {'turn mrad':>10}  outcome")
    for name, station, pose, g in CASES:
        obj, loaded = name.split("+")[0], "+" in name
        row = lift(KitchenWorld.create(scene), obj, station, pose, g, loaded)
        print(
            f"{name:<10} {row['ik_mm']:6.1f} {row['rose_mm']:8.1f} {row['tilt_deg']:7.2f} "
            f"{row['turn_mrad']:10.1f}  {row['outcome']}"
        )


if __name__ == "__main__":
    main()

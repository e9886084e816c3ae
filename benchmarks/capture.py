"""The capture region of a pick: how far off its nominal top grasp the hand may land and
still hold the pear, per axis of the hand, with the approach driven in physics.

The pear stands on the stove's counter; the nominal grasp closes on its axis at the middle of
its grasp band (yaw 0, 65 mm up). The hand's target is moved along one axis of the hand — the
fingers' closing axis, the pads' width (horizontal, across the closing axis), the vertical —
solved by IK, and the executor's pick (``KitchenExecutor._grasp``) runs from the hand backed
off 8 cm up its approach axis, driven into place along the executor's straight line
(``approach.approach_into``) in physics, with no joint noise.
For each axis and sign, the largest offset up to which every pick in the sweep held (and the
first that did not, with the executor's reason).

python benchmarks/capture.py [--json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.worlds.kitchen.approach import approach_into
from shycobra_cli.worlds.kitchen.bullet import pb
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.world import KitchenWorld

POSE = (0.42, -1.72, 0.9, 0.0)  # the pear's bottom centre on the stove's counter, yaw
STATION = "stove"
GRASP = (0.0, 0.065)  # yaw, height from the bottom: the middle of the band (0.05, 0.08)
# axis name, column of the hand's rotation (sign: + is that column, "vertical" + is up),
# step and largest offset swept (m)
AXES = [
    ("closing", 1, 1.0, 0.001, 0.012),
    ("pads", 0, 1.0, 0.002, 0.05),
    ("vertical", 2, -1.0, 0.002, 0.07),
]
# the old behaviour (the hand set kinematically at the grasp, a finger inside the pear pushed
# out): docs/noise.md before the approach was driven in physics
OLD = {"closing": "±30 mm", "pads": "25-30 mm", "vertical": "not measured"}


class Sweep:
    def __init__(self) -> None:
        self.world = KitchenWorld.create(poses={"pear": POSE})
        self.world.at_station(STATION)
        self.start = pb.saveState(physicsClientId=self.world.client)
        p, g = np.array([POSE]), np.array([GRASP])
        position, rotation = self.world.arm.tcp_targets("pear", p, g)
        self.position, self.rotation = position[0], rotation[0]
        rng = np.random.default_rng(1)
        q, err = self.world.arm.inverse(position, rotation, STATION, rng, restarts=8)
        assert err[0] < 0.004, f"no IK for the nominal grasp ({1000 * err[0]:.1f} mm)"
        self.nominal = q[0]

    def pick(self, offset: np.ndarray) -> tuple[bool, str, float]:
        """The pick with the hand's target moved by ``offset`` (world, m): held, the outcome,
        the IK's error (m)."""
        w, rng = self.world, np.random.default_rng(0)
        pb.restoreState(self.start, physicsClientId=w.client)
        target = (self.position + offset)[None]
        q, err = w.arm.inverse(target, self.rotation[None], STATION, rng, near=self.nominal)
        into = approach_into(w.arm, STATION, rng, q[0])  # as the executor approaches
        if into is None:
            return False, "no backed-off configuration", float(err[0])
        back, path = into
        executor = KitchenExecutor(w, NoiseModel(0.0, 0.0), rng, back.copy(), STATION)
        executor.restore(save=True)
        outcome = executor._grasp("pear", path)
        pb.removeState(executor._saved, physicsClientId=w.client)
        return outcome.ok, outcome.detail, float(err[0])

    def axis(self, column: int, sign: float, step: float, limit: float) -> dict:
        direction = sign * self.rotation[:, column]
        out = {}
        for side in (1, -1):
            held, first, trials = 0.0, None, []
            for k in range(1, int(round(limit / step)) + 1):
                d = side * k * step
                ok, detail, err = self.pick(d * direction)
                trials.append({"offset_mm": 1000 * d, "held": ok, "outcome": detail})
                if ok and first is None:
                    held = abs(d)
                elif not ok and first is None:
                    first = {"offset_mm": 1000 * d, "outcome": detail, "ik_mm": 1000 * err}
                    if len(trials) > 2 and not any(t["held"] for t in trials[-3:]):
                        break  # three misses in a row: the region ends here
            out["+" if side > 0 else "-"] = {
                "held_mm": 1000 * held,
                "first_miss": first,
                "trials": trials,
            }
        return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    sweep = Sweep()
    _, detail, _ = sweep.pick(np.zeros(3))
    result = {
        "pose": POSE,
        "grasp": GRASP,
        "nominal": detail,
        "axes": {name: sweep.axis(c, s, step, lim) for name, c, s, step, lim in AXES},
        "old": OLD,
    }
    if args.json:
        print(json.dumps(result, indent=1))
        return
    print(f"pear at {POSE} on the counter, grasp {GRASP}: nominal pick: {detail}")
    print(f"{'axis':<9} {'held + mm':>9} {'held - mm':>9}  {'old':<13} first miss (+ / -)")
    for name, sides in result["axes"].items():
        misses = [
            "-"
            if sides[s]["first_miss"] is None
            else f"{sides[s]['first_miss']['offset_mm']:+.0f}: {sides[s]['first_miss']['outcome']}"
            for s in "+-"
        ]
        print(
            f"{name:<9} {sides['+']['held_mm']:9.0f} {sides['-']['held_mm']:9.0f}  "
            f"{OLD[name]:<13} {' / '.join(misses)}"
        )


if __name__ == "__main__":
    main()

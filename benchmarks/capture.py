"""The capture region of a pick, a handle's grip and a button's press: how far off where it
was sent the hand may land and the step still take, per axis of the hand, with the approach
driven in physics.

``--target pear`` (the default): the pear stands on the stove's counter; the nominal grasp
closes on its axis at the middle of its grasp band (yaw 0, 65 mm up). ``--target handle``:
the middle drawer's handle bar, closed, from the cabinet. ``--target tap`` / ``cook``: the
buttons, pressed from above with the fingers closed. The hand's target is moved along one axis
of the hand, solved by IK, and the executor's step (``KitchenExecutor._grasp``,
``_grip_handle``, ``_press``) runs from the hand backed off 8 cm up its approach axis, driven
into place along the executor's straight line (``approach.approach_into``) in physics, with no
joint noise. For each axis and sign, the largest offset up to which every try in the sweep
took (and the first that did not, with the executor's reason), beside the region the
constraints assume (``capture.py``).

python benchmarks/capture.py [--target pear|handle|tap|cook] [--json]
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.worlds.kitchen.approach import approach_into
from shycobra_cli.worlds.kitchen.bullet import pb
from shycobra_cli.worlds.kitchen.capture import Capture, HandRegion
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.geometry import axis_angle_matrix, matrix_from_quaternion
from shycobra_cli.worlds.kitchen.scene import handle_bar
from shycobra_cli.worlds.kitchen.world import KitchenWorld

POSE = (0.42, -1.72, 0.9, 0.0)  # the pear's bottom centre on the stove's counter, yaw
GRASP = (0.0, 0.065)  # yaw, height from the bottom: the middle of the band (0.05, 0.08)
DRAWER = "drawer2"
NO_PRE_GRASP = "no backed-off configuration"
# the old behaviour (the hand set kinematically at the grasp, a finger inside the pear pushed
# out; a handle or button judged by the hand's pose error within 5 + 10 mm): docs/noise.md
# before the approaches were driven in physics
OLD = {
    "pear": {"closing": "±30 mm", "pads": "25-30 mm", "vertical": "not measured"},
    "handle": {"bar": "±15 mm", "closing": "±15 mm", "depth": "±15 mm"},
    "tap": {"x": "±15 mm", "y": "±15 mm", "depth": "±15 mm"},
    "cook": {"x": "±15 mm", "y": "±15 mm", "depth": "±15 mm"},
}


@dataclass(frozen=True)
class Axis:
    name: str
    column: int  # of the hand's rotation
    sign: float  # + along that column (the pear's "vertical": + is up)
    step: float  # m
    limit: float  # m swept each way
    model: tuple[float, float]  # the region's extent the constraints assume, - and + (m)


@dataclass(frozen=True)
class Target:
    """What the hand is sent to: the world, the station, the hand's nominal target, the
    executor's step run from the backed-off posture along the approach, and the axes."""

    world: KitchenWorld
    station: str
    position: np.ndarray
    rotation: np.ndarray
    run: Callable[[KitchenExecutor, np.ndarray], object]
    axes: tuple[Axis, ...]
    tilt: float  # rad the region allows off the approach axis


def pear_target() -> Target:
    world = KitchenWorld.create(poses={"pear": POSE})
    position, rotation = world.arm.tcp_targets("pear", np.array([POSE]), np.array([GRASP]))
    c = Capture.of(world.movable("pear"), world.arm.robot.gripper)
    low, high = c.band
    axes = (
        Axis("closing", 1, 1.0, 0.001, 0.012, (c.closing, c.closing)),
        Axis("pads", 0, 1.0, 0.002, 0.05, (c.across, c.across)),
        Axis("vertical", 2, -1.0, 0.002, 0.07, (GRASP[1] - low, high - GRASP[1])),
    )
    return Target(
        world,
        "stove",
        position[0],
        rotation[0],
        lambda ex, path: ex._grasp("pear", path),
        axes,
        c.tilt,
    )


def _hand_axes(names, region: HandRegion, steps, limits) -> tuple[Axis, ...]:
    return tuple(
        Axis(name, k, 1.0, steps[k], limits[k], (-region.low[k], region.high[k]))
        for k, name in enumerate(names)
    )


def handle_target() -> Target:
    world = KitchenWorld.create()
    (position, quaternion), _ = world.handle_targets(DRAWER)
    region = HandRegion.of_handle(handle_bar(world.drawer(DRAWER))[1], world.arm.robot.gripper)
    axes = _hand_axes(
        ("bar", "closing", "depth"), region, (0.005, 0.002, 0.002), (0.07, 0.04, 0.04)
    )
    run = lambda ex, path: ex._grip_handle(DRAWER, path)  # noqa: E731
    return Target(
        world, "cabinet", position, matrix_from_quaternion(quaternion), run, axes, region.tilt
    )


def button_target(button: str) -> Target:
    world = KitchenWorld.create()
    station = {"tap": "sink", "cook": "stove"}[button]
    position, quaternion = world.button_target(button)
    region = HandRegion.of_button(world.scene.buttons[button], world.arm.robot.gripper)
    axes = _hand_axes(("x", "y", "depth"), region, (0.002, 0.002, 0.001), (0.04, 0.04, 0.012))
    run = lambda ex, path: ex._press(button, path)  # noqa: E731
    return Target(
        world, station, position, matrix_from_quaternion(quaternion), run, axes, region.tilt
    )


class Sweep:
    def __init__(self, target: Target) -> None:
        self.target = target
        self.world = target.world
        self.world.at_station(target.station)
        self.start = pb.saveState(physicsClientId=self.world.client)
        rng = np.random.default_rng(1)
        q, err = self.world.arm.inverse(
            target.position[None], target.rotation[None], target.station, rng, restarts=8
        )
        assert err[0] < 0.004, f"no IK for the nominal target ({1000 * err[0]:.1f} mm)"
        self.nominal = q[0]

    def attempt(
        self, offset: np.ndarray, turn: np.ndarray | None = None
    ) -> tuple[bool, str, float]:
        """The step with the hand's target moved by ``offset`` (world, m) and turned by
        ``turn`` (a rotation in the hand's frame, about the grasp point): whether it took,
        the outcome, the IK's error (m)."""
        w, t, rng = self.world, self.target, np.random.default_rng(0)
        pb.restoreState(self.start, physicsClientId=w.client)
        goal = (t.position + offset)[None]
        rotation = t.rotation if turn is None else t.rotation @ turn
        q, err = w.arm.inverse(goal, rotation[None], t.station, rng, near=self.nominal)
        into = approach_into(w.arm, t.station, rng, q[0])  # as the executor approaches
        if into is None:
            return False, NO_PRE_GRASP, float(err[0])
        back, path = into
        executor = KitchenExecutor(w, NoiseModel(0.0, 0.0), rng, back.copy(), t.station)
        executor.restore(save=True)
        outcome = t.run(executor, path)
        pb.removeState(executor._saved, physicsClientId=w.client)
        return outcome.ok, outcome.detail or "took", float(err[0])

    def axis(self, axis: Axis) -> dict:
        direction = axis.sign * self.target.rotation[:, axis.column]
        out = {}
        for side in (1, -1):
            held, first, trials = 0.0, None, []
            for k in range(1, int(round(axis.limit / axis.step)) + 1):
                d = side * k * axis.step
                ok, detail, err = self.attempt(d * direction)
                trials.append({"offset_mm": 1000 * d, "took": ok, "outcome": detail})
                if ok and first is None:
                    held = abs(d)
                elif not ok and first is None:
                    first = {"offset_mm": 1000 * d, "outcome": detail, "ik_mm": 1000 * err}
                if len(trials) > 2 and not any(t["took"] for t in trials[-3:]):
                    break  # three misses in a row: the region ends here
            out["+" if side > 0 else "-"] = {
                "held_mm": 1000 * held,
                "first_miss": first,
                "model_mm": 1000 * axis.model[0 if side < 0 else 1],
                "trials": trials,
            }
        return out

    def turns(self, limit: float = 0.4, step: float = 0.05) -> dict:
        """For each of the hand's axes and sign, the largest turn about it (rad, at the
        grasp point) up to which every try took (a turn IK misses, for the grasp or its
        pre-grasp, is skipped), and the first that did not."""
        out = {}
        for k, name in enumerate("xyz"):
            for side in (1, -1):
                held, first = 0.0, None
                for n in range(1, int(round(limit / step)) + 1):
                    a = side * n * step
                    ok, detail, err = self.attempt(np.zeros(3), axis_angle_matrix(np.eye(3)[k], a))
                    if err > 0.002 or detail == NO_PRE_GRASP:
                        continue  # an IK miss, not the step's
                    if ok and first is None:
                        held = abs(a)
                    elif not ok and first is None:
                        first = {"rad": a, "outcome": detail}
                out[f"{name}{'+' if side > 0 else '-'}"] = {"held_rad": held, "first_miss": first}
        return out


TARGETS = {
    "pear": pear_target,
    "handle": handle_target,
    "tap": lambda: button_target("tap"),
    "cook": lambda: button_target("cook"),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", choices=sorted(TARGETS), default="pear")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    target = TARGETS[args.target]()
    sweep = Sweep(target)
    _, detail, _ = sweep.attempt(np.zeros(3))
    result = {
        "target": args.target,
        "nominal": detail,
        "axes": {a.name: sweep.axis(a) for a in target.axes},
        "turns": sweep.turns(),
        "tilt_model_rad": target.tilt,
        "old": OLD[args.target],
    }
    if args.json:
        print(json.dumps(result, indent=1))
        return
    print(f"{args.target}: the nominal attempt: {detail}")
    print(
        f"{'axis':<9} {'took + mm':>9} {'model +':>8} {'took - mm':>9} {'model -':>8}  "
        f"{'old':<13} first miss (+ / -)"
    )
    for name, sides in result["axes"].items():
        misses = [
            "-"
            if sides[s]["first_miss"] is None
            else f"{sides[s]['first_miss']['offset_mm']:+.0f}: {sides[s]['first_miss']['outcome']}"
            for s in "+-"
        ]
        print(
            f"{name:<9} {sides['+']['held_mm']:9.0f} {sides['+']['model_mm']:8.0f} "
            f"{sides['-']['held_mm']:9.0f} {sides['-']['model_mm']:8.0f}  "
            f"{OLD[args.target][name]:<13} {' / '.join(misses)}"
        )
    print(f"turns about the hand's axes at the grasp point (the model: tilt {target.tilt} rad)")
    for name, turn in result["turns"].items():
        miss = turn["first_miss"]
        shown = "-" if miss is None else f"{miss['rad']:+.2f}: {miss['outcome']}"
        print(f"{name:<3} took to {turn['held_rad']:.2f} rad; first miss {shown}")


if __name__ == "__main__":
    main()

"""Replay a bound plan in the PyBullet kitchen and check it with finer tools than inference
uses: trajectories collision-checked at fine resolution (with the held object), grasps that
reach the object, and placements released and simulated until the object settles."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...language.syntax import And, Atom, Not
from ..via_points import dense_path
from .bullet import pb
from .world import KitchenWorld

FINE_STATES = 12  # states per trajectory segment in validation (inference uses 2)
SETTLE_STEPS = 480  # 2 s of physics at 240 Hz after a release
COLLISION_TOLERANCE = 0.004  # m
GRASP_TOLERANCE = 0.01  # m between where the hand closes and where it should
PLACE_TOLERANCE = 0.02  # m the object may move while it settles


@dataclass
class Issue:
    step: int
    action: str
    what: str

    def __str__(self) -> str:
        return f"step {self.step} ({self.action}): {self.what}"


@dataclass
class ValidationReport:
    checks: int = 0
    issues: list[Issue] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.issues

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "checks": self.checks,
            "issues": [str(i) for i in self.issues],
            "seconds": round(self.seconds, 3),
        }


def _literals(effect):
    parts = effect.parts if isinstance(effect, And) else (effect,)
    for part in parts:
        if isinstance(part, Atom):
            yield True, part
        elif isinstance(part, Not) and isinstance(part.operand, Atom):
            yield False, part.operand


def validate(world: KitchenWorld, task, plan) -> ValidationReport:
    """Replay ``plan`` (a BoundPlan) from the task's initial state; collect what fails."""
    t0 = time.perf_counter()
    report = ValidationReport()
    net, values = plan.network, plan.inference.assignment
    station = next(a.args[0] for a in task.problem.init if a.predicate == "robot-at")
    world.at_station(station)
    world.set_open_drawer(None)
    for atom in task.problem.init:
        if atom.predicate == "at" and atom.args[1] in values:
            world.place_object(atom.args[0], values[atom.args[1]])
    held: tuple[str, np.ndarray] | None = None
    for k, (step, binding) in enumerate(
        zip(plan.symbolic.skeleton.steps, net.step_bindings), start=1
    ):
        env = {**step.symbolic, **{p: values[net.variables[v].name] for p, v in binding.items()}}
        name = str(step)
        if {"?q0", "?t", "?q"} <= env.keys():
            report.checks += 1
            depth = _fine_path_depth(world, env["?q0"], env["?t"], env["?q"], held)
            if depth > COLLISION_TOLERANCE:
                report.issues.append(
                    Issue(k, name, f"trajectory in collision ({1000 * depth:.1f} mm deep)")
                )
        for positive, atom in _literals(step.action.effect):
            args = [env.get(a, a) for a in atom.args]
            if atom.predicate == "robot-at" and positive:
                world.at_station(args[0])
            elif atom.predicate == "open":
                world.set_open_drawer(args[0] if positive else None)
            elif atom.predicate == "holding" and positive:
                report.checks += 1
                obj, g = args
                pos, _ = world.robot.tcp_pose(env["?q"])
                target, _ = world.tcp_target(obj, world.object_bottom(obj), g)
                miss = float(np.linalg.norm(pos - target))
                if miss > GRASP_TOLERANCE:
                    report.issues.append(
                        Issue(
                            k, name, f"the hand closes {1000 * miss:.0f} mm from the grasp on {obj}"
                        )
                    )
                held = (obj, g)
            elif atom.predicate == "at" and positive and held is not None:
                report.checks += 1
                obj, p = args
                report.issues.extend(_release(world, k, name, obj, held[1], env["?q"], p))
                held = None
    report.seconds = time.perf_counter() - t0
    return report


def _fine_path_depth(world: KitchenWorld, q0, t, q1, held) -> float:
    states = dense_path(q0[None], t[None], q1[None], per_segment=FINE_STATES)[0]
    return max(world.penetration_at(q, held) for q in states)


def _release(world: KitchenWorld, k: int, name: str, obj: str, g, q, p) -> list[Issue]:
    """Open the hand at q, let physics run, check the object settled at (near) p."""
    pos, _ = world.robot.tcp_pose(q)
    start = pos - [0, 0, g[1]]
    world.place_object(obj, start + np.array([0, 0, 0.003]))
    world.robot.set_fingers(0.04)
    body = world.bodies.movables[obj]
    for _ in range(SETTLE_STEPS):
        pb.stepSimulation(physicsClientId=world.client)
    rest = world.object_bottom(obj)
    speed = np.linalg.norm(pb.getBaseVelocity(body, physicsClientId=world.client)[0])
    issues = []
    drift = float(np.linalg.norm(rest - p))
    if drift > PLACE_TOLERANCE:
        issues.append(Issue(k, name, f"{obj} settled {1000 * drift:.0f} mm from its placement"))
    if speed > 0.01:
        issues.append(Issue(k, name, f"{obj} is still moving ({speed:.2f} m/s) after the release"))
    return issues

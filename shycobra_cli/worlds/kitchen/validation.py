"""Replay a bound plan in the PyBullet kitchen and check it with finer tools than inference
uses: trajectories collision-checked at fine resolution (with the held object), grasps that
reach the object, and placements released and simulated until the object settles."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...language.syntax import effect_literals
from ...repair import Refusal
from ..via_points import dense_path
from .approach import APPROACH, approach_start
from .bullet import pb
from .capture import Capture
from .drawer_contents import slide_contents
from .geometry import Frame, matrix_from_quaternion
from .scene import RELEASE_OPENING
from .session import KitchenSession

FINE_STATES = 12  # states per trajectory segment in validation (inference uses 2)
SETTLE_STEPS = 480  # 2 s of physics at 240 Hz after a release
COLLISION_TOLERANCE = 0.004  # m
# m the hand may close outside the pick's capture region (capture.py: the region physics holds
# the object in, its edge measured to within 1-2 mm; benchmarks/capture.py)
GRASP_TOLERANCE = 0.002
PLACE_TOLERANCE = 0.02  # m the object may move while it settles
SCALE = 0.003  # m: a refusal factor's scale, the collision constraints' (CFree's)


@dataclass
class Issue:
    step: int
    action: str
    what: str
    # what of the step's binding physics refused, as values a rebinding keeps out of
    refusal: Refusal | None = field(default=None, repr=False, compare=False)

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

    @property
    def refusals(self) -> list[Refusal]:
        return [i.refusal for i in self.issues if i.refusal is not None]

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "checks": self.checks,
            "issues": [str(i) for i in self.issues],
            "seconds": round(self.seconds, 3),
        }


@dataclass(frozen=True)
class Motion:
    """A motion as the replay checked it: step k's states (S, dof) at the station, the drawers
    as ``drawer`` says, holding ``held`` = (object, grasp) or nothing, with ``load`` riding on
    the held carrier, and the deepest penetration physics found at each state (S,)."""

    step: int
    station: str
    drawer: str | None
    held: tuple[str, np.ndarray] | None
    load: tuple[str, ...]
    states: np.ndarray
    depths: np.ndarray
    # the movables that were obstacles, and where (x, y, z, yaw); the object the motion
    # picks is none from state ``approach`` on
    obstacles: dict = field(default_factory=dict)
    picked: str | None = None
    approach: int = 0


def validate(world: KitchenSession, task, plan, on_motion=None) -> ValidationReport:
    """Replay ``plan`` (a BoundPlan) from the task's initial state; collect what fails.
    ``on_motion``: called with each ``Motion`` checked (benchmarks/geometry.py measures the
    arm's model on them)."""
    t0 = time.perf_counter()
    report = ValidationReport()
    net, values = plan.network, plan.inference.assignment
    station = next(a.args[0] for a in task.problem.init if a.predicate == "robot-at")
    world.at_station(station)
    world.set_open_drawer(None)
    for atom in task.problem.init:
        if atom.predicate == "at" and atom.args[1] in values:
            world.place_object(atom.args[0], values[atom.args[1]])
    slide_contents(world, None, None)  # the drawers closed, with what lies in them
    held: tuple[str, np.ndarray] | None = None
    riders: dict[str, list[tuple[str, Frame]]] = {}  # carrier -> (object, frame on it)
    for k, (step, binding) in enumerate(
        zip(plan.symbolic.skeleton.steps, net.step_bindings), start=1
    ):
        env = {**step.symbolic, **{p: values[net.variables[v].name] for p, v in binding.items()}}
        name = str(step)
        load = riders.get(held[0], []) if held is not None else []
        if {"?q0", "?t", "?q"} <= env.keys():
            report.checks += 1
            motion = (env["?q0"], env["?t"], env["?q"])
            picked = _picked(step, env)
            states, depths, cut = _fine_path_depths(world, *motion, held, load, station, picked)
            depth = float(np.max(depths))
            if on_motion is not None:
                riding = tuple(obj for obj, _ in load)
                others = {o: world.object_pose(o) for o in _obstacles(world, held, riding)}
                on_motion(
                    Motion(
                        k,
                        station,
                        world.open_drawer,
                        held,
                        riding,
                        states,
                        depths,
                        others,
                        picked,
                        cut,
                    )
                )
            if depth > COLLISION_TOLERANCE:
                what = f"trajectory in collision ({1000 * depth:.1f} mm deep)"
                refusal = _motion_refusal(world, k, states, depths, held, what)
                report.issues.append(Issue(k, name, what, refusal))
        for positive, atom in effect_literals(step.action.effect):
            args = [env.get(a, a) for a in atom.args]
            if atom.predicate == "robot-at" and positive:
                station = args[0]
                world.at_station(station)
            elif atom.predicate == "open":
                slide_contents(
                    world, args[0] if positive else None, None if held is None else held[0]
                )
            elif atom.predicate == "loaded" and positive:
                obj, carrier = args[0], args[1]
                riders.setdefault(carrier, []).append((obj, world.frame_on(carrier, obj)))
            elif atom.predicate == "loaded":
                riders[args[1]] = [r for r in riders.get(args[1], []) if r[0] != args[0]]
            elif atom.predicate == "holding" and positive:
                report.checks += 1
                obj, g = args
                miss = pick_miss(world, obj, env["?q"], g)
                if miss:
                    outside = _capture_margin(world, obj, env["?q"], g)
                    refusal = _hand_refusal(world, k, env["?q"], -outside - GRASP_TOLERANCE, miss)
                    report.issues.append(Issue(k, name, miss, refusal))
                held = (obj, g)
            elif atom.predicate == "at" and positive and held is not None and args[0] == held[0]:
                report.checks += 1
                obj, p = args
                report.issues.extend(
                    _release(world, k, name, obj, held[1], env["?q"], p, riders.get(obj, []))
                )
                held = None
    report.seconds = time.perf_counter() - t0
    return report


def pick_miss(world: KitchenSession, obj: str, q, g) -> str:
    """Why the open hand at q does not have the object, where it is now, inside the capture
    region of grasp g (capture.py, within GRASP_TOLERANCE), else ''. The offset is measured
    as Grip measures it: on a round body along the hand's own closing axis (the fingers close
    where the hand is turned: a twist about the approach axis is free), on a carrier's handle
    along the grasp's. Measured along the grasp's axis for every object, a pear approached
    turned, 18 mm off along the hand's pads — held in physics, 15 mm inside the region —
    would read as "13 mm outside its capture region" (serve-meal seed 0)."""
    margin = _capture_margin(world, obj, q, g)
    if margin >= -GRASP_TOLERANCE:
        return ""
    pos, _ = world.robot.tcp_pose(q)
    target, _ = world.tcp_target(obj, world.object_pose(obj), g)
    miss = float(np.linalg.norm(pos - target))
    return (
        f"the hand closes {1000 * miss:.0f} mm from the grasp on {obj}, "
        f"{-1000 * margin:.0f} mm outside its capture region"
    )


def _capture_margin(world: KitchenSession, obj: str, q, g) -> float:
    """How far (m) inside grasp g's capture region of the object where it is now the open
    hand at q is (negative: outside), measured as ``pick_miss`` says."""
    pos, quaternion = world.robot.tcp_pose(q)
    target, target_q = world.tcp_target(obj, world.object_pose(obj), g)
    capture = Capture.of(world.movable(obj), world.arm.robot.gripper)
    axes = quaternion if capture.twist is None else target_q
    closing = matrix_from_quaternion(axes)[:, 1]
    return float(capture.margin((pos - target)[None], closing[None], np.array([g[1]]))[0])


def _hand_refusal(world: KitchenSession, k: int, q, radius: float, what: str) -> Refusal:
    """The step's end configuration q refused within ``radius`` (m) of the hand's travel:
    turning the joints by Δ moves the hand by at most Σ reach_j |Δ_j| (the arm's joint
    reach), so a q that near puts the hand where q did, to within ``radius``."""
    return Refusal(
        step=k,
        params=("?q",),
        arg_types=("conf",),
        states=np.asarray(q, float)[None],
        radius=np.array([max(radius, 0.0)]),
        weights=world.arm.joint_reach(),
        trace=_as_state,
        scale=SCALE,
        reason=what,
    )


def _as_state(q: np.ndarray) -> np.ndarray:
    return np.asarray(q)[:, None]


def _fine_states(q0, t, q1) -> np.ndarray:
    """(M, S, dof) the states validation checks along each path (M, ·)."""
    return dense_path(q0, t, q1, per_segment=FINE_STATES)


def _picked(step, env) -> str | None:
    """The object the step picks (its effect: holding it), if it picks one."""
    for positive, atom in effect_literals(step.action.effect):
        if atom.predicate == "holding" and positive:
            return str(env.get(atom.args[0], atom.args[0]))
    return None


def _fine_path_depths(world: KitchenSession, q0, t, q1, held, load, station: str, picked=None):
    """The path's states (S, dof), the deepest penetration (S,) at each, of the arm, the held
    object and what rides on it, into the kitchen and into every other movable — but the
    object ``picked`` in the pick's last APPROACH m, where the fingers close around it (the
    approach the executor drives in physics) — and the state that approach starts at."""
    states = _fine_states(q0[None], t[None], q1[None])[0]
    riding = tuple(obj for obj, _ in load)
    others = _obstacles(world, held, riding)
    cut = len(states)
    if picked is not None:
        cut = approach_start(world.arm.tcp(states, station)[0], APPROACH)
    depths = np.zeros(len(states))
    for s, q in enumerate(states):
        obstacles = others if s < cut else tuple(o for o in others if o != picked)
        if held is not None:
            world.robot.set_arm(q)
            world.place_held(held[0], q, held[1], arm_set=True)
            world.place_load(held[0], load)
        depths[s] = world.penetration_at(q, held, obstacles, riding)
        for obj in riding:
            depths[s] = max(depths[s], world.body_penetration(obj, obstacles))
    return states, depths, cut


def _obstacles(world: KitchenSession, held, riding) -> tuple[str, ...]:
    """The movables a motion must keep out of: all but the one held and what rides on it."""
    holding = None if held is None else held[0]
    return tuple(o for o in world.scene.movables if o not in riding and o != holding)


def _motion_refusal(world: KitchenSession, k: int, states, depths, held, what: str) -> Refusal:
    """The motion's states physics found deeper than COLLISION_TOLERANCE, each refused
    within a certificate: turning the joints by Δ moves the arm and what it holds by at most
    Σ reach_j |Δ_j| (``KitchenArm.joint_reach``), so a state within (depth − tolerance) of
    one in that metric is deeper than the tolerance too."""
    bad = depths > COLLISION_TOLERANCE
    points = None if held is None else world.arm.held_points(held[0], np.asarray(held[1])[None])
    return Refusal(
        step=k,
        params=("?q0", "?t", "?q"),
        arg_types=("conf", "traj", "conf"),
        states=states[bad],
        radius=depths[bad] - COLLISION_TOLERANCE,
        weights=world.arm.joint_reach(points),
        trace=_fine_states,
        scale=SCALE,
        reason=what,
    )


def _release(world: KitchenSession, k: int, name: str, obj: str, g, q, p, load) -> list[Issue]:
    """Open the hand at q, let physics run, check the object (and what rides on it) settled
    at (near) where it was placed."""
    frame = world.release_frame(obj, world.held_frame(obj, q, g))
    world.place_object(obj, frame.position, frame.quaternion)
    world.place_load(obj, load)
    expected = {o: world.object_bottom(o) for o, _ in load}
    expected[obj] = np.asarray(p[:3])
    gripper = world.robot.spec.gripper
    held = world.movable(obj).held_opening(gripper.pad_inset)
    world.robot.set_fingers(gripper.drive_at(held + RELEASE_OPENING))
    world.solid()  # every movable collides in physics
    for _ in range(SETTLE_STEPS):
        world.robot.follow()
        pb.stepSimulation(physicsClientId=world.client)
    world.robot.set_fingers(gripper.open)  # as inference checks the hand: open
    issues = []
    for o, where in expected.items():
        drift = float(np.linalg.norm(world.object_bottom(o) - where))
        if drift > PLACE_TOLERANCE:
            what = f"{o} settled {1000 * drift:.0f} mm from its placement"
            # a release the hand makes within PLACE_TOLERANCE of this one is this placement
            # to the validation's resolution
            issues.append(Issue(k, name, what, _hand_refusal(world, k, q, PLACE_TOLERANCE, what)))
        body = world.bodies.movables[o]
        speed = np.linalg.norm(pb.getBaseVelocity(body, physicsClientId=world.client)[0])
        if speed > 0.01:
            what = f"{o} is still moving ({speed:.2f} m/s) after the release"
            issues.append(Issue(k, name, what, _hand_refusal(world, k, q, PLACE_TOLERANCE, what)))
    return issues

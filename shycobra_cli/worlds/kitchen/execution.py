"""Executing bound plan steps in the kitchen's physics (``shycobra simulate``).

The arm moves kinematically along the commanded trajectory and ends where joint noise puts
it; what it carries moves with the hand — but for the last APPROACH m of hand travel into a
pick, a placement, a drawer's handle or a button, which is driven in physics (a guarded move,
contacts real): a finger that lands on the object pushes it or stops the arm. The effects
that physics decides are decided by physics: a pick holds the object only if both fingers
touch it and it rises with the hand (``object_steps.py``); a released object falls and
settles under gravity and must end up inside its target; a handle is gripped only if both
fingers close on its bar, a button pressed only if a fingertip touches it
(``fixture_steps.py``). Effects achieved by reaching a configuration (the pulled handle, the
cup under the tap or tipped over the saucepan) are checked by the step's own constraint
functions at the configurations the arm really reached. Inspecting a drawer sees whether the
object is in it, and where (with pose noise).

Watchers (``watch``: the window, a video) are told each state the executor puts the
simulation in — every state of a motion, every physics step, the station the base moves to
— and render it; they step nothing, so a watched run has the outcome of an unwatched one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ...execution.noise import NoiseModel
from ...execution.outcome import ErrorKind, PoseObservation, StepOutcome
from ...execution.state import literals
from ...execution.step_check import StepViolation, step_violations
from ...execution.watching import Recording, Viewing, Watcher
from ...language.syntax import Atom
from .acceptance import KEPT, SLACK, at_grip
from .approach import (
    APPROACH_HOLD,
    APPROACH_SPEED,
    GUARD,
    TIMESTEP,
    along,
    pushing,
)
from .arm_motions import ArmMotions
from .bullet import pb
from .fixture_steps import FixtureSteps, fixture_of
from .geometry import Frame
from .object_steps import ObjectSteps, lets_go
from .session import KitchenSession

COLLISION_LIMIT = 0.01  # m of penetration along an executed motion that counts as a crash


def shown(found: StepViolation | None) -> str:
    """A violation as an outcome's detail says it: "Handle off by 14 mm" ('' for None)."""
    return "" if found is None else f"{found.constraint} off by {1000 * found.amount:.0f} mm"


def destination(effects) -> str | None:
    """The station a step's ``robot-at`` effect moves the base to, if any."""
    return next(
        (a.args[0] for positive, a in effects if positive and a.predicate == "robot-at"), None
    )


@dataclass
class KitchenExecutor(ArmMotions, ObjectSteps, FixtureSteps):
    world: KitchenSession
    noise: NoiseModel
    rng: np.random.Generator
    q: np.ndarray  # where the arm really is
    station: str
    drawer: str | None = None  # the one pulled out
    held: tuple[str, Frame] | None = None  # object and its frame in the hand's
    riders: dict[str, list[tuple[str, Frame]]] = field(default_factory=dict)
    faults: list[str] = field(default_factory=list)
    grasps: int = 0
    seconds: float = 0.0
    gui: bool = False
    watchers: list[Watcher] = field(default_factory=list)
    executed: int = 0  # steps executed so far
    route: np.ndarray | None = None  # the states the last motion followed, from its start
    watching_s: float = 0.0  # wall time the watchers took (not execution's)
    _saved: int | None = None

    @classmethod
    def start(cls, world: KitchenSession, task, noise: NoiseModel, rng) -> KitchenExecutor:
        problem = task.problem
        station = next(a.args[0] for a in problem.init if a.predicate == "robot-at")
        arm = next(a.args[0] for a in problem.init if a.predicate == "arm-at")
        q = np.array(problem.continuous_belief()[arm].value, float)
        ex = cls(world, noise, rng, q, station)
        ex.gui = pb.getConnectionInfo(world.client)["connectionMethod"] == pb.GUI
        ex.restore(save=True)
        return ex

    # ------------------------------------------------------------ the true state
    def restore(self, save: bool = False) -> None:
        """Put the simulation back in the true state (planning moves things around)."""
        w = self.world
        if save:
            if self._saved is not None:
                pb.removeState(self._saved, physicsClientId=w.client)
            self._saved = pb.saveState(physicsClientId=w.client)
        else:
            pb.restoreState(self._saved, physicsClientId=w.client)
        w.robot.set_station(w.scene.stations[self.station])
        self._slide_drawers()
        w.robot.set_arm(self.q)

    def watch(self, viewing: Viewing | None, recording: Recording | None) -> list[Watcher]:
        """Let the window (``viewing``, when the world has one) and a video (``recording``)
        watch what executes from now on; the watchers."""
        from .recorder import FrameRecorder
        from .viewer import GuiViewer

        stations, client = self.world.scene.stations, self.world.client
        if viewing is not None and self.gui:
            self.watchers.append(GuiViewer(client, stations, self.station, viewing, self._show))
        if recording is not None:
            self.watchers.append(FrameRecorder(client, stations, self.station, recording))
        return self.watchers

    def _show(self, q: np.ndarray) -> None:
        """The arm at q with what it holds: a state drawn between two of a motion's."""
        self.world.robot.set_arm(q)
        self._carry(q)

    def _carry(self, q: np.ndarray | None = None) -> None:
        """The held object (and what rides on it) where the hand has it."""
        if self.held is None:
            return
        obj, in_hand = self.held
        at = Frame.of(*self.world.robot.tcp_pose(self.q if q is None else q)) * in_hand
        self.world.place_object(obj, at.position, at.quaternion)
        self.world.place_load(obj, self.riders.get(obj, []))

    def _physics(
        self,
        steps: int,
        active: set[str],
        phase: str,
        towards: np.ndarray | None = None,
        moving: int | None = None,
        guard: set[int] | None = None,
    ):
        """Step the simulation with only ``active`` movables dynamic (the rest hold still:
        the arm's reach into drawers is kinematic, their contents do not ride along), the
        arm held at its configuration — or, with ``towards`` (a configuration, or a path of
        them from the arm's), driven there along the line (the path, at an even pace in joint
        space) in the first ``moving`` steps (half of them unless given). With ``guard`` (the
        bodies whose contacts count), a guarded move: once those bodies' contacts with the
        rest of the world push with more than GUARD N, the arm stops and holds where it is (a
        collision reflex). The arm ends back where it was; the configuration it reached is
        returned."""
        w = self.world
        w.solid()  # every movable collides in physics
        frozen = [n for n in w.bodies.movables if n not in active]
        for n in frozen:
            pb.changeDynamics(w.bodies.movables[n], -1, mass=0, physicsClientId=w.client)
        path = np.atleast_2d(self.q if towards is None else towards)
        if len(path) == 1:
            path = np.vstack([self.q, path])
        moving = max(1, steps // 2 if moving is None else moving)
        stopped = None
        for k in range(steps):
            target = along(path, min(1.0, (k + 1) / moving)) if stopped is None else stopped
            w.robot.drive_arm(target)
            w.robot.follow()  # a coupled gripper's followers after their drivers
            pb.stepSimulation(physicsClientId=w.client)
            if guard and stopped is None and pushing(w.client, guard) > GUARD:
                stopped = w.robot.arm()
            self._tell("physics", phase, k, steps)
        for n in frozen:
            pb.changeDynamics(
                w.bodies.movables[n], -1, mass=w.scene.movables[n].mass, physicsClientId=w.client
            )
        reached = w.robot.arm()
        w.robot.set_arm(self.q)
        return reached

    def _approach(self, path: np.ndarray, active: set[str], phase: str, guard: set[int]) -> float:
        """Drive the arm along ``path`` (from where it is) in physics, at APPROACH_SPEED of
        the hand, a guarded move (``guard``: the bodies whose contacts stop it), then hold it
        APPROACH_HOLD steps; the arm stays where physics left it (stopped short, maybe) and
        that is where it is from now on (``self.q``). Returns how far (m) the hand ended
        from the path's end."""
        hand, _ = self.world.arm.tcp(path, self.station)
        length = float(np.sum(np.linalg.norm(np.diff(hand, axis=0), axis=1)))
        moving = int(np.ceil(length / APPROACH_SPEED / TIMESTEP))
        reached = self._physics(moving + APPROACH_HOLD, active, phase, path, moving, guard)
        self.q = reached
        self.world.robot.set_arm(reached)
        end, _ = self.world.arm.tcp(reached[None], self.station)
        return float(np.linalg.norm(end[0] - hand[-1]))

    def _open_fingers(self, drive: float | None = None) -> None:
        """The gripper at the drive value ``drive`` (None: fully open) at once, and held
        there."""
        drive = self.world.robot.spec.gripper.open if drive is None else drive
        self.world.robot.set_fingers(drive)
        self._hold_fingers(drive)

    def _hold_fingers(
        self, drive: float, force: float | None = None, grips: str = "objects"
    ) -> None:
        """The gripper's motors driving it to the drive value ``drive`` with ``force`` N a
        joint (None: PyBullet's default), gripping ``grips`` ("objects", "handles": a
        coupled gripper's mode, ``BulletArm.hold_fingers``)."""
        self.world.robot.hold_fingers(drive, force, grips)

    # ------------------------------------------------------------ one step
    def execute(self, step, values: dict[str, np.ndarray]) -> StepOutcome:
        t0, watched = time.perf_counter(), self.watching_s
        self.executed += 1
        self._tell("begin", self.executed, str(step))
        try:
            outcome = self._execute(step, values)
        finally:
            self._carry()
            self.restore(save=True)
            self._tell("settled")
            self.seconds += time.perf_counter() - t0 - (self.watching_s - watched)
        return outcome

    def _tell(self, what: str, *args) -> None:
        """Every watcher's ``what`` with ``args``; the time they take is not execution's."""
        if not self.watchers:
            return
        t0 = time.perf_counter()
        for watcher in self.watchers:
            getattr(watcher, what)(*args)
        self.watching_s += time.perf_counter() - t0

    def _drive(self, effects) -> None:
        """Move the base to the station a ``robot-at`` effect names, if any."""
        station = destination(effects)
        if station is not None:
            self.station = station
            self.world.robot.set_station(self.world.scene.stations[station])
            self._tell("station", station)

    def _execute(self, step, v: dict[str, np.ndarray]) -> StepOutcome:
        w = self.world
        env = {**step.symbolic, **v}
        effects = [
            (pos, Atom(a.predicate, tuple(env.get(x, x) for x in a.args)))
            for pos, a in literals(step.action.effect)
        ]
        reached = {"?q0": self.q}
        approach = None  # the last part of the motion, driven in physics by a pick or placement
        fixture = fixture_of(step)  # a handle gripped or a button pressed: (constraint, name)
        note = ""  # how a placement was corrected for where the hand holds the object
        placing = self.held is not None and lets_go(effects, self.held[0])
        if placing and {"?q0", "?q", "?g"} <= v.keys():
            v, note = self._placing(step, self.held[0], v)
        if {"?q0", "?t", "?q"} <= v.keys():
            end = self.noise.reach(v["?q"], self.rng)
            driven = self._drives(effects) or fixture is not None
            depth, approach = self._move(v["?t"], end, driven=driven, commanded=v["?q"])
            reached["?q"] = end
            if depth > COLLISION_LIMIT:
                detail = f"the arm hit the kitchen ({1000 * depth:.0f} mm deep)"
                if "?q2" not in v and destination(effects) is None:
                    return self._back_out(reached["?q0"], detail, ErrorKind.HIT)
                self.q = end
                self._drive(effects)  # the base still went where it was going (KEPT)
                hit = StepOutcome(False, True, detail, KEPT, error=ErrorKind.HIT)
                # a drawer step's arm stays at the grip, not where its pull was to end
                return at_grip(hit) if "?q2" in v else hit
        if fixture is not None:  # the approach into the handle or onto the button, in physics
            kind, name = fixture
            took = (
                self._grip_handle(name, approach)
                if kind == "Handle"
                else self._press(name, approach)
            )
            reached["?q"] = self.q
            if not took.ok:  # a missed grip backed out to the start; a press stays at ?q
                self._drive(effects)
                return took
            approach = None
        if "?q2" in v:  # pulled or pushed a handle: the arm ends at the second configuration
            self.q = reached["?q2"] = self.noise.reach(v["?q2"], self.rng)
            w.robot.set_arm(self.q)
        if fixture is not None:
            self._open_fingers()  # let go of the bar
        self._drive(effects)
        found = self._first_violation(step, {**v, **reached}, ("conf",))
        missed = shown(found)
        if found is not None and found.constraint.lower().startswith("handle") and "?q2" in reached:
            return self._lost_handle(found, reached["?q"])
        if found is not None:
            # not picking nor placing: the motion ends as commanded — unless its last part,
            # followed as it was to be driven, runs the arm or what it holds into the kitchen:
            # then it stops and backs out, as a motion that hit does. Left there, the tray 20
            # mm into the dining table after a placement that missed ApproachH, every motion
            # after started in collision: eight hits in a row, whatever the replans bound
            # (serve-meal, bench --seed 2027 --joint-noise 0.010 problem 8)
            if approach is not None:
                depth = self._follow(approach)
                if depth > COLLISION_LIMIT and "?q2" not in v and destination(effects) is None:
                    why = f"missed: {missed}; the arm hit the kitchen ({1000 * depth:.0f} mm deep)"
                    return self._back_out(
                        reached["?q0"], why, ErrorKind.CONSTRAINT, found.constraint
                    )
            return StepOutcome(
                False, True, f"missed: {missed}", KEPT,
                error=ErrorKind.CONSTRAINT, missed=found.constraint,
            )  # fmt: skip
        outcome = StepOutcome()
        for positive, atom in effects:
            if atom.predicate == "open":
                self.drawer = atom.args[0] if positive else None
                self._slide_drawers()
            elif atom.predicate == "located" and positive:
                return self._inspect(atom.args[0])
            elif atom.predicate == "holding" and positive:
                result = self._grasp(atom.args[0], approach, (v["?q"], v["?g"]))
                if not result.ok:
                    return result
                outcome.detail = result.detail
            elif atom.predicate == "at" and positive and lets_go(effects, atom.args[0]):
                if self.held is None or self.held[0] != atom.args[0]:
                    holds = "nothing" if self.held is None else self.held[0]
                    return StepOutcome(
                        False,
                        True,
                        f"cannot put {atom.args[0]} down: the hand holds {holds}",
                        KEPT,
                        error=ErrorKind.NOT_HELD,
                    )
                result = self._release(step, v, effects, approach)
                result.detail += note
                if not result.ok:
                    return result
                outcome.detail = result.detail
                outcome.observations += result.observations
            elif atom.predicate == "loaded" and positive:
                obj, carrier = atom.args[0], atom.args[1]
                self.riders.setdefault(carrier, []).append((obj, w.frame_on(carrier, obj)))
            elif atom.predicate == "loaded":
                keep = [r for r in self.riders.get(atom.args[1], []) if r[0] != atom.args[0]]
                self.riders[atom.args[1]] = keep
        return outcome

    def _drives(self, effects) -> bool:
        """The step picks something up or puts what it holds down: its motion's approach (a
        placement's descent) is driven in physics."""
        return any(
            (positive and atom.predicate == "holding")
            or (positive and atom.predicate == "at" and lets_go(effects, atom.args[0]))
            for positive, atom in effects
        )

    def _violated(self, step, values, kinds: tuple[str, ...], involving: str | None = None):
        """A description of ``_first_violation``'s (``shown``), else ''."""
        return shown(self._first_violation(step, values, kinds, involving))

    def _first_violation(
        self, step, values, kinds: tuple[str, ...], involving: str | None = None
    ) -> StepViolation | None:
        """The step's constraints over ``kinds`` (and grasps) only, evaluated at ``values``:
        the first one beyond its tolerance plus the slack, else None."""

        def select(atom, types) -> bool:
            continuous = [types[a] for a in atom.args if a in types]
            return (
                bool(continuous)
                and all(t in (*kinds, "grasp") for t in continuous)
                and any(t in kinds for t in continuous)
                and (involving is None or involving in atom.args)
            )

        found = step_violations(step, values, self.world, "kitchen", select=select, slack=SLACK)
        return found[0] if found else None

    def _seen(self, obj: str) -> PoseObservation:
        """A perception of the object from the robot's camera where it stands: its noise
        longer along the viewing ray by the noise model's ratio, and that covariance."""
        camera = self.world.camera_at(self.station, self.noise.camera)
        value = self.noise.perceive(self.world.object_pose(obj), self.rng, camera)
        return PoseObservation(obj, value, self.noise.covariance(value, camera))

"""Picking an object up and putting it down, in physics (docs/noise.md).

A part of the kitchen's executor (``KitchenExecutor`` inherits it), split off by concern:
these steps move an object. A pick drives the hand into place (``KitchenExecutor._approach``)
with the fingers held open and the object dynamic, closes the fingers where the arm got to
and lifts: held only if both fingers touch the object and it rises with the hand. A placement
drives its descent with the object fixed to the hand, lets go and lets it settle; it must
end inside its target, or the world says where it came to rest (``resting_facts``)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...execution.outcome import ContactObservation, ErrorKind, StepOutcome
from ...execution.state import literals
from ...language.syntax import Atom
from ...plugins import REGISTRY
from .acceptance import KEPT, LET_GO, SLACK
from .approach import FINGER_HOLD, fixed_to_hand
from .bullet import pb
from .capture import PICK_TILT, Capture
from .geometry import Frame
from .in_hand import corrected_placement, held_depth, in_hand_offset
from .scene import RELEASE_OPENING
from .session import KitchenSession

GRASP_STEPS = 120  # physics steps while the fingers close (0.5 s)
LIFT = 0.03  # m the closed hand rises to see that the object comes with it
LIFT_STEPS = 120  # physics steps of the lift (0.5 s: rising, then holding still)
LIFT_SHARE = 0.8  # of the hand's rise the object must follow (pinched by its rim the tray
# rose 15 of 30 mm, tilting about the pinch; held objects rise 29-30)
TILT_SHOWN = 2.0  # degrees of a held object's tilt from upright that its pick reports
# Beyond the capture region's tilt (PICK_TILT) a held object is not held as any grasp has it
# (the grasps hold it upright), and no plan sees it: a cup held 31° tilted hit the kitchen
# at every fill after, eleven in a row (serve-meal, bench --seed 4242 problem 7). The pick
# has missed: the fingers open and the robot looks where it came to rest.
SETTLE_STEPS = 480  # physics steps after a release (2 s)
# m short of its end where a pick's driven approach counts as stopped by the collision reflex
# (a finger landed on the object): the fingers do not close, as a real pick's program stops
# at a reflex. An approach the reflex did not stop ends within 0.2 mm of its end; stopped,
# 30-39 mm short (simulate seeds 0-2). Before, the fingers closed there on the pear's top,
# and a pear pinched 6 mm below its top, tilted 91° in the hand, counted as held.
STOPPED_SHORT = 0.005
_erf = np.vectorize(math.erf, otypes=[float])
FAULT_OFFSET = 0.25  # rad on the first joint: a forced grasp miss puts the hand ~15 cm off


def _centre_height(frame: Frame, m) -> float:
    """The height of the object's centre, half its height up its own axis from the bottom
    centre its frame is at. An object that rises with the hand raises its centre; one that
    falls over raises its bottom by its radius: a cup knocked over as the hand rose lay on
    the counter 30 mm higher at its bottom, which counted as risen with the hand's 30 mm,
    and every fill after planned for it upright in the hand (ten hits in a row: cook,
    bench --seed 77 problem 1, the baseline)."""
    return float(frame.position[2] + frame.rotation[2, 2] * m.height / 2)


class ObjectSteps:
    world: KitchenSession
    q: np.ndarray
    station: str

    def _placing(self, step, obj: str, v: dict[str, np.ndarray]) -> tuple[dict, str]:
        """A placement's values with its ?q corrected for where the hand holds ``obj``, as
        the robot sees it now (``in_hand``: when the look says it is off its grasp ?g
        beyond the noise), and a note for the step's report ('' when the look found nothing
        to correct). The correction is taken only where it keeps the step's own constraints
        on its configurations (ApproachH: a pre-place posture) and its motion clear, as
        CFreeH checks it, with the object where the look has it in the hand."""
        w = self.world
        self._carry()
        seen = self._seen(obj)
        offset = in_hand_offset(
            w.arm, self.station, obj, v["?q0"], v["?g"], seen.value, seen.covariance,
            self.noise.joint_std,
        )  # fmt: skip
        if not offset.real:
            return v, ""
        off = f"; seen {1000 * np.linalg.norm(offset.offset[:2]):.0f} mm off its grasp"
        corrected = corrected_placement(w.arm, self.station, v["?q"], offset, self.rng)
        if corrected is None:
            return v, f"{off}, IK found no correction"
        q, moved = corrected
        trial = {**v, "?q": q}
        why = self._violated(step, trial, ("conf",))
        if not why and "?t" in v:
            depth = held_depth(
                w.arm, self.station, obj, v["?g"], offset, v["?q0"], v["?t"], q, w.path_states
            )
            spec = REGISTRY.find_constraint("CFreeH", "kitchen")
            why = f"its motion {1000 * depth:.0f} mm deep" if depth > spec.tolerance else ""
        if why:
            return v, f"{off}, the correction not taken ({why})"
        return trial, f"{off}, the hand moved {1000 * moved:.0f} mm for it"

    def _descend(self, obj: str, load: list[str], approach: np.ndarray) -> None:
        """A placement's descent driven in physics, the object fixed to the hand and its
        load riding on it: guarded by the contacts of the robot, the object and its load
        with the rest of the world."""
        w = self.world
        cid = fixed_to_hand(w, obj)
        bodies = {w.robot.body, w.bodies.movables[obj], *(w.bodies.movables[r] for r in load)}
        try:
            self._approach(approach, {obj, *load}, "descend", bodies)
        finally:
            pb.removeConstraint(cid, physicsClientId=w.client)

    def _grasp(
        self, obj: str, approach: np.ndarray | None = None, aimed: tuple | None = None
    ) -> StepOutcome:
        """Drive the hand along ``approach`` (a path from where the arm is, if given) into
        place in physics, the fingers held open and the object dynamic — a finger that lands
        on it pushes it or stops the arm (then the pick has missed: STOPPED_SHORT, and the
        robot has felt that the object was not between its fingers where it ``aimed`` them:
        the step's (?q, ?g), ``_stopped_on``) — then close the fingers where the arm got to
        and lift: held only if both fingers touch the object and it rises with the hand."""
        w = self.world
        self.grasps += 1
        if f"grasp:{self.grasps}" in self.faults:
            fault = np.r_[FAULT_OFFSET, np.zeros(w.arm.dof - 1)]
            self.q = self.q + fault
            approach = None if approach is None else approach + fault
        w.robot.set_arm(self.q)
        gripper = w.robot.spec.gripper
        w.robot.set_fingers(gripper.open)
        body = w.bodies.movables[obj]
        moving = {obj, *(r for r, _ in self.riders.get(obj, []))}
        before = w.object_frame(obj)
        if approach is not None:
            self._hold_fingers(gripper.open, FINGER_HOLD)
            short = self._approach(approach, moving, "approach", {w.robot.body})
            if short > STOPPED_SHORT:  # the reflex stopped it: the fingers do not close
                why = f"the approach stopped {1000 * short:.0f} mm short, a finger on it"
                side = self._landed_side(body)
                felt = () if aimed is None else (self._stopped_on(obj, *aimed, side),)
                return self._dropped(obj, why, moving, disturbed=False, felt=felt)
        off = np.linalg.norm((before.inverse() * Frame.of(*w.robot.tcp_pose(self.q))).position[:2])
        closing = w.object_frame(obj)
        self._hold_fingers(gripper.closed, gripper.closing_force(w.movable(obj).grip_force))
        self._physics(GRASP_STEPS, moving, "grasp")
        touching = w.robot.touching(body)
        if not all(touching):
            fingers = "no finger" if not any(touching) else "one finger"
            return self._dropped(
                obj, f"{fingers} on it; the hand closed {1000 * off:.0f} mm off its axis", moving
            )
        hand, lifted, raised = self._lift(moving)
        if lifted < LIFT / 2:
            return self._dropped(
                obj, f"the hand rose only {1000 * lifted:.0f} mm to lift it", moving
            )
        frame = w.object_frame(obj)
        rose = _centre_height(frame, w.movable(obj)) - _centre_height(closing, w.movable(obj))
        if rose < LIFT_SHARE * lifted:
            return self._dropped(
                obj, f"it rose {1000 * rose:.0f} of the hand's {1000 * lifted:.0f} mm", moving
            )
        tilt = np.degrees(np.arccos(np.clip(frame.rotation[2, 2], -1.0, 1.0)))
        if tilt > np.degrees(PICK_TILT):  # not held as any grasp has it: put back down
            self._lower(moving, raised)
            return self._dropped(obj, f"it sat {tilt:.0f}° tilted in the hand", moving)
        self.held = (obj, hand.inverse() * frame)
        self.riders[obj] = [(r, w.frame_on(obj, r)) for r, _ in self.riders.get(obj, [])]
        shown = f" (tilted {tilt:.0f}° in the hand)" if tilt >= TILT_SHOWN else ""
        return StepOutcome(detail=f"holding {obj}{shown}")

    def _lower(self, moving: set[str], raised: np.ndarray) -> None:
        """Lower the closed hand from ``raised`` (where the lift left it) back to the pick's
        posture in physics, the object still between the fingers: a hold that is not the
        grasp's is put back where it was taken, not dropped (dropped from the lift's 3 cm,
        the cup held 31° tilted fell on its side)."""
        picked = self.q
        self.q = raised
        self.world.robot.set_arm(raised)
        self._physics(LIFT_STEPS, moving, "lower", towards=picked)
        self.q = picked
        self.world.robot.set_arm(picked)

    def _lift(self, moving: set[str]) -> tuple[Frame, float, np.ndarray]:
        """Raise the closed hand LIFT m in physics (as near as IK gets: by a joint limit it
        may fall short): the hand's frame where it got to, how far it rose, and the posture
        it rose to. The arm is then set back where it was, the object kept in the hand: what
        follows starts from the step's end."""
        robot = self.world.robot
        start = Frame.of(*robot.tcp_pose(self.q))
        up, _ = robot.inverse(
            start.position + [0.0, 0.0, LIFT], start.quaternion, self.rng, restarts=2, near=self.q
        )
        robot.set_arm(self.q)  # IK leaves the arm elsewhere
        reached = self._physics(LIFT_STEPS, moving, "lift", towards=up)
        hand = Frame.of(*robot.tcp_pose(reached))
        robot.set_arm(self.q)
        return hand, float(hand.position[2] - start.position[2]), reached

    def _landed_side(self, body: int) -> float:
        """Which finger the reflex stopped on, as the side of the hand's closing axis (its
        y) it is on: +1 or -1, or 0 when both fingers or neither touch the object. A real
        arm tells it from the wrench of the stop: the guard's 20 N at a finger 40 mm off
        the hand's axis is a 0.8 N·m torque about the hand's x, against the 0.1-0.2 N·m the
        Panda's external-wrench estimate resolves."""
        robot = self.world.robot
        hand = Frame.of(*robot.tcp_link())
        closing = hand.rotation[:, 1]
        sides = [
            float(np.sign(np.subtract(robot.link_frame(f)[0], hand.position) @ closing))
            for f, touches in zip(robot.pads, robot.touching(body))
            if touches
        ]
        return sides[0] if len(sides) == 1 else 0.0

    def _stopped_on(
        self, obj: str, q: np.ndarray, g: np.ndarray, side: float = 0.0
    ) -> ContactObservation:
        """What a pick the reflex stopped felt: a finger came down on the object, so it was
        not between the fingers the hand at q (the bound posture: the robot does not know
        its joint noise) held open with grasp g — its centre no nearer the hand's axis,
        along the closing axis, than a pad's clearance (``Capture.closing``), and on the
        ``side`` of the finger that landed (``_landed_side``; 0: either side). The
        likelihood of each pose: that clearance exceeded, given the hand's spread under the
        joint noise (each joint's noise times the farthest the arm reaches from it, in
        quadrature). Without it each retry aimed where the looks alone put the pear: six
        stopped picks in a row 3-7 mm off it (retrieve, bench --seed 2027 problem 11, the
        baseline). Either side, the felt ruled out the middle and kept both flanks: the
        belief's mean stayed where it was, and four picks in a row came down on the pear
        10-16 mm off along the closing axis (retrieve, δp 8 mm ×3, bench --seed 4242
        problem 8)."""
        w, m = self.world, self.world.movable(obj)
        position, rotation = w.arm.tcp(np.asarray(q, float)[None], self.station)
        closing = rotation[0, :, 1].copy()
        closing[2] = 0.0
        closing /= max(float(np.linalg.norm(closing)), 1e-12)
        clearance = Capture.of(m, w.arm.robot.gripper).closing
        spread = max(self.noise.joint_std * float(np.linalg.norm(w.arm.joint_reach())), 1e-4)

        def likelihood(poses: np.ndarray) -> np.ndarray:
            grasps = np.repeat(np.asarray(g, float)[None], len(poses), axis=0)
            target, _ = w.arm.tcp_targets(obj, np.asarray(poses, float), grasps)
            along = (target - position) @ closing
            along = side * along if side else np.abs(along)
            return 0.5 * (1.0 + _erf((along - clearance) / (spread * np.sqrt(2.0))))

        return ContactObservation(obj, likelihood)

    def _dropped(
        self, obj: str, why: str, moving: set[str], disturbed: bool = True, felt: tuple = ()
    ) -> StepOutcome:
        """A grasp that did not take: the fingers open, what they moved settles, the robot
        looks at the object where it came to rest (and sees whether it tipped over). The
        look is of an object it ``disturbed`` (what it believed before says nothing) unless
        the reflex stopped the hand on it: pressed from above at the guard's 20 N, the pear
        moved 0.1-0.7 mm (seven stopped picks, tests/test_approach.py's set-up), and the
        look adds to what the robot knew instead of replacing it. Replaced, each retry
        started from one look, 12 mm along the camera's ray at δp 4 mm ×3: seven picks in
        a row stopped on the pear (a retrieve bench problem)."""
        self._open_fingers()
        self._physics(SETTLE_STEPS, moving, "settle")
        seen = replace(self._seen(obj), disturbed=disturbed)
        tipped = self._tipped(obj)
        detail = f"grasp missed {obj} ({why}){'; ' + tipped if tipped else ''}"
        observations = [*felt, seen]  # what it felt weighs the belief before the look
        return StepOutcome(
            False,
            True,
            detail,
            KEPT,
            observations,
            tipped=(obj,) if tipped else (),
            error=ErrorKind.GRASP,
        )

    def _tipped(self, obj: str) -> str:
        """How the object lies when it has settled beyond its tipping angle — atan(2r/h), a
        uniform cylinder's, its centre of mass over its base's edge: it rests on its side or
        leans on something and will not stand up again (the pear: 38°; a miss on the tray
        left it at 54°, then on its side) — else ''. The domain's poses describe upright
        objects: no action picks this one up; the report says so, and the outcome names it
        (``StepOutcome.tipped``): the loop ends the run at the next step that needs it."""
        m = self.world.movable(obj)
        tilt = np.arccos(np.clip(self.world.object_frame(obj).rotation[2, 2], -1.0, 1.0))
        if tilt <= np.arctan2(2 * m.radius, m.height):
            return ""
        return f"{obj} tipped over ({np.degrees(tilt):.0f}°): no action picks up a tipped object"

    def _release(self, step, v, effects, approach: np.ndarray | None = None) -> StepOutcome:
        """Put the held object down: with ``approach`` (the descent from the pre-place
        posture), driven there in physics with the object fixed to the hand — a guarded
        move, so an object that meets a surface or a wall stops there or is pushed — else
        from 3 mm above where the hand has it; then the fingers open and it settles."""
        w = self.world
        obj, _ = self.held
        self._carry()
        load = [r for r, _ in self.riders.get(obj, [])]
        if approach is not None:
            self._descend(obj, load, approach)
        else:
            frame = w.release_frame(obj, w.object_frame(obj))
            w.place_object(obj, frame.position, frame.quaternion)
            w.place_load(obj, self.riders.get(obj, []))  # the load rises with it, not into it
        self.held = None
        self._open_fingers(w.robot.spec.gripper.opened_by(w.robot.drive(), RELEASE_OPENING))
        self._physics(SETTLE_STEPS, {obj, *load}, "settle")
        pose = w.object_pose(obj)
        place = next(a for pos, a in literals(step.action.effect) if pos and a.predicate == "at")
        param = place.args[1]
        observations = [self._seen(o) for o in (obj, *load)]
        missed = self._violated(step, {**v, param: pose}, ("pose",), involving=param)
        if missed:  # not where it was put: what was believed of it says nothing
            observations = [replace(o, disturbed=True) for o in observations]
            carrier = next(
                (a.args[1] for pos, a in effects if pos and a.predicate == "loaded"), None
            )
            if carrier is not None and w.stands_in(obj, carrier):  # on it, out of its area
                self.riders.setdefault(carrier, []).append((obj, w.frame_on(carrier, obj)))
                detail = f"{obj} did not stay: {missed}; it rests on {carrier}"
                kept = (*LET_GO, "loaded")
                return StepOutcome(
                    False, True, detail, kept, observations, error=ErrorKind.PLACEMENT
                )
            rest = resting_facts(w, obj, pose)
            where = f"; it rests {' and '.join(map(str, rest))}" if rest else ""
            tipped = self._tipped(obj)
            where += f"; {tipped}" if tipped else ""
            return StepOutcome(
                False,
                True,
                f"{obj} did not stay: {missed}{where}",
                LET_GO,
                observations,
                rest,
                tipped=(obj,) if tipped else (),
                error=ErrorKind.PLACEMENT,
            )
        return StepOutcome(detail=f"{obj} placed", observations=observations)


def lets_go(effects, obj: str) -> bool:
    """The step puts ``obj`` down: its effect ends holding it."""
    return any(not pos and a.predicate == "holding" and a.args[0] == obj for pos, a in effects)


def resting_facts(world: KitchenSession, obj: str, pose: np.ndarray) -> tuple[Atom, ...]:
    """Where the object at ``pose`` (settled) stands, as the domain's facts: in the basin or
    the saucepan, on a surface — each by its placement constraint within its tolerance plus
    the execution's slack. A missed placement's object is then where a pick can find it."""
    p = np.asarray(pose, float)[None]
    tests = [
        ("InBasin", (), Atom("in-basin", (obj,))),
        ("InSaucepan", (), Atom("in-saucepan", (obj,))),
        *(("Stable", (s,), Atom("on", (obj, s))) for s in world.scene.surfaces),
    ]
    found = []
    for name, extra, fact in tests:
        spec = REGISTRY.find_constraint(name, "kitchen")
        if float(spec.function(world, obj, p, *extra)[0]) <= spec.tolerance + SLACK:
            found.append(fact)
    return tuple(found)

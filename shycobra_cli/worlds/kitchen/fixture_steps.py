"""Gripping a drawer's handle and pressing a button, in physics (docs/noise.md).

A part of the kitchen's executor (``KitchenExecutor`` inherits it), split off by concern:
these steps reach a fixture rather than move an object. Each ends, as a pick does, with the
last APPROACH m of the hand's travel driven in physics as a guarded move
(``KitchenExecutor._approach``): into a handle with the fingers held open, then the fingers
close on the bar and both must touch it; down onto a button with the fingers closed, and a
fingertip must touch its top. The pull (or push) that follows is kinematic: the drawer slides
with the hand, which must still have the bar between its fingers where it ends (the step's
Handle constraint, checked at the configuration reached)."""

from __future__ import annotations

import numpy as np

from ...execution.outcome import ErrorKind, FactObservation, StepOutcome
from ...execution.step_check import StepViolation
from ...language.syntax import Atom
from .acceptance import KEPT, at_grip
from .approach import FINGER_HOLD
from .bullet import pb
from .drawer_contents import in_drawer, slide_contents
from .session import KitchenSession

CLOSE_STEPS = 120  # physics steps while the fingers close on a handle bar (0.5 s)


class FixtureSteps:
    world: KitchenSession
    q: np.ndarray
    station: str
    drawer: str | None
    held: tuple | None
    route: np.ndarray | None

    def _slide_drawers(self) -> None:
        """Every drawer as the executor has it (``drawer`` pulled out, the others closed),
        with what lies in it (``drawer_contents``)."""
        held = None if self.held is None else self.held[0]
        slide_contents(self.world, self.drawer, held)

    def _lost_handle(self, missed: StepViolation, grip: np.ndarray) -> StepOutcome:
        """A pull or push that ended with the bar out of the fingers' reach (the step's
        Handle constraint at the configuration reached): the drawer did not follow, and the
        hand is not where the pull or push was to end — a push's end lies inside the open
        drawer, where every replan's motion would start in collision. It lets go at the bar
        it gripped (``grip``, reached), the drawer as it was, and the robot knows its arm is
        there (``ended``)."""
        self.q = grip
        self.world.robot.set_arm(self.q)
        off = f"{missed.constraint} off by {1000 * missed.amount:.0f} mm"
        detail = f"missed: {off} (the drawer did not follow: the hand let go at the handle)"
        error = ErrorKind.CONSTRAINT
        return at_grip(StepOutcome(False, True, detail, error=error, missed=missed.constraint))

    def _inspect(self, obj: str) -> StepOutcome:
        """Look into the pulled-out drawer for the object."""
        drawer = self.drawer
        if drawer is None:
            return StepOutcome(
                False,
                True,
                "nothing to look into: every drawer is closed",
                KEPT,
                error=ErrorKind.NOTHING_SEEN,
            )
        inside = in_drawer(self.world, obj, drawer)
        fact = Atom("in-drawer", (obj, drawer))
        if not inside:
            return StepOutcome(
                True, False, f"{obj} is not in {drawer}", (), [FactObservation(fact, False)]
            )
        return StepOutcome(
            True,
            True,
            f"{obj} found in {drawer}",
            (),
            [FactObservation(fact, True), self._seen(obj)],
        )

    def _grip_handle(self, drawer: str, approach: np.ndarray | None) -> StepOutcome:
        """Drive the open hand along ``approach`` into the drawer's handle (guarded), close
        the fingers on the bar with the hand's continuous force: gripped if both fingers
        touch the bar; they stay closed for the pull. A miss opens them, leaves the drawer
        as it was and backs the arm out the way it came, to where the step started
        (``_retrace``): where the guard stopped it is no configuration the robot's state
        names. Left there, known at the grip it never reached, the next close-drawer was
        bound from the grip (in place, by the belief) and ran from the stop, 1.2 rad away
        on joint 5: four more misses on the same spot (cook, bench --seed 77 problem 2)."""
        w = self.world
        w.robot.set_arm(self.q)
        gripper = w.robot.spec.gripper
        self._hold_fingers(gripper.open, FINGER_HOLD)
        if approach is not None:
            self._approach(approach, set(), "approach", {w.robot.body})
        self._hold_fingers(gripper.closed, gripper.closing_force(FINGER_HOLD), "handles")
        self._physics(CLOSE_STEPS, set(), "grasp")
        on = self._fingers_on_bar(drawer)
        if all(on):
            return StepOutcome()  # the fingers stay closed on the bar for the pull
        self._open_fingers()
        fingers = "no finger" if not any(on) else "one finger"
        target, _ = w.handle_targets(drawer)[0 if w.open_drawer != drawer else 1]
        off = np.linalg.norm(w.robot.tcp_pose(self.q)[0] - target)
        self._retrace(approach)
        return StepOutcome(
            False,
            True,
            f"missed the handle of {drawer} ({fingers} on the bar; the hand "
            f"{1000 * off:.0f} mm from the grip); it backed out",
            (),
            error=ErrorKind.GRIP,
        )

    def _fingers_on_bar(self, drawer: str) -> list[bool]:
        """Whether each pad (``Gripper.pads``) touches the drawer's handle bar (as the drawers are now):
        a contact with the drawer inside the bar's zone (``KitchenSession.handle_zones``)."""
        w = self.world
        low, high = w.handle_zones()[list(w.scene.drawers).index(drawer)]
        link = w.bodies.drawer_joints[drawer]
        return [
            any(
                np.all((low <= np.asarray(c[6])) & (np.asarray(c[6]) <= high))
                for c in pb.getContactPoints(
                    w.robot.body,
                    w.bodies.cabinet,
                    linkIndexA=f,
                    linkIndexB=link,
                    physicsClientId=w.client,
                )
            )
            for f in w.robot.pads
        ]

    def _press(self, button: str, approach: np.ndarray | None) -> StepOutcome:
        """Close the fingers and drive the hand along ``approach`` down onto the button
        (guarded: it stops on the contact's push): pressed if a fingertip touches it."""
        w = self.world
        body = w.bodies.buttons[button]
        w.robot.set_arm(self.q)
        gripper = w.robot.spec.gripper
        w.robot.set_fingers(gripper.closed)
        self._hold_fingers(gripper.closed, gripper.closing_force(FINGER_HOLD), "handles")
        if approach is not None:
            self._approach(approach, set(), "approach", {w.robot.body})
        pb.performCollisionDetection(physicsClientId=w.client)
        touched = any(
            pb.getContactPoints(w.robot.body, body, linkIndexA=f, physicsClientId=w.client)
            for f in w.robot.pads
        )
        self._open_fingers()
        if touched:
            return StepOutcome()
        # the hand points down: the fingertips reach below the tool point
        tips = w.robot.tcp_pose(self.q)[0][2] - gripper.pressing_fingertip
        top = w.scene.buttons[button].top
        return StepOutcome(
            False,
            True,
            f"pressed nothing: the fingers stopped {1000 * (tips - top):.0f} mm from the "
            f"{button} button's top",
            KEPT,
            error=ErrorKind.PRESS,
        )


__all__ = ["FixtureSteps"]


def fixture_of(step) -> tuple[str, str] | None:
    """("Handle", drawer) or ("Press", button) when the step grips a drawer's handle or
    presses a button at the end of its motion (its constraint over the motion's ``?q``)."""
    for item in step.action.constraints:
        atom = getattr(item, "constraint", item)
        kind = {"handle": "Handle", "press": "Press"}.get(atom.name.lower())
        if kind is not None and "?q" in atom.args:
            name = atom.args[0] if kind == "Handle" else atom.args[1]
            return kind, str(step.symbolic.get(name, name))
    return None

"""What the kitchen's executor accepts of a step, and what a step that failed still did:
shared by the executor (``execution.py``) and the steps split off it (``object_steps.py``,
``fixture_steps.py``)."""

from dataclasses import replace

from ...execution.outcome import StepOutcome
from ...language.syntax import Atom

SLACK = 0.01  # m beyond a constraint's tolerance that execution still accepts
KEPT = ("arm-at", "robot-at")  # what still happens when a step fails: the robot moved
# a placement that went wrong still let go: the hand is empty, the object where it was seen
LET_GO = (*KEPT, "handempty", "holding", "in-hand", "at")
# a drawer step that failed before its pull or push (the arm hit something on the way, the
# bar slipped out; fingers that missed the bar back out to the step's start instead:
# ``FixtureSteps._grip_handle``) left the arm at the end of its motion, the
# grip (?q), not where the pull or push was to end (?q2, the effect's arm-at: a push's end
# lies inside the open drawer, where a replan would start in collision): the base still
# moved, and the arm is known to be at ?q (``StepOutcome.ended``)
MOVED = ("robot-at",)
AT_GRIP = (Atom("arm-at", ("?q",)),)


def at_grip(outcome: StepOutcome) -> StepOutcome:
    """A drawer step's failure with the arm known at the grip: the base moved, nothing else."""
    return replace(outcome, kept=MOVED, ended=AT_GRIP)


__all__ = ["AT_GRIP", "KEPT", "LET_GO", "MOVED", "SLACK", "at_grip"]

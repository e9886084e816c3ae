"""What the kitchen's executor accepts of a step, and what a step that failed still did:
shared by the executor (``execution.py``) and the steps split off it (``object_steps.py``,
``fixture_steps.py``)."""

SLACK = 0.01  # m beyond a constraint's tolerance that execution still accepts
KEPT = ("arm-at", "robot-at")  # what still happens when a step fails: the robot moved
# a placement that went wrong still let go: the hand is empty, the object where it was seen
LET_GO = (*KEPT, "handempty", "holding", "in-hand", "at")

__all__ = ["KEPT", "LET_GO", "SLACK"]

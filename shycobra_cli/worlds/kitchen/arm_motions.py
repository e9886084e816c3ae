"""The arm's motions when a step executes: kinematic along the commanded trajectory, each
state checked for penetration into the kitchen (``KitchenExecutor._follow``), the approach of
a pick or a placement left to physics; and what a motion that hit the kitchen leaves.

A part of the kitchen's executor (``KitchenExecutor`` inherits it), split off by concern:
these methods use the executor's world, arm and watchers."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...execution.outcome import ErrorKind, StepOutcome
from ...plugins import REGISTRY
from ..via_points import dense_path
from .acceptance import SLACK
from .approach import APPROACH, approach_into, approach_start

MOTION_STATES = 8  # states per trajectory segment when executing
FINE = 8  # the dense path's states per executed state where the approach is cut from it


class ArmMotions:
    def _move(
        self, t: np.ndarray, end: np.ndarray, driven: bool = False, commanded=None
    ) -> tuple[float, np.ndarray | None]:
        """Follow the trajectory from where the arm is to ``end`` (where the joint noise puts
        the ``commanded`` posture; None: the same): the deepest penetration, and
        (``driven``) the approach, which is not followed here but left to physics (None
        unless ``driven``): the trajectory ends at the pre-grasp posture, the hand APPROACH
        back along its approach axis from the commanded posture (IK), and the approach is the
        straight line from there in — as a real pick is planned: to a pre-grasp, then along
        the gripper's axis — the whole motion off by the same noise (``end`` − commanded).
        The robot plans its approach for the posture it commands, not for the one the noise
        will give it: from those, near a joint's limit, IK found no pre-grasp for 8 of 10
        noisy copies of a posture whose own was found (benchmarks/grip_success.py). Where no
        pre-grasp posture is found, or the trajectory re-aimed at it is not as clear as the
        planned one in the arm's model, the approach is the path of the last APPROACH m of
        the hand's travel, cut from the dense path (FINE times as dense as the executed
        states)."""
        planned = dense_path(self.q[None], t[None], end[None], per_segment=MOTION_STATES)[0]
        self.route = None
        if not driven:
            return self._follow(planned), None
        commanded = end if commanded is None else np.asarray(commanded, float)
        # a pick's standard approach: the trajectory (its via points) to the pre-grasp posture
        # APPROACH back along the hand's approach axis, then straight in along that axis
        # the pre-grasp the plan's Approach check found for the commanded posture
        checked = np.random.default_rng(0)
        into = approach_into(self.world.arm, self.station, checked, commanded, shared_restarts=True)
        if into is not None:
            off = end - commanded  # the motion's joint noise, on every posture of it
            pre, path = into[0] + off, into[1] + off
            states = dense_path(self.q[None], t[None], pre[None], per_segment=MOTION_STATES)[0]
            if self._as_clear(states, planned):
                self.route = states
                return self._follow(states), path
        fine = dense_path(self.q[None], t[None], end[None], per_segment=MOTION_STATES * FINE)[0]
        cut = approach_start(self.world.arm.tcp(fine, self.station)[0], APPROACH)
        states = fine[: cut + 1 : FINE]
        if cut % FINE:
            states = np.vstack([states, fine[cut]])
        self.route = states
        return self._follow(states), fine[cut:]

    def _as_clear(self, states: np.ndarray, planned: np.ndarray) -> bool:
        """Whether the arm's model (and what the hand holds, where it holds it) finds the
        states (S, dof) no deeper in the kitchen than execution accepts of a planned motion
        (the CFree tolerance + SLACK), or than the planned states. The via points are offsets
        from the joint-space line, so re-aiming a trajectory from its planned end to the
        pre-grasp posture moves its middle too, and a detour planned past a cabinet's edge
        can swing into it (retrieve with the pear in the last drawer tried, noise-free: the
        arm 58 mm into the cabinet at a state of the re-aimed trajectory, the planned one
        clear; a handle's pre-grasp posture by an open drawer sits 11 mm deep in the model
        and clears in physics). A robot checks a motion it changes against its scene model
        before it runs it; this is that check."""
        w = self.world
        held = None
        if self.held is not None:
            obj, in_hand = self.held
            held = replace(
                w.arm.held_points(obj, np.zeros((1, 2))),
                rotation=in_hand.rotation[None],
                offset=in_hand.position[None],
            )
        drawer = self.drawer if self.station == "cabinet" else None
        depth = w.arm.penetration(np.stack([states, planned]), self.station, drawer, held)
        accepted = REGISTRY.find_constraint("CFree", "kitchen").tolerance + SLACK
        return depth[0] <= max(accepted, depth[1])

    def _back_out(
        self, start: np.ndarray, detail: str, error: ErrorKind, missed: str = ""
    ) -> StepOutcome:
        """A motion that hit the kitchen, at one station: the arm stops at the contact and
        backs out the way it came, to where it started (``start``), as a guarded motion's
        reflex does; nothing of the step happened. Before, the arm was left at the motion's
        end — the held pear 11-13 mm inside the counter — and every later motion started in
        collision there, whatever the replans chose (serve-meal: 8 hits in a row)."""
        self.q = np.array(start, dtype=float)
        self.world.robot.set_arm(self.q)
        return StepOutcome(False, True, f"{detail}; it backed out", (), error=error, missed=missed)

    def _retrace(self, approach: np.ndarray | None) -> None:
        """Back the arm out the way it came: from where it is along the driven ``approach``
        (from its state nearest the arm) back to its start, then along the motion's route
        (``route``) back to where the motion started — the reflex's retreat after a guarded
        move that stopped on something. The robot knows where it is then: where it was."""
        back = [self.q[None]]
        if approach is not None:
            nearest = int(np.argmin(np.linalg.norm(approach - self.q, axis=1)))
            back.append(approach[nearest::-1])
        if self.route is not None:
            back.append(self.route[::-1])
        self._follow(np.vstack(back))

    def _follow(self, states: np.ndarray) -> float:
        """Set the arm (and what it holds) at each of the states in turn; the deepest
        penetration of the arm or the held object into the kitchen on the way."""
        w = self.world
        ignore = set(w.bodies.movables.values())
        deepest = 0.0
        for k, q in enumerate(states):
            self.q = q
            w.robot.set_arm(q)
            self._carry()
            depth = w.robot.penetration(ignore, w.bodies.cabinet, w.handle_zones())
            if self.held is not None:
                depth = max(depth, w.body_penetration(self.held[0]))
            deepest = max(deepest, depth)
            self._tell("motion", q, k, len(states))
        self.q = np.array(states[-1], dtype=float)
        return deepest

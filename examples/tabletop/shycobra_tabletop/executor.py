"""Executing the tabletop's plans, kinematically: ``shycobra simulate`` runs them here.

The world has no physics engine; the executor holds the true state (where the arm really is,
where each block really stands, what the cup holds and how) and moves it by the rules below,
with the run's noise (``NoiseModel``):

- a motion reaches the commanded configuration plus the joint noise δc; it follows the
  planned via points, checked at four times the planner's resolution against the obstacles
  as they are (no clearance). One that touches an obstacle or the table is a hit: the arm
  backs out to where it started, and what it carried stays in the cup;
- a pick seals if the cup, where the arm really got to, lies wholly on the block's top face
  (``geometry.CUP_RADIUS``) and within its spring's reach (``CUP_TRAVEL``);
- a placement lets the block drop straight down from the cup onto the table: it must then
  stand wholly inside its region. A block that comes down on an obstacle lies where no action
  of the domain reaches it (the run ends at the next step that needs it);
- after a missed pick and after every placement the robot looks at the block: a perception of
  its x with the pose noise δp, which the belief takes in (Bayes' rule, in shycobra).

Planning never touches this state (constraint functions compute on the world's geometry
alone), so ``restore`` has nothing to put back.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from shycobra_cli.errors import InputError
from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.execution.outcome import ErrorKind, PoseObservation, StepOutcome

from .geometry import CUP_RADIUS, CUP_TRAVEL, Block, Tabletop, forward

EXECUTED_STATES = 64  # states on each of a motion's four segments (constraints: 16)
# ``--fault grasp:N``: the N-th pick's shoulder ends this far off, so its cup misses the block
# (at 0.4 m from the shoulder, 0.1 rad is 40 mm: beyond the cup's 20 mm on a 60 mm block)
FAULT_OFFSET = 0.1  # rad


@dataclass
class KinematicExecutor:
    """The true state of a tabletop run and the steps that change it (the ``Executor``
    protocol of ``shycobra_cli/execution/outcome.py``)."""

    scene: Tabletop
    noise: NoiseModel  # the run's: joint_std δc (rad), pose_std δp (m)
    rng: np.random.Generator  # the execution noise's, the run's own
    q: np.ndarray  # where the arm really is
    standing: dict[str, float]  # block -> the x it really stands at
    held: tuple[str, float] | None = None  # the block in the cup, the cup's x minus its centre's
    fallen: set[str] = field(default_factory=set)  # blocks that came down on an obstacle
    faults: list[str] = field(default_factory=list)  # set by shycobra: "grasp:N" (--fault)
    picks: int = 0
    seconds: float = 0.0  # wall time spent executing
    watching_s: float = 0.0  # nothing watches: no window, no video

    @classmethod
    def start(
        cls, scene: Tabletop, task, noise: NoiseModel, rng: np.random.Generator
    ) -> KinematicExecutor:
        """The task's initial state: the arm where the problem knows it (its ``arm-at``
        configuration's ``known`` belief), every block at its ``:at``."""
        problem = task.problem
        arm = next(a.args[0] for a in problem.init if a.predicate == "arm-at")
        belief = problem.continuous_belief().get(arm)
        if belief is None or not hasattr(belief, "value"):
            raise InputError(f"tabletop world: simulate needs (known {arm} :value …)", problem.loc)
        standing = {name: block.at for name, block in scene.blocks.items()}
        return cls(scene, noise, rng, np.array(belief.value, float), standing)

    # ------------------------------------------------------------ Executor protocol
    def execute(self, step, values: dict[str, np.ndarray]) -> StepOutcome:
        """Execute one bound step (``values``: its continuous parameters by name, ``?q``…)."""
        t0 = time.perf_counter()
        try:
            if step.name == "pick":
                return self._pick(step.symbolic["?b"], values)
            if step.name == "place":
                return self._place(step.symbolic["?b"], step.symbolic["?r"], values)
            raise InputError(f"tabletop world: no executor for action '{step.name}'")
        finally:
            self.seconds += time.perf_counter() - t0

    def restore(self, save: bool = False) -> None:
        """Nothing to put back: planning computes on the geometry, never on this state."""

    def watch(self, viewing, recording) -> list:
        raise InputError("the tabletop world has no window and records no video")

    # ------------------------------------------------------------ steps
    def _move(self, values: dict[str, np.ndarray], fault: float = 0.0) -> str:
        """Drive the arm along the step's via points to its ?q, plus the joint noise (and a
        fault on the shoulder); '' or, on a hit, what it hit (the arm back at its start)."""
        reached = self.noise.reach(values["?q"], self.rng) + np.array([fault, 0.0])
        held = None
        if self.held is not None:
            held = (self.scene.block(self.held[0]), np.array([self.held[1]]))
        ends = self.q[None], values["?t"][None], reached[None]
        depth = self.scene.motion_depth(*ends, EXECUTED_STATES, 0.0, held, swept=False)[0]
        if depth > 0:
            return f"the motion hit an obstacle or the table, {1000 * depth:.0f} mm deep"
        self.q = reached
        return ""

    def _pick(self, block: str, values: dict[str, np.ndarray]) -> StepOutcome:
        if block in self.fallen:
            return StepOutcome(
                ok=False, error=ErrorKind.NOT_HELD, detail=f"{block} is out of reach"
            )
        self.picks += 1
        fault = FAULT_OFFSET if f"grasp:{self.picks}" in self.faults else 0.0
        hit = self._move(values, fault)
        if hit:
            return StepOutcome(ok=False, error=ErrorKind.HIT, detail=hit)
        _, tip = forward(self.scene.arm, self.q)
        b = self.scene.block(block)
        offset, gap = tip[0] - self.standing[block], tip[1] - b.height
        if abs(offset) <= b.width / 2 - CUP_RADIUS and abs(gap) <= CUP_TRAVEL:
            self.held = (block, float(offset))
            del self.standing[block]
            return StepOutcome(
                detail=f"holding {block}, the cup {1000 * offset:+.0f} mm off its centre"
            )
        return StepOutcome(
            ok=False,
            error=ErrorKind.GRASP,
            kept=("arm-at",),  # the arm moved; the block did not come
            observations=[self._look(block)],
            detail=f"the cup missed {block}: {1000 * offset:+.0f} mm off its centre, "
            f"{1000 * gap:+.0f} mm above its top",
        )

    def _place(self, block: str, region: str, values: dict[str, np.ndarray]) -> StepOutcome:
        if self.held is None or self.held[0] != block:
            return StepOutcome(ok=False, error=ErrorKind.NOT_HELD, detail=f"not holding {block}")
        hit = self._move(values)
        if hit:
            return StepOutcome(ok=False, error=ErrorKind.HIT, detail=hit)
        _, tip = forward(self.scene.arm, self.q)
        b, x = self.scene.block(block), float(tip[0] - self.held[1])
        self.held = None
        if self._over_obstacle(b, x):
            self.fallen.add(block)
            return StepOutcome(
                ok=False, error=ErrorKind.PLACEMENT, kept=("holding", "handempty", "arm-at"),
                tipped=(block,), detail=f"{block} came down on an obstacle",
            )  # fmt: skip
        self.standing[block] = x
        seen = self._look(block)
        overhang = float(self.scene.region(region).overhang(b, np.array(x)))
        if overhang <= 0:
            return StepOutcome(observations=[seen], detail=f"{block} put down at x = {x:.3f} m")
        return StepOutcome(
            ok=False,
            error=ErrorKind.PLACEMENT,
            # it stands somewhere, the cup is empty, the arm moved; it is not in the region
            kept=("at", "holding", "handempty", "arm-at"),
            observations=[seen],
            detail=f"{block} stands {1000 * overhang:.0f} mm out of {region}",
        )

    def _over_obstacle(self, block: Block, x: float) -> bool:
        """Whether a block centred at x overlaps an obstacle along the table."""
        low, high = self.scene.obstacles_low[:, 0], self.scene.obstacles_high[:, 0]
        return bool(np.any((x + block.width / 2 > low) & (x - block.width / 2 < high)))

    def _look(self, block: str) -> PoseObservation:
        """A perception of where the block stands: its x plus N(0, δp²)."""
        std = self.noise.pose_std
        seen = self.standing[block] + std * self.rng.standard_normal()
        return PoseObservation(block, np.array([seen]), covariance=np.array([[std * std]]))

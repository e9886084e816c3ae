"""What one simulated run is given: the inference's and planner's settings, the noise, the
budgets, the faults, the window and the video, and how it rechecks and reuses bindings."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..inference import PMPNBPConfig
from ..inference.memory import MemoryBudget
from ..planner import PlannerConfig
from .noise import NoiseModel
from .watching import Recording, Viewing


@dataclass(frozen=True)
class SimulationConfig:
    inference: PMPNBPConfig = field(default_factory=PMPNBPConfig)
    noise: NoiseModel = field(default_factory=NoiseModel)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    max_steps: int = 80  # executed steps
    max_replans: int = 12
    time_budget_s: float = 1800.0
    # Faults injected on purpose (tests, demonstrations): "grasp:N" makes the N-th grasp
    # attempt close 15 cm off the object.
    faults: tuple[str, ...] = ()
    gui: bool = False
    algorithm: str = "shycobra"  # or "ss-replan" (binding.ALGORITHMS)
    viewing: Viewing = field(default_factory=Viewing)  # how the window shows it (gui)
    recording: Recording | None = None  # a video of the run, if any
    # Before a step runs, its constraints are evaluated at what the robot now believes of
    # the objects observed since the plan was made: one over an observed value beyond its
    # tolerance plus ``belief_margin`` means the step would fail as the robot now believes
    # the world (a pick closing outside its capture region), and it is not executed: the
    # robot replans from the belief. When the plan's binding left constraints violated, they
    # are evaluated at its bound values too, and a step beyond a tolerance plus
    # ``recheck_margin`` is not executed either (None: never check)
    recheck_margin: float | None = 0.01
    belief_margin: float = 0.0
    # A plan whose binding leaves constraints violated is bound again (same skeleton and
    # network, a fresh seed) up to this many times; the least violated binding is executed
    rebind_attempts: int = 2
    # A replan starts the steps it shares with the last plan's steps from the one that failed
    # on (the same action on the same objects) from that plan's binding, the failed step's
    # own values left out: PMPNBP keeps those that still hold and re-infers the rest from
    # them as elite samples (network/carry.py, inference/reuse.py)
    reuse_bindings: bool = True
    # The time budget passes after this many deadline checks instead of by the clock
    # (``deadline.CountedDeadline``, one for the whole run): a run cut short at the same
    # point on any machine (tests; ``$SHYCOBRA_DEADLINE_LOOKS``). None: by the clock
    deadline_looks: int | None = None
    # the memory every binding of the run must stay within (estimated before it allocates;
    # over it: MemoryBudgetError, exit 2). None: unbounded
    memory: MemoryBudget | None = None


__all__ = ["SimulationConfig"]

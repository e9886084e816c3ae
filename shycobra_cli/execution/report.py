"""What a simulated run reports: every executed step, every replan and why, the errors."""

from __future__ import annotations

from dataclasses import dataclass, field

from .outcome import ErrorKind


@dataclass
class StepRecord:
    index: int  # 1-based over the whole run
    action: str
    args: tuple[str, ...]
    outcome: str  # ok | unexpected | error
    detail: str = ""
    error: ErrorKind = ErrorKind.NONE  # an error's kind (StepOutcome.error_kind)
    missed: str = ""  # the constraint a CONSTRAINT error missed

    def to_dict(self) -> dict:
        return {
            "index": self.index,
            "action": self.action,
            "args": list(self.args),
            "outcome": self.outcome,
            "detail": self.detail,
        }


@dataclass
class ReplanRecord:
    after_step: int  # the run's step count when it replanned (0: the first plan)
    reason: str
    plan_length: int = 0
    planning_time_s: float = 0.0
    status: str = ""
    violated: tuple[str, ...] = ()  # factors the inference left beyond tolerance
    bindings: int = 1  # inferences run on this skeleton (a violated binding is bound again)
    kept: int = 0  # the last plan's values kept as they were (inference/reuse.py)
    # how failed steps changed this binding (execution/failures.py), '' when none did
    rule: str = ""

    def to_dict(self) -> dict:
        return {
            "rule": self.rule,
            "violated": list(self.violated),
            "bindings": self.bindings,
            "kept": self.kept,
            "after_step": self.after_step,
            "reason": self.reason,
            "plan_length": self.plan_length,
            "planning_time_s": round(self.planning_time_s, 3),
            "status": self.status,
        }


@dataclass
class SimulationReport:
    success: bool = False
    reason: str = ""
    errors: int = 0  # executed steps whose effect did not happen (the paper's N.E)
    steps: list[StepRecord] = field(default_factory=list)
    plans: list[ReplanRecord] = field(default_factory=list)
    timing: dict[str, float] = field(default_factory=dict)  # planning time by stage, summed
    execution_time_s: float = 0.0
    seed: int = 0
    timed_out: bool = False  # the time budget ended the run (planning or between steps)

    @property
    def replans(self) -> int:
        return max(0, len(self.plans) - 1)

    @property
    def planning_time_s(self) -> float:
        return sum(p.planning_time_s for p in self.plans)

    def to_dict(self) -> dict:
        return {
            "success": self.success,
            "reason": self.reason,
            "timed_out": self.timed_out,
            "errors": self.errors,
            "replans": self.replans,
            "planning_time_s": round(self.planning_time_s, 3),
            "planning_breakdown_s": {k: round(v, 3) for k, v in self.timing.items()},
            "execution_time_s": round(self.execution_time_s, 3),
            "seed": self.seed,
            "steps": [s.to_dict() for s in self.steps],
            "plans": [p.to_dict() for p in self.plans],
        }

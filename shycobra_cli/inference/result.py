"""What inference returns: each factor's violation and weight at the binding, the binding."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class FactorReport:
    constraint: str
    label: str
    variables: tuple[str, ...]
    step: int
    violation: float
    tolerance: float
    log_weight: float  # at the binding as planned, no noise
    # the robust weight the inference maximised: mixed over the noise's and the beliefs'
    # sub-samples (None where not computed; equal to log_weight without noise)
    robust_log_weight: float | None = None

    @property
    def weight(self) -> float:
        return float(np.exp(self.log_weight))

    @property
    def satisfied(self) -> bool:
        return self.violation <= self.tolerance


@dataclass
class InferenceResult:
    assignment: dict[str, np.ndarray]
    factors: list[FactorReport]
    iterations: int
    history: list[float] = field(default_factory=list)  # best joint log weight per iteration
    seconds: dict[str, float] = field(default_factory=dict)
    # the deadline stopped the inference before it was done: the binding is the best so far
    timed_out: bool = False
    # a replan's carried values kept as they were (inference/reuse.py), not re-inferred
    kept: int = 0
    # why PMPNBP's iterations stopped (pmpnbp.STOP_*: converged, settled, ceiling, deadline);
    # "" for a binding not made by PMPNBP (the SS-Replan* baseline's)
    stop: str = ""

    @property
    def violated(self) -> list[FactorReport]:
        return [f for f in self.factors if not f.satisfied]

    @property
    def solved(self) -> bool:
        return not self.violated


__all__ = ["FactorReport", "InferenceResult"]

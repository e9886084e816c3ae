"""A failed step changes the next binding (paper Algorithm 1's replanning, our reading).

A step whose effect did not happen was bound with values that failed where it is: the
replan must not bind it the same way again. The run remembers, for each step (its action
and objects), the configurations it was bound with each time it failed (``FailureMemory``);
the next plan's network excludes them from that step's candidates (``Exclusion``: an
``Unlike`` factor on the step's variable, network/exclusion.py), for SHY-COBRA and SS-Replan*
alike — PMPNBP weighs a candidate inside an exclusion down as it weighs any violated
constraint, and the sampler's test rejects it. What counts as the same value is the world's
(``exclusion_radius``): in the kitchen, a posture within 0.1 rad on every joint of one that
failed (the IK cache's own test of two solutions being one), so a grip is bound on another
IK solution of its handle and a pick turns its hand to another grasp.

After CASCADE_RUN failures of the same step in a row the exclusion widens to the world's
structural one (the cascade guard): in the kitchen, every posture within a quarter turn of a
joint of one that failed, another IK branch — another wrist or elbow branch for a grip,
another approach direction for a pick. A step that succeeds is forgotten. Where no binding
outside the exclusions holds, the inference keeps its least violated binding, which may be
the failed one again: the replan's record says so.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

CASCADE_RUN = 3
"""Failures of the same step in a row (the same action on the same objects, its effect not
happening each time, the step not succeeding between) after which a replan binds it
structurally differently: its configurations excluded within the world's structural radius
of every one that failed (the kitchen's: a quarter turn of a joint, another IK branch) rather
than the distinct one (0.1 rad). Three: two failures of one binding and of its nearest
alternative are what joint and pose noise alone explain in the benches (no more than two
errors of one kind in a row at the defaults); a third says the step's way of doing it
fails here. The same for both algorithms: it lives in the run, not in either binder."""

StepIdentity = tuple[str, tuple[str, ...]]  # action, objects


@dataclass(frozen=True)
class Exclusion:
    """Values a replan must not bind a step's parameter to again: within ``radius`` (the
    largest per-coordinate difference) of any of ``values`` (K, d)."""

    step: StepIdentity
    parameter: str  # e.g. "?q"
    values: np.ndarray
    radius: float
    structural: bool  # the cascade guard's radius


@dataclass
class FailureMemory:
    """What failed, step by step, since each step last succeeded."""

    failed: dict[StepIdentity, dict[str, list[np.ndarray]]] = field(default_factory=dict)
    running: dict[StepIdentity, int] = field(default_factory=dict)  # failures in a row
    types: dict[tuple[StepIdentity, str], str] = field(default_factory=dict)

    def failure(self, step: StepIdentity, values: dict[str, tuple[str, np.ndarray]]) -> None:
        """The step failed, bound with ``values`` (parameter -> (type, value)), the values
        it chose itself."""
        seen = self.failed.setdefault(step, {})
        for parameter, (type_name, value) in values.items():
            seen.setdefault(parameter, []).append(np.asarray(value, float))
            self.types[step, parameter] = type_name
        self.running[step] = self.running.get(step, 0) + 1

    def success(self, step: StepIdentity) -> None:
        """The step's effect happened: what failed of it before says nothing now."""
        self.failed.pop(step, None)
        self.running.pop(step, None)

    def exclusions(self, radius) -> list[Exclusion]:
        """The exclusions for the next plan: each failed step's remembered values of a type
        ``radius(type, structural)`` gives a radius for (None: not excluded)."""
        out = []
        for step, params in self.failed.items():
            structural = self.running.get(step, 0) >= CASCADE_RUN
            for parameter, values in params.items():
                r = radius(self.types[step, parameter], structural)
                if r is not None:
                    out.append(Exclusion(step, parameter, np.stack(values), r, structural))
        return out


def rule_text(applied: list[tuple[Exclusion, bool]], running: dict[StepIdentity, int]) -> str:
    """What the exclusions did to the replan, for its record, from (exclusion, whether the
    new binding keeps out of it): '(close-drawer drawer2) failed twice in a row: ?q bound
    beyond 0.1 of the 2 values that failed'."""
    by_step: dict[StepIdentity, list[tuple[Exclusion, bool]]] = {}
    for e, kept_out in applied:
        by_step.setdefault(e.step, []).append((e, kept_out))
    parts = []
    for step, items in by_step.items():
        n = running.get(step, 0)
        times = {1: "once", 2: "twice"}.get(n, f"{n} times")
        e = items[0][0]
        out = [x.parameter for x, ok in items if ok]
        back = [x.parameter for x, ok in items if not ok]
        said = [f"{', '.join(out)} bound beyond {e.radius:.2g} of the {len(e.values)} value"
                f"{'s' * (len(e.values) > 1)} that failed"] if out else []  # fmt: skip
        said += [f"{', '.join(back)} bound as it failed (nothing else held)"] if back else []
        guard = f" (the cascade guard: {CASCADE_RUN} in a row, another IK branch)"
        parts.append(
            f"({step[0]} {' '.join(step[1])}) failed {times} in a row: "
            f"{'; '.join(said)}{guard if e.structural else ''}"
        )
    return "; ".join(parts)


def kept_out(e: Exclusion, value: np.ndarray) -> bool:
    """Whether ``value`` lies outside the exclusion (beyond its radius of every value)."""
    gap = np.max(np.abs(np.asarray(value, float)[None] - e.values), axis=1)
    return bool(np.all(gap >= e.radius))


__all__ = ["CASCADE_RUN", "Exclusion", "FailureMemory", "StepIdentity", "kept_out", "rule_text"]

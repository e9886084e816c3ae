"""One bound step's constraint functions evaluated at given values. The executor checks what
the arm really reached; the loop checks what the robot now believes before it acts (a step
whose binding an observation has moved the belief away from is replanned, not executed)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..plugins import REGISTRY, Registry


@dataclass(frozen=True)
class StepViolation:
    constraint: str
    args: tuple[str, ...]
    amount: float  # the constraint function's value
    tolerance: float

    def __str__(self) -> str:
        return (
            f"{self.constraint}({', '.join(self.args)}) at {self.amount:.3g} "
            f"(tolerance {self.tolerance:.3g})"
        )


def step_violations(
    step,
    values: dict[str, np.ndarray],
    world,
    world_name: str,
    registry: Registry = REGISTRY,
    select: Callable[[object, dict[str, str]], bool] | None = None,
    slack: float = 0.0,
) -> list[StepViolation]:
    """The step's constraints (those ``select(atom, types)`` keeps, types: parameter ->
    continuous type) whose value at ``values`` exceeds their tolerance plus ``slack``;
    constraints over a parameter missing from ``values`` are skipped, and so are the
    conditional ones' (``(forall … (imply FACT C))``) over what they quantify: their factors
    are the network's, one a matching fact."""
    types = {p.name: p.type[0] for p in step.continuous}
    found = []
    for item in step.action.constraints:
        atom = getattr(item, "constraint", item)  # a conditional constraint's atom
        quantified = {v.name for v in getattr(item, "variables", ())}
        if quantified & set(atom.args):
            continue  # bound per fact of the state the step starts from: not by the step alone
        if any(a in types and a not in values for a in atom.args):
            continue
        if select is not None and not select(atom, types):
            continue
        spec = registry.find_constraint(atom.name, world_name)
        args = [values[a][None] if a in types else step.symbolic.get(a, a) for a in atom.args]
        amount = float(spec.function(world, *args)[0])
        if amount > spec.tolerance + slack:
            shown = tuple(str(step.symbolic.get(a, a)) for a in atom.args)
            found.append(StepViolation(spec.name, shown, amount, spec.tolerance))
    return found

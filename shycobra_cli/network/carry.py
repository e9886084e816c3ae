"""What a new plan's network shares with an earlier plan's: the continuous parameters of the
steps both skeletons have — the same action on the same objects, the n-th time it appears —
keyed so that a replan can start from the earlier binding's values (docs/noise.md)."""

from __future__ import annotations

import numpy as np

from ..planner.skeleton import Skeleton
from .graph import ConstraintNetwork

StepKey = tuple[str, tuple[str, ...], int, str]  # action, objects, occurrence, parameter


def variable_keys(net: ConstraintNetwork, skeleton: Skeleton, first: int = 0) -> dict[int, StepKey]:
    """Each variable of ``net`` keyed by the first step parameter bound to it, among the
    steps from ``first`` on (occurrences counted from there, as a replan from that step
    counts them)."""
    seen: dict[tuple[str, tuple[str, ...]], int] = {}
    out: dict[int, StepKey] = {}
    steps = list(zip(skeleton.steps, net.step_bindings))[first:]
    for step, binding in steps:
        which = (step.action.name, tuple(step.args))
        nth = seen.get(which, 0)
        seen[which] = nth + 1
        for param, var in binding.items():
            out.setdefault(var, (*which, nth, param))
    return out


def keyed_values(
    net: ConstraintNetwork,
    skeleton: Skeleton,
    assignment: dict[str, np.ndarray],
    first: int = 0,
    failed: bool = False,
) -> dict[StepKey, np.ndarray]:
    """A binding's values by step key, of the steps from ``first`` on — without step
    ``first``'s own values when it ``failed`` (its effect did not happen, or the belief says
    it would not: what it was bound with is no value to start from, let alone keep)."""
    keys = variable_keys(net, skeleton, first)
    drop = set(net.step_bindings[first].values()) if failed else set()
    return {
        key: np.asarray(assignment[net.variables[var].name], dtype=float)
        for var, key in keys.items()
        if net.variables[var].name in assignment and var not in drop
    }


def carried_over(
    net: ConstraintNetwork, skeleton: Skeleton, earlier: dict[StepKey, np.ndarray]
) -> dict[int, np.ndarray]:
    """The variables of ``net`` an earlier binding (``keyed_values``) has a value for."""
    out = {}
    for var, key in variable_keys(net, skeleton).items():
        value = earlier.get(key)
        if value is not None and value.shape == (net.variables[var].dimension,):
            out[var] = value
    return out


__all__ = ["StepKey", "carried_over", "keyed_values", "variable_keys"]

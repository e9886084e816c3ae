"""What a replan keeps of the last binding (paper Algorithm 1's replanning, our reading).

After an observation that changes a few beliefs (a drawer inspected, a pick that missed and
left the pear 1.5 cm from where it was), most of the last plan's values still hold: the
motions at the other stations, the placements, the grasps of other objects. A replan's
``start`` (``network/carry.py``: the values of the steps both plans share) is therefore
split in two before PMPNBP runs:

* **kept** — a carried value every factor on it holds at, evaluated now (under the new
  belief's most likely values, as finely as decoding checks), with none of those factors
  touching a value that must be chosen afresh: it enters the network as a ``Known`` value;
* **re-inferred** — every value a step of the new plan chooses that the last one did not, the
  values of every factor the change broke, and the carried values one factor away from
  either (a motion into a configuration that must move moves too): PMPNBP binds these, from
  the carried values as elite samples.

Where that binding leaves a factor violated, the kept values that factor touches, and those
one factor away from them, are released and bound again, from what the attempt found
(``released``; a re-inferred value next to a kept one is pinned by it: a basin placement by
the kept grasp that later picks it up there), ``RELEASES`` times at most, and not when the
violated factors touch no kept value (the attempt would be the same again: three of a cook
run's eight failed attempts were); then the whole network, from the carried values
(``infer``): keeping values is a shortcut, never a reason to fail.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..language.syntax import Known
from ..network.graph import ConstraintNetwork
from ..plugins import Registry
from .priors import most_likely


def kept_values(
    net: ConstraintNetwork,
    registry: Registry,
    world,
    world_name: str,
    start: dict[int, np.ndarray],
) -> dict[int, np.ndarray]:
    """The carried values of ``start`` that still hold and touch nothing re-inferred."""
    value: dict[int, np.ndarray] = {}
    for i, v in enumerate(net.variables):
        if v.belief is not None:  # known, or believed: at its most likely, as PMPNBP holds it
            value[i] = most_likely(v.belief, v.dimension)
        elif i in start:
            value[i] = np.asarray(start[i], float)
    chosen = {i for i, v in enumerate(net.variables) if v.belief is None}
    fresh = {i for i in chosen if i not in start}  # a new step's values
    broken: set[int] = set()
    for f in net.factors:
        if any(a in fresh for a in f.variables) or not (set(f.variables) & chosen):
            continue
        spec = registry.find_constraint(f.constraint, world_name)
        args = [value[a][None] if isinstance(a, int) else a for a in f.arguments]
        v = float(np.asarray(spec.function(world, *args), float)[0])
        if not v <= spec.tolerance:  # NaN fails too
            broken |= set(f.variables)
    near = _sharing_a_factor(net, (fresh | broken) & chosen)
    return {i: value[i] for i in chosen if i in start and i not in near}


def _sharing_a_factor(net: ConstraintNetwork, variables: set[int]) -> set[int]:
    """The variables and every variable sharing a factor with one of them."""
    return set(variables) | {
        a for f in net.factors if set(f.variables) & variables for a in f.variables
    }


# times a failed binding with kept values releases some and tries again before the whole
# network is bound (on the kitchen's cook, a first release solved 3 of the 4 failures seen)
RELEASES = 2


def released(
    net: ConstraintNetwork, kept: dict[int, np.ndarray], violated: list[tuple[str, ...]]
) -> dict[int, np.ndarray]:
    """``kept`` without the values of the violated factors (their variables' names) and those
    sharing a factor with them."""
    index = {v.name: i for i, v in enumerate(net.variables)}
    touched = {index[name] for names in violated for name in names if name in index}
    near = _sharing_a_factor(net, touched)
    return {i: x for i, x in kept.items() if i not in near}


def with_kept(net: ConstraintNetwork, kept: dict[int, np.ndarray]) -> ConstraintNetwork:
    """The network with the kept values ``Known``: the same variables, in the same order."""
    variables = [
        replace(v, belief=Known(v.name, tuple(float(x) for x in kept[i]))) if i in kept else v
        for i, v in enumerate(net.variables)
    ]
    return ConstraintNetwork(variables, list(net.factors), list(net.step_bindings))


__all__ = ["RELEASES", "kept_values", "released", "with_kept"]

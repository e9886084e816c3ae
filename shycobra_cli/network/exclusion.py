"""Values a network must not bind again (execution/failures.py): an ``Unlike`` factor on the
variable a failed step's parameter is bound to, the step's first occurrence in the new
skeleton (a replan starts from the step that failed). The factor's symbolic argument names
the excluded values, which the world holds (``exclude``): the network stays a network of
variables and names, and every binder evaluates the factor as it evaluates any other."""

from __future__ import annotations

from ..planner.skeleton import Skeleton
from .carry import variable_keys
from .graph import ConstraintNetwork, Factor

UNLIKE = "Unlike"


def excluding(net: ConstraintNetwork, skeleton: Skeleton, exclusions, world) -> list:
    """Add an ``Unlike`` factor to ``net`` for each exclusion whose step the skeleton has,
    its values registered with the world (``world.exclude(name, values, radius)``); each
    applied exclusion with the name of its variable."""
    keys = variable_keys(net, skeleton)
    by_key = {(k[0], k[1], k[3]): var for var, k in keys.items() if k[2] == 0}
    touched = []
    for n, e in enumerate(exclusions):
        var = by_key.get((e.step[0], tuple(e.step[1]), e.parameter))
        if var is None or net.variables[var].belief is not None:
            continue
        name = world.exclude(f"failed-{n}", e.values, e.radius)
        step = net.variables[var].step
        net.factors.append(Factor(UNLIKE, (var, name), step))
        touched.append((e, net.variables[var].name))
    return touched


__all__ = ["UNLIKE", "excluding"]

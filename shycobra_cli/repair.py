"""What a physics replay refused of a bound plan, as factors a rebinding must satisfy.

A world that validates a plan (the kitchen's physics replay) reports, with each step it
finds invalid, a ``Refusal``: the states the step's binding passes through that physics
refused (a motion's states in collision, a placement that did not hold), each with a
radius in a weighted L1 metric within which a state is refused too. Where the world can
bound how fast what it measured changes (the arm's joint reach: turning the joints by Δ
moves any point of the arm, and so a penetration, by at most Σ reach_j |Δ_j|), the radius is
a certificate: a state within it is as refused as the one measured. A rebinding gets one
factor a refusal (``refusal_factors``), violated by how far a candidate's states reach into
the refused balls, under a constraint that exists only in the registry the rebinding uses
(``with_refusals``) — the world's own constraints are untouched."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .network.graph import ConstraintNetwork, Factor
from .plugins import ConstraintSpec, Registry

CHUNK = 8  # refused states compared with a batch at once (memory: M x S x CHUNK x D floats)


@dataclass(frozen=True)
class Refusal:
    """States (K, D) of step ``step`` (1-based) that physics refused, each with a radius (K,)
    in the metric Σ_d weights_d |x_d - s_d|; ``trace`` maps the step's continuous arguments
    ``params`` ((M, d) arrays, in order) to the states (M, S, D) a binding of them passes
    through, in the refused states' space. ``scale``: the world's unit for the radius (the
    factor's log weight is -0.5 (reach-in / scale)^2); ``reason``: what physics found."""

    step: int
    params: tuple[str, ...]
    arg_types: tuple[str, ...]
    states: np.ndarray
    radius: np.ndarray
    weights: np.ndarray
    trace: Callable[..., np.ndarray]
    scale: float
    reason: str

    def violation(self, *args: np.ndarray) -> np.ndarray:
        """(M,) how far (in the radius' units) the deepest state each binding passes through
        lies inside a refused state's ball; 0 outside them all."""
        traced = np.asarray(self.trace(*args), dtype=float)
        worst = np.zeros(traced.shape[0])
        for start in range(0, len(self.states), CHUNK):
            s = self.states[start : start + CHUNK]
            r = self.radius[start : start + CHUNK]
            dist = np.abs(traced[:, :, None, :] - s[None, None]) @ self.weights  # (M, S, k)
            worst = np.maximum(worst, np.max(r[None, None] - dist, axis=(1, 2)))
        return np.maximum(worst, 0.0)


def refusal_name(n: int) -> str:
    """The constraint name of the n-th refusal of a plan (1-based): ``Refused-n``."""
    return f"Refused-{n}"


def with_refusals(registry: Registry, world_name: str, refusals: list[Refusal]) -> Registry:
    """A registry with the world's plugins and one constraint per refusal (``refusal_name``),
    for the rebinding; ``registry`` itself is not changed."""
    registry.load_plugins(world_name)
    constraints = dict(registry.constraints)
    for n, refusal in enumerate(refusals, start=1):
        name = refusal_name(n)

        def function(world, *args, refusal=refusal):
            return refusal.violation(*args)

        constraints[(world_name, name.lower())] = ConstraintSpec(
            name,
            world_name,
            refusal.arg_types,
            function,
            refusal.scale,
            0.0,
            f"Physics refused step {refusal.step}: {refusal.reason}; a binding keeps out of "
            "the refused states' balls.",
        )
    return Registry(
        constraints,
        dict(registry.generators),
        dict(registry.worlds),
        registry.loaded,
        set(registry.loaded_worlds),
    )


def refusal_factors(net: ConstraintNetwork, refusals: list[Refusal]) -> list[Factor]:
    """One factor a refusal, over the variables its step binds its ``params`` to."""
    out = []
    for n, refusal in enumerate(refusals, start=1):
        binding = net.step_bindings[refusal.step - 1]
        args = tuple(binding[p] for p in refusal.params)
        out.append(Factor(refusal_name(n), args, refusal.step))
    return out


def with_factors(net: ConstraintNetwork, factors: list[Factor]) -> ConstraintNetwork:
    """The network with ``factors`` added (the variables and step bindings shared)."""
    return ConstraintNetwork(net.variables, [*net.factors, *factors], net.step_bindings)


__all__ = ["Refusal", "refusal_factors", "refusal_name", "with_factors", "with_refusals"]

"""The registered constraint function behind each factor of a network."""

from __future__ import annotations

from ..errors import InputError
from ..network.graph import ConstraintNetwork
from ..plugins import ConstraintSpec, Registry


def factor_specs(
    net: ConstraintNetwork, registry: Registry, world_name: str
) -> list[ConstraintSpec]:
    """Per factor, its constraint's spec in the world; an unknown name or a wrong number of
    arguments is an InputError at the factor's source location."""
    specs = []
    for f in net.factors:
        spec = registry.find_constraint(f.constraint, world_name)
        if spec is None:
            raise InputError(
                f"unknown constraint '{f.constraint}' in world '{world_name}'; registered: "
                + ", ".join(registry.names(world_name)),
                f.loc,
            )
        if len(spec.arg_types) != len(f.arguments):
            raise InputError(
                f"constraint {spec.signature} takes {len(spec.arg_types)} arguments, "
                f"given {len(f.arguments)}",
                f.loc,
            )
        specs.append(spec)
    return specs

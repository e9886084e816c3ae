"""Constraint functions, generators and worlds, registered by decorator or entry point."""

from .registry import (
    REGISTRY,
    Clearance,
    ConstraintSpec,
    GeneratorContext,
    GeneratorSpec,
    Registry,
    Spread,
    constraint,
    generator,
    world,
)

__all__ = [
    "REGISTRY",
    "Clearance",
    "ConstraintSpec",
    "GeneratorContext",
    "GeneratorSpec",
    "Registry",
    "Spread",
    "constraint",
    "generator",
    "world",
]

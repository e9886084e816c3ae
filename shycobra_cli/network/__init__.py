"""The constraint network: variables, factors, and the skeleton compiler."""

from .compiler import compile_network
from .graph import ConstraintNetwork, Factor, Variable

__all__ = ["ConstraintNetwork", "Factor", "Variable", "compile_network"]

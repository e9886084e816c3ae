"""Acting under uncertainty (paper Algorithm 1): belief, noise, the execute-observe-replan loop."""

from .belief import Belief, ParticleSet
from .config import SimulationConfig
from .loop import simulate
from .noise import NoiseModel
from .report import SimulationReport, StepRecord

__all__ = [
    "Belief",
    "NoiseModel",
    "ParticleSet",
    "SimulationConfig",
    "SimulationReport",
    "StepRecord",
    "simulate",
]

"""Inference over constraint networks: initial samples and max-product PMPNBP."""

from .pmpnbp import FactorReport, InferenceResult, PMPNBPConfig, infer

__all__ = ["FactorReport", "InferenceResult", "PMPNBPConfig", "infer"]

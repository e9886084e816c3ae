"""Inference over constraint networks: initial samples and max-product PMPNBP."""

from .pmpnbp import PMPNBPConfig
from .result import FactorReport, InferenceResult
from .run import factor_reports, infer, refined

__all__ = ["FactorReport", "InferenceResult", "PMPNBPConfig", "factor_reports", "infer", "refined"]

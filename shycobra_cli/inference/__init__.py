"""Inference over constraint networks: initial samples and max-product PMPNBP."""

from .run import factor_reports, infer, refined
from .pmpnbp import PMPNBPConfig
from .result import FactorReport, InferenceResult

__all__ = ["FactorReport", "InferenceResult", "PMPNBPConfig", "factor_reports", "infer", "refined"]

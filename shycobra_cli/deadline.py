"""A deadline: the instant, on the monotonic clock, by which planning must be done.

One value is made where a budget is given (``plan --time-limit``, a simulated run's
``--time-budget``) and passed explicitly down the pipeline — Fast Downward gets what remains,
the initial samples, the warm start, the PMPNBP iterations, the decoding sweeps and
SS-Replan*'s sampler look at it at their loop boundaries and stop with the best they have
(cooperative checks: no threads, no signals, no global state). ``Deadline()`` never expires.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass


@dataclass(frozen=True)
class Deadline:
    end: float = math.inf  # ``time.monotonic()`` at the deadline; inf: none

    @classmethod
    def after(cls, seconds: float) -> Deadline:
        """The deadline ``seconds`` from now."""
        return cls(time.monotonic() + seconds)

    def remaining(self) -> float:
        """Seconds left (0 once expired; inf without a deadline)."""
        return max(0.0, self.end - time.monotonic())

    def expired(self) -> bool:
        return time.monotonic() >= self.end


__all__ = ["Deadline"]

"""A deadline: the instant, on the monotonic clock, by which planning must be done.

One value is made where a budget is given (``plan --time-limit``, a simulated run's
``--time-budget``) and passed explicitly down the pipeline — Fast Downward gets what remains,
the initial samples, the warm start, the PMPNBP iterations, the decoding sweeps and
SS-Replan*'s sampler look at it at their loop boundaries and stop with the best they have
(cooperative checks: no threads, no signals, no global state). ``Deadline()`` never expires.

A ``CountedDeadline`` passes after a number of those checks instead of at an instant: a plan
or a run cut short at the same point on a fast machine and on a slow one (how the tests cut
planning short; ``$SHYCOBRA_DEADLINE_LOOKS`` gives the commands one, cli/budgets.py).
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


@dataclass
class CountedDeadline:
    """A deadline that ``looks`` checks (``expired()`` calls) find not passed; the next one
    and every later one find it passed, whatever the clock says. Until then ``remaining()``
    is unbounded (Fast Downward has its own limit), after it 0."""

    looks: int
    seen: int = 0  # checks made so far

    def expired(self) -> bool:
        self.seen += 1
        return self.seen > self.looks

    def remaining(self) -> float:
        return 0.0 if self.seen > self.looks else math.inf


__all__ = ["CountedDeadline", "Deadline"]

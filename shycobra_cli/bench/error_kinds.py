"""A run's errors by action and kind, as the bench's ``error_steps`` and ``cascade`` columns
have them: each error step's kind is the one its executor reported (``StepOutcome.error``,
carried by the ``StepRecord``), never read back from its detail text."""

from __future__ import annotations

from ..execution.outcome import ErrorKind, error_label

CASCADE = 4  # errors of one kind in a row that the bench's summary counts as a cascade


def error_kind(step) -> str:
    """An error step's action and kind: a grasp that did not hold, a constraint the reached
    configuration missed (by its name: Handle, Press…), a motion that hit the kitchen, a
    placement that did not stay: "pick-from-drawer/grasp". A kind the executor did not give
    is "error"."""
    kind = ErrorKind.OTHER if step.error is ErrorKind.NONE else step.error
    return f"{step.action}/{error_label(kind, step.missed)}"


def error_kinds(steps) -> str:
    """The run's errors counted by action and kind (``error_kind``)."""
    counts: dict[str, int] = {}
    for step in steps:
        if step.outcome == "error":
            key = error_kind(step)
            counts[key] = counts.get(key, 0) + 1
    return " ".join(f"{k}:{n}" for k, n in counts.items())


def longest_cascade(steps) -> int:
    """The longest run of consecutive executed steps that were all errors of one kind
    (``error_kind``): the same failing binding or motion tried again and again. 0 without
    errors; any other step between two errors ends the run."""
    longest, run, last = 0, 0, None
    for step in steps:
        kind = error_kind(step) if step.outcome == "error" else None
        run = run + 1 if kind is not None and kind == last else (1 if kind is not None else 0)
        last = kind
        longest = max(longest, run)
    return longest


__all__ = ["CASCADE", "error_kind", "error_kinds", "longest_cascade"]

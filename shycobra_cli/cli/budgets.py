"""What a command may spend: its deadline (the clock, or $SHYCOBRA_DEADLINE_LOOKS checks)
and the memory a binding may take (--max-memory)."""

from __future__ import annotations

import math
import os
import re

import click

from ..deadline import CountedDeadline, Deadline
from ..errors import InputError
from ..inference.memory import DEFAULT_SHARE, MemoryBudget

# The environment variable that makes every budget a command is given pass after this many
# deadline checks instead of by the clock (``deadline.CountedDeadline``): how the tests cut a
# plan, a simulated run or a bench run short at the same point on any machine
DEADLINE_LOOKS = "SHYCOBRA_DEADLINE_LOOKS"


def deadline_looks() -> int | None:
    """``$SHYCOBRA_DEADLINE_LOOKS`` as a number of checks, or None when it is not set."""
    text = os.environ.get(DEADLINE_LOOKS, "").strip()
    if not text:
        return None
    if not text.isdigit():
        raise InputError(f"{DEADLINE_LOOKS}={text}: expected a whole number of deadline checks")
    return int(text)


def budget_deadline(seconds: float) -> Deadline | CountedDeadline:
    """The deadline of a budget of ``seconds`` from now (or, with ``$SHYCOBRA_DEADLINE_LOOKS``
    set, the one that passes after that many checks)."""
    looks = deadline_looks()
    return Deadline.after(seconds) if looks is None else CountedDeadline(looks)


_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}
_SIZE = re.compile(r"\s*([0-9.]+(?:e[0-9]+)?)\s*([KMGT]?)B?\s*", re.IGNORECASE)
_SHARE = re.compile(r"\s*([0-9.]+)\s*%\s*")


def _memory_size(ctx, param, value: str | None) -> str | None:
    """Checks --max-memory's text (the bound itself is read when a command needs it:
    ``memory_budget``)."""
    if value is not None:
        _parse_memory(value)
    return value


def _parse_memory(value: str) -> tuple[float | None, float | None]:
    """``4G`` -> (4 GiB, None), ``50%`` -> (None, 0.5); a bad size is a usage error."""
    size, share = _SIZE.fullmatch(value), _SHARE.fullmatch(value)
    try:
        bytes_ = float(size.group(1)) * _UNITS[size.group(2).upper()] if size else None
        part = float(share.group(1)) / 100 if share else None
    except ValueError:
        bytes_ = part = None
    if not any(x is not None and x > 0 and math.isfinite(x) for x in (bytes_, part)):
        raise click.BadParameter(
            f"expected a size such as 4G, 512M, 2000000000 (bytes) or 50%, got {value!r}",
            param_hint="--max-memory",
        )
    return bytes_, part


def memory_budget(value: str | None, runs: int = 1) -> MemoryBudget:
    """The bound of --max-memory (a size, or a share of the memory available now), or by
    default ``DEFAULT_SHARE`` of what is available, each split between ``runs`` at once."""
    if value is None:
        return MemoryBudget.default(runs=runs)
    size, share = _parse_memory(value)
    if share is not None:
        return MemoryBudget.default(share, runs, f"--max-memory {value}")
    per = f" over {runs} runs at once" if runs > 1 else ""
    return MemoryBudget(int(size / runs), f"--max-memory {value}{per}")


def max_memory_option(split: str = ""):
    """--max-memory: the memory budget of a binding (plan, simulate, bench)."""
    return click.option(
        "--max-memory",
        callback=_memory_size,
        metavar="SIZE",
        help="Most memory a binding may take: 4G, 512M, a number of bytes, or a share of the "
        "memory available such as 50%. A binding estimated above it (from M, J, the "
        "network's variables and its paths' states) is refused before it allocates: one "
        f"line, exit 2.{split} [default: {DEFAULT_SHARE:.0%} of the memory available when "
        "the command starts]",
    )

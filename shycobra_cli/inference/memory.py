"""Memory is a budget like time: what binding a network will allocate, estimated before it
allocates, and refused (exit 2, one line with the estimate) when that exceeds the bound.

The estimate counts float64 numbers from what the inference holds, without running it:

* every variable's M samples, ``KEPT`` times over: its support and belief, its initial
  samples, the decoding's candidates (support and belief together), the draws and the
  decoding's proposals and perturbations; and a message of M weights on every edge
  (factor, variable) and a prior on every variable;
* the largest single batch a constraint function or a generator is called with: its rows
  (M, times J sub-samples where a noisy or believed variable takes part — an expensive
  factor's messages only on ``lazy_messages`` rows with at most ``expensive_subsamples``;
  a generator draws M rows of it) times the numbers of a row, times ``WORK`` temporaries a
  number. A trajectory counts as the path it is checked along: a motion factor has two
  configurations of one type and a trajectory of k of them (its via points), checked at
  ``STATES_PER_SEGMENT`` states on each of its k + 1 segments.

Measured against the peak resident memory binding added to the process
(benchmarks/memory.py): planar two-discs at M = 2000-20000, J = 16 took 16-155 MB, estimated
2.2x that; kitchen cook at M = 100-1000, J = 16 took 3-36 MB, estimated 1.8-2.3x, and at
M = 400, J = 64 40 MB, estimated 1.4x. SS-Replan* draws batches of
``SequentialConfig.batch`` rows whatever M and J are.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..language.syntax import Known
from .pmpnbp import PMPNBPConfig
from .sequential import SequentialConfig

BYTES_PER_NUMBER = 8  # float64
KEPT = 12  # M-sample arrays of each variable alive at once (module docstring)
WORK = 16  # temporaries a constraint function or a generator makes per number of its batch
STATES_PER_SEGMENT = 12  # the finest resolution a packaged world checks a path at
DEFAULT_SHARE = 0.8  # of the memory available when the command starts: the default bound


@dataclass(frozen=True)
class MemoryEstimate:
    bytes: int
    samples: int  # M (or SS-Replan*'s batch)
    subsamples: int  # J where it multiplies rows (1: none do)
    variables: int
    numbers: int  # of one sample of every variable
    path_states: int  # of the longest path checked (0: no motion)

    def describe(self) -> str:
        paths = f", paths of {self.path_states} states" if self.path_states else ""
        return (
            f"about {size_text(self.bytes)} (M = {self.samples} samples, J = "
            f"{self.subsamples} sub-samples, {self.variables} variables of {self.numbers} "
            f"numbers{paths})"
        )


@dataclass(frozen=True)
class MemoryBudget:
    """The most bytes one binding may take, and where that bound came from (for the
    message: ``--max-memory 4G``, or the default share of what is available)."""

    bytes: int
    source: str

    @classmethod
    def default(
        cls, share: float = DEFAULT_SHARE, runs: int = 1, given: str | None = None
    ) -> MemoryBudget:
        """``share`` of the memory available now, split between ``runs`` at once (``given``:
        the flag that asked for it; None: the default, which says how to set it)."""
        free = available_memory()
        per = f", over {runs} runs at once" if runs > 1 else ""
        what = f"{share:.0%} of the {size_text(free)} available{per}"
        source = f"{given}: {what}" if given else f"{what}; --max-memory sets it"
        return cls(int(free * share / runs), source)


class MemoryBudgetError(InputError):
    """The binding would need more memory than its budget (exit 2)."""


def available_memory() -> int:
    """Bytes of memory available for new allocations: MemAvailable of /proc/meminfo (what
    the kernel can give without swapping), else the physical memory (os.sysconf)."""
    meminfo = Path("/proc/meminfo")
    if meminfo.is_file():
        for line in meminfo.read_text().splitlines():
            name, _, value = line.partition(":")
            if name == "MemAvailable" and value.split()[1:] == ["kB"]:
                return int(value.split()[0]) * 1024
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def size_text(n: float) -> str:
    """Bytes as a person reads them: ``18.2 GB``, ``640 MB`` (powers of 1024)."""
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if n < 1024 or unit == "TB":
            return f"{n:.0f} {unit}" if unit in ("B", "KB") else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")


def _path_states(net, factor) -> dict[int, tuple[int, int]]:
    """The trajectories among a factor's variables, as variable -> (states, numbers a
    state): a variable whose dimension is k times that of two others of one type (a
    motion's start and end configurations and its k via points)."""
    variables = [net.variables[a] for a in factor.variables]
    out = {}
    for a, v in zip(factor.variables, variables):
        ends = [w for w in variables if w is not v and w.type != v.type]
        for w in ends:
            same = sum(u.type == w.type for u in variables)
            if same >= 2 and v.dimension > w.dimension and v.dimension % w.dimension == 0:
                segments = v.dimension // w.dimension + 1
                out[a] = (segments * STATES_PER_SEGMENT + 1, w.dimension)
                break
    return out


def estimate_memory(
    net,
    expensive: list[bool],
    config: PMPNBPConfig | None = None,
    noise: dict | None = None,
    algorithm: str = "shycobra",
) -> MemoryEstimate:
    """What binding ``net`` allocates at its peak (module docstring), in bytes: by PMPNBP
    with ``config`` and execution noise on the types ``noise`` names, or (``ss-replan``) by
    SS-Replan*'s batches. ``expensive``: per factor, whether its constraint is (its messages
    are evaluated on a few rows)."""
    config = config or PMPNBPConfig()
    pmpnbp = algorithm == "shycobra"
    m, j = (config.samples, config.noise_subsamples) if pmpnbp else (SequentialConfig.batch, 1)
    variables = net.variables
    numbers = sum(v.dimension for v in variables)
    edges = sum(len(f.variables) for f in net.factors)
    held = m * (KEPT * numbers + edges + len(variables))
    noisy_types = set(noise or ())
    subsampled = {
        i
        for i, v in enumerate(variables)
        if not isinstance(v.belief, Known)
        and (v.type in noisy_types or (config.robust_beliefs and v.belief is not None))
    }
    largest, longest, used_j = 0, 0, 1
    for f, costly in zip(net.factors, expensive):
        paths = _path_states(net, f)
        width = sum(
            paths[a][0] * paths[a][1] if a in paths else variables[a].dimension for a in f.variables
        )
        longest = max([longest, *(states for states, _ in paths.values())])
        jf = j if pmpnbp and subsampled & set(f.variables) else 1
        rows = m * jf
        if costly and pmpnbp and config.lazy_messages < m:
            # an expensive factor's messages: the lazy rows, its first sub-samples
            rows = config.lazy_messages * min(jf, config.expensive_subsamples)
        largest = max(largest, max(rows, m) * width)  # a generator draws M rows of any
        used_j = max(used_j, jf)
    total = (held + WORK * largest) * BYTES_PER_NUMBER
    return MemoryEstimate(int(total), m, used_j, len(variables), numbers, longest)


def require_within(estimate: MemoryEstimate, budget: MemoryBudget | None) -> None:
    """Refuse (``MemoryBudgetError``, exit 2) a binding estimated above the budget."""
    if budget is not None and estimate.bytes > budget.bytes:
        raise MemoryBudgetError(
            f"memory: binding this plan needs {estimate.describe()}, more than the bound of "
            f"{size_text(budget.bytes)} ({budget.source}); lower --samples or --subsamples"
        )


__all__ = [
    "MemoryBudget",
    "MemoryBudgetError",
    "MemoryEstimate",
    "available_memory",
    "estimate_memory",
    "require_within",
    "size_text",
]

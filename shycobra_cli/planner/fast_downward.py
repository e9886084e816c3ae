"""Run the real Fast Downward planner bundled by the ``up-fast-downward`` wheel.

The driver ``downward/fast-downward.py`` is located from the installed package's files without
importing ``up_fast_downward`` (whose ``__init__`` needs unified_planning). It is called with an
argument list (no shell), in a fresh temporary directory (FD writes ``output.sas`` and
``sas_plan`` into its working directory), with ``--overall-time-limit``.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError, PlannerFailure

DEFAULT_ALIAS = "lama-first"
OPTIMAL_SEARCH = "astar(lmcut())"
# lmcut rejects conditional effects and axioms (FD compiles forall/imply preconditions into
# axioms); hmax is admissible and supports both.
OPTIMAL_FALLBACK_SEARCH = "astar(hmax())"

_SOLVED = {0, 1, 2, 3}
_UNSOLVABLE = {10, 11, 12, 13}
_OUT_OF_TIME = {21, 23, 24}
_OUT_OF_MEMORY = {20, 22}
_INPUT_ERROR = {30, 31, 33, 36}
_UNSUPPORTED = {34, 37}


# In "auto" mode the optimal search gets this share of the time limit (at most this many
# seconds) before the satisficing alias takes over: short skeletons matter when every step
# has continuous parameters to bind, and optimal search is quick on such tasks.
AUTO_OPTIMAL_SECONDS = 10.0
MODES = ("auto", "optimal", "satisficing")


@dataclass(frozen=True)
class PlannerConfig:
    """How Fast Downward is run. ``mode``: ``optimal`` (astar(lmcut()), astar(hmax()) where
    lmcut cannot), ``satisficing`` (the alias), or ``auto`` (optimal for up to 10 s or half
    the time limit, then the alias)."""

    mode: str = "auto"
    time_limit: float = 60.0
    alias: str = DEFAULT_ALIAS

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"planner mode must be one of {', '.join(MODES)}, not {self.mode!r}")


@dataclass
class PlannerResult:
    status: str  # solved | unsolvable
    steps: list[tuple[str, tuple[str, ...]]] = field(default_factory=list)
    cost: float | None = None
    configuration: str = ""
    seconds: float = 0.0


def find_driver() -> Path:
    """Path of Fast Downward's ``fast-downward.py`` (``$SHYCOBRA_FAST_DOWNWARD`` overrides)."""
    override = os.environ.get("SHYCOBRA_FAST_DOWNWARD")
    if override:
        path = Path(override)
        if not path.is_file():
            raise PlannerFailure(f"SHYCOBRA_FAST_DOWNWARD={override} is not a file")
        return path
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        raise PlannerFailure("Fast Downward is not installed (pip install up-fast-downward)")
    for location in spec.submodule_search_locations:
        driver = Path(location) / "downward" / "fast-downward.py"
        if driver.is_file():
            return driver
    raise PlannerFailure("the up-fast-downward package has no downward/fast-downward.py driver")


_COST = re.compile(r";\s*cost\s*=\s*([0-9.eE+-]+)")


def parse_plan(text: str) -> tuple[list[tuple[str, tuple[str, ...]]], float]:
    """Steps and cost of a ``sas_plan`` file."""
    steps: list[tuple[str, tuple[str, ...]]] = []
    cost: float | None = None
    for line in text.splitlines():
        line = line.strip()
        if line.startswith(";"):
            m = _COST.match(line)
            if m:
                cost = float(m.group(1))
        elif line.startswith("(") and line.endswith(")"):
            name, *args = line[1:-1].split()
            steps.append((name.lower(), tuple(a.lower() for a in args)))
    return steps, float(len(steps)) if cost is None else cost


def _last_error(log: str) -> str:
    log = re.sub(r"b'(.*?)'", lambda m: m.group(1).encode().decode("unicode_escape"), log)
    lines = [ln.strip() for ln in log.splitlines() if ln.strip()]
    for ln in reversed(lines):
        if any(w in ln.lower() for w in ("error", "unsupported", "not supported", "exception")):
            return ln.removeprefix("Error: ").strip()
    return lines[-1] if lines else "no output"


@dataclass(frozen=True)
class _Attempt:
    """One configuration to try: driver options (before the files) and search options (after)."""

    label: str
    driver_options: tuple[str, ...] = ()
    search_options: tuple[str, ...] = ()
    budget: float | None = None  # seconds; None: whatever remains of the time limit
    may_time_out: bool = False  # out of time (or unsupported) moves on to the next attempt


def _run(driver: Path, domain: Path, problem: Path, workdir: Path, attempt: _Attempt, limit: float):
    plan_file = workdir / "sas_plan"
    cmd = [
        sys.executable,
        str(driver),
        "--overall-time-limit",
        f"{max(1, round(limit))}s",
        "--plan-file",
        str(plan_file),
        *attempt.driver_options,
        str(domain),
        str(problem),
        *attempt.search_options,
    ]
    try:
        proc = subprocess.run(
            cmd, cwd=workdir, capture_output=True, text=True, timeout=limit + 30, check=False
        )
    except subprocess.TimeoutExpired:
        raise PlannerFailure(
            f"Fast Downward did not stop within its time limit of {limit:g}s"
        ) from None
    plans = sorted(workdir.glob("sas_plan*"), key=lambda p: (len(p.name), p.name))
    return proc.returncode, proc.stdout + proc.stderr, plans[-1].read_text() if plans else None


def _attempts(config: PlannerConfig) -> list[_Attempt]:
    satisficing = _Attempt(f"--alias {config.alias}", driver_options=("--alias", config.alias))
    if config.mode == "satisficing":
        return [satisficing]
    budget = None
    if config.mode == "auto":
        budget = min(AUTO_OPTIMAL_SECONDS, config.time_limit / 2)
    optimal = [
        _Attempt(
            search,
            search_options=("--search", search),
            budget=budget,
            may_time_out=config.mode == "auto",
        )
        for search in (OPTIMAL_SEARCH, OPTIMAL_FALLBACK_SEARCH)
    ]
    return optimal + [satisficing] if config.mode == "auto" else optimal


def run_fast_downward(domain_pddl: str, problem_pddl: str, config: PlannerConfig) -> PlannerResult:
    """Plan with Fast Downward on plain PDDL text; raise on planner or input failure."""
    driver = find_driver()
    start = time.perf_counter()
    attempts = _attempts(config)
    with tempfile.TemporaryDirectory(prefix="shycobra-fd-") as tmp:
        workdir = Path(tmp)
        domain, problem = workdir / "domain.pddl", workdir / "problem.pddl"
        domain.write_text(domain_pddl)
        problem.write_text(problem_pddl)
        for i, attempt in enumerate(attempts):
            remaining = config.time_limit - (time.perf_counter() - start)
            if remaining <= 0:
                break
            if attempt.budget is not None:
                remaining = min(remaining, attempt.budget)
            code, log, plan_text = _run(driver, domain, problem, workdir, attempt, remaining)
            label = attempt.label
            if code in _SOLVED and plan_text is not None:
                steps, cost = parse_plan(plan_text)
                return PlannerResult("solved", steps, cost, label, time.perf_counter() - start)
            if code in _UNSOLVABLE:
                return PlannerResult(
                    "unsolvable", configuration=label, seconds=time.perf_counter() - start
                )
            if code in _UNSUPPORTED and i + 1 < len(attempts):
                continue
            if code in _OUT_OF_TIME and attempt.may_time_out:
                continue
            if code in _OUT_OF_TIME:
                raise PlannerFailure(f"Fast Downward hit the time limit of {config.time_limit:g}s")
            if code in _OUT_OF_MEMORY:
                raise PlannerFailure("Fast Downward ran out of memory")
            if code in _INPUT_ERROR:
                raise InputError(f"Fast Downward rejected the input: {_last_error(log)}")
            if code in _UNSUPPORTED:
                raise InputError(f"Fast Downward does not support this input: {_last_error(log)}")
            raise PlannerFailure(f"Fast Downward failed (exit {code}): {_last_error(log)}")
    raise PlannerFailure(f"Fast Downward hit the time limit of {config.time_limit:g}s")

"""Run the real Fast Downward planner bundled by the ``up-fast-downward`` wheel.

The driver ``downward/fast-downward.py`` is located from the installed package's files without
importing ``up_fast_downward`` (whose ``__init__`` needs unified_planning). It is called with an
argument list (no shell), in a fresh temporary directory (FD writes ``output.sas`` and
``sas_plan`` into its working directory), in a session of its own.

Time: the wall clock here is what bounds a run. Each attempt has a deadline; at it the whole
process group (the driver, the translator, the search) is killed. Fast Downward's own limits
are CPU rlimits in whole seconds, and its ``--overall-time-limit`` gives the search only what
the translator left *rounded down*: under a second left meant a CPU limit of 0 and an instant
SIGXCPU (exit 232 = 256 − 24), even on a task it solves in 0.04 s. So the translator and the
search each get ``--*-time-limit`` of the attempt's budget rounded *up* (at least 1 s) as a
backstop, and the deadline is enforced here.

Exits: Fast Downward's documented codes (0–3 a plan, 10–13 no plan, 20–24 out of memory or
time, 30–37 errors), and exits by signal in every convention they reach us in (see
``signal_of``): SIGXCPU is out of time, SIGKILL the kernel's out-of-memory killer.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..deadline import Deadline
from ..errors import InputError, PlannerFailure

DEFAULT_ALIAS = "lama-first"
OPTIMAL_SEARCH = "astar(lmcut())"
# lmcut rejects conditional effects and axioms (FD compiles forall/imply preconditions into
# axioms); hmax is admissible and supports both.
OPTIMAL_FALLBACK_SEARCH = "astar(hmax())"

_SOLVED = {0, 1, 2, 3}
_UNSOLVABLE = {10, 11, 12, 13}
_OUT_OF_TIME = {21, 23, 24}  # 24: out of memory and of time
_OUT_OF_MEMORY = {20, 22}
_INPUT_ERROR = {30, 31, 33, 36}
_UNSUPPORTED = {34, 37}

# How a run of Fast Downward ended (``classify_exit``).
SOLVED = "solved"
UNSOLVABLE = "unsolvable"
OUT_OF_TIME = "out-of-time"
OUT_OF_MEMORY = "out-of-memory"
REJECTED = "input-error"
UNSUPPORTED = "unsupported"
FAILED = "failed"

# In "auto" mode the optimal search gets this share of the time limit (at most
# AUTO_OPTIMAL_SECONDS) before the satisficing alias takes over: short skeletons matter when
# every step has continuous parameters to bind, and optimal search is quick on such tasks.
# However long the optimal attempt would take, it is stopped at its share, so the satisficing
# attempt always has the rest (at least 1 − AUTO_OPTIMAL_SHARE of the limit).
AUTO_OPTIMAL_SECONDS = 10.0
AUTO_OPTIMAL_SHARE = 0.5
MODES = ("auto", "optimal", "satisficing")


def signal_of(returncode: int) -> int | None:
    """The signal that ended Fast Downward, read from an exit code, or None.

    A signal reaches us as ``-N`` (the driver itself was killed: ``subprocess``'s convention),
    as ``256 - N`` (the driver passes a killed component's ``-N`` on with ``sys.exit``, which
    the OS reports modulo 256: SIGXCPU is 232) or as ``128 + N`` (a shell wrapper's).
    Fast Downward's own codes (0–37) are never signals."""
    top = signal.NSIG - 1
    if returncode < 0 and -returncode <= top:
        return -returncode
    if 256 - top <= returncode < 256:
        return 256 - returncode
    if 128 < returncode <= 128 + top:
        return returncode - 128
    return None


def signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def classify_exit(returncode: int) -> str:
    """What a Fast Downward exit code means: ``SOLVED`` (if a plan was written),
    ``UNSOLVABLE``, ``OUT_OF_TIME``, ``OUT_OF_MEMORY``, ``REJECTED``, ``UNSUPPORTED`` or
    ``FAILED``.

    By signal: SIGXCPU (a CPU rlimit: FD's own or the user's ``ulimit -t``) is out of time;
    SIGKILL is out of memory — the kernel's OOM killer sends it, while the hard CPU limit that
    could too comes a second after a SIGXCPU that FD answers by exiting with 23, and the
    deadline kill sent from here is recognised by the caller before any exit code is read."""
    if returncode in _SOLVED:
        return SOLVED
    if returncode in _UNSOLVABLE:
        return UNSOLVABLE
    if returncode in _OUT_OF_TIME:
        return OUT_OF_TIME
    if returncode in _OUT_OF_MEMORY:
        return OUT_OF_MEMORY
    if returncode in _INPUT_ERROR:
        return REJECTED
    if returncode in _UNSUPPORTED:
        return UNSUPPORTED
    sig = signal_of(returncode)
    if sig == signal.SIGXCPU:
        return OUT_OF_TIME
    if sig == signal.SIGKILL:
        return OUT_OF_MEMORY
    return FAILED


def describe_exit(returncode: int) -> str:
    """``exit 232, SIGXCPU`` / ``exit 35``: an exit code as a message shows it."""
    sig = signal_of(returncode)
    return f"exit {returncode}" + (f", {signal_name(sig)}" if sig is not None else "")


@dataclass(frozen=True)
class PlannerConfig:
    """How Fast Downward is run. ``mode``: ``optimal`` (astar(lmcut()), astar(hmax()) where
    lmcut cannot), ``satisficing`` (the alias), or ``auto`` (optimal for up to 10 s or half
    the time limit, then the alias for the rest). ``time_limit``: wall-clock seconds for all
    attempts together."""

    mode: str = "auto"
    time_limit: float = 60.0
    alias: str = DEFAULT_ALIAS
    # auto: the optimal attempt's seconds at most (and at most AUTO_OPTIMAL_SHARE of the limit)
    optimal_seconds: float = AUTO_OPTIMAL_SECONDS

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
    share: float | None = None  # seconds of the limit for this group; None: what remains
    may_time_out: bool = False  # out of time (or unsupported) moves on to the next attempt


@dataclass(frozen=True)
class _Run:
    """How one run of the driver ended."""

    returncode: int
    log: str
    plan_text: str | None
    killed_at_deadline: bool = False


def _plan_text(workdir: Path) -> str | None:
    """The best complete plan written (anytime searches write sas_plan.1, .2, …); a file cut
    short by a kill has no cost line yet and does not count."""
    plans = sorted(workdir.glob("sas_plan*"), key=lambda p: (len(p.name), p.name))
    for plan in reversed(plans):
        text = plan.read_text()
        if _COST.search(text):
            return text
    return None


def component_limit(seconds: float) -> str:
    """Fast Downward's per-component CPU limit for a budget of ``seconds``: rounded up, at
    least 1 s (the deadline, enforced here, is the real bound)."""
    return f"{max(1, math.ceil(seconds))}s"


def _run(
    driver: Path, domain: Path, problem: Path, workdir: Path, attempt: _Attempt, seconds: float
) -> _Run:
    for old in workdir.glob("sas_plan*"):
        old.unlink()
    limit = component_limit(seconds)
    cmd = [
        sys.executable,
        str(driver),
        "--translate-time-limit",
        limit,
        "--search-time-limit",
        limit,
        "--plan-file",
        str(workdir / "sas_plan"),
        *attempt.driver_options,
        str(domain),
        str(problem),
        *attempt.search_options,
    ]
    proc = subprocess.Popen(
        cmd,
        cwd=workdir,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,  # its own process group: a deadline kills the search too
    )
    try:
        log, _ = proc.communicate(timeout=max(seconds, 0.0))
        killed = False
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        log, _ = proc.communicate()
        killed = True
    except BaseException:  # KeyboardInterrupt: leave no planner running
        _kill_group(proc)
        proc.wait()
        raise
    return _Run(proc.returncode, log or "", _plan_text(workdir), killed)


def _kill_group(proc: subprocess.Popen) -> None:
    with contextlib.suppress(ProcessLookupError):  # already gone
        os.killpg(proc.pid, signal.SIGKILL)


def _attempts(config: PlannerConfig) -> list[_Attempt]:
    satisficing = _Attempt(f"--alias {config.alias}", driver_options=("--alias", config.alias))
    if config.mode == "satisficing":
        return [satisficing]
    share = None
    if config.mode == "auto":
        share = min(config.optimal_seconds, config.time_limit * AUTO_OPTIMAL_SHARE)
    optimal = [
        _Attempt(
            search,
            search_options=("--search", search),
            share=share,
            may_time_out=config.mode == "auto",
        )
        for search in (OPTIMAL_SEARCH, OPTIMAL_FALLBACK_SEARCH)
    ]
    return optimal + [satisficing] if config.mode == "auto" else optimal


def run_fast_downward(
    domain_pddl: str, problem_pddl: str, config: PlannerConfig, deadline: Deadline | None = None
) -> PlannerResult:
    """Plan with Fast Downward on plain PDDL text; raise on planner or input failure.

    The attempts run one after the other within ``config.time_limit`` (wall clock), or what
    remains of ``deadline`` if that is less (the limit of the whole of planning). The optimal
    attempts of ``auto`` mode share one deadline, ``share`` seconds after the first starts (a
    fallback after an unsupported lmcut gets what the first left of it); the last attempt has
    whatever remains of the limit."""
    driver = find_driver()
    out_of_time = PlannerFailure(f"Fast Downward hit the time limit of {config.time_limit:g}s")
    left = math.inf if deadline is None else deadline.remaining()
    if left < config.time_limit:
        config = replace(config, time_limit=left)
    start = time.perf_counter()
    end = start + config.time_limit
    attempts = _attempts(config)
    with tempfile.TemporaryDirectory(prefix="shycobra-fd-") as tmp:
        workdir = Path(tmp)
        domain, problem = workdir / "domain.pddl", workdir / "problem.pddl"
        domain.write_text(domain_pddl)
        problem.write_text(problem_pddl)
        group_end = end
        for i, attempt in enumerate(attempts):
            if i == 0 or attempt.share != attempts[i - 1].share:
                now = time.perf_counter()
                group_end = end if attempt.share is None else min(end, now + attempt.share)
            seconds = group_end - time.perf_counter()
            if seconds <= 0:
                if attempt.may_time_out:
                    continue
                raise out_of_time
            run = _run(driver, domain, problem, workdir, attempt, seconds)
            label = attempt.label
            outcome = OUT_OF_TIME if run.killed_at_deadline else classify_exit(run.returncode)
            if run.plan_text is not None and (outcome in (SOLVED, OUT_OF_TIME)):
                # an anytime search stopped at the deadline keeps its best plan
                steps, cost = parse_plan(run.plan_text)
                return PlannerResult("solved", steps, cost, label, time.perf_counter() - start)
            if outcome == UNSOLVABLE:
                return PlannerResult(
                    "unsolvable", configuration=label, seconds=time.perf_counter() - start
                )
            if outcome == UNSUPPORTED and i + 1 < len(attempts):
                continue
            if outcome in (OUT_OF_TIME, OUT_OF_MEMORY) and attempt.may_time_out:
                continue
            if outcome == OUT_OF_TIME:
                raise out_of_time
            if outcome == OUT_OF_MEMORY:
                raise PlannerFailure(
                    f"Fast Downward ran out of memory ({describe_exit(run.returncode)})"
                )
            if outcome == REJECTED:
                raise InputError(f"Fast Downward rejected the input: {_last_error(run.log)}")
            if outcome == UNSUPPORTED:
                raise InputError(
                    f"Fast Downward does not support this input: {_last_error(run.log)}"
                )
            raise PlannerFailure(
                f"Fast Downward failed ({describe_exit(run.returncode)}): {_last_error(run.log)}"
            )
    raise out_of_time

"""Fast Downward's limits: a tight limit still plans, exits by signal read as what they are."""

from __future__ import annotations

import signal
import textwrap
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import CORPUS, needs_corpus

from shycobra_cli.cli import main
from shycobra_cli.errors import PlannerFailure
from shycobra_cli.planner.fast_downward import (
    FAILED,
    OUT_OF_MEMORY,
    OUT_OF_TIME,
    SOLVED,
    UNSOLVABLE,
    PlannerConfig,
    classify_exit,
    component_limit,
    run_fast_downward,
    signal_of,
)
from shycobra_cli.resources import data_root

PLANAR = ("domains/planar/domain.pddl", "problems/planar/pick-place.pddl")


def _packaged(*names: str) -> list[str]:
    return [str(data_root() / n) for n in names]


def test_a_one_second_limit_still_plans_the_planar_task():
    # in auto mode the optimal attempt gets half a second: FD's own rounding left its search
    # a CPU limit of 0 s and an instant SIGXCPU (exit 232) before
    result = CliRunner().invoke(main, ["plan", *_packaged(*PLANAR), "--time-limit", "1"])
    assert result.exit_code == 0, result.output
    assert "(place d1 goal)" in result.stdout


@needs_corpus
def test_an_optimal_attempt_that_cannot_finish_leaves_the_rest_to_the_satisficing_one():
    # childsnack p01: astar(lmcut()) does not solve it in 4 s, lama-first in 0.1 s
    root = CORPUS / "classical" / "childsnack-opt14-strips"
    domain = (root / "domain.pddl").read_text()
    problem = (root / "child-snack_pfile01.pddl").read_text()
    start = time.perf_counter()
    result = run_fast_downward(domain, problem, PlannerConfig(mode="auto", time_limit=1))
    assert result.status == "solved"
    assert result.configuration == "--alias lama-first"
    assert time.perf_counter() - start < 1.5  # the limit, plus the kill
    with pytest.raises(PlannerFailure, match="time limit of 1s"):
        run_fast_downward(domain, problem, PlannerConfig(mode="optimal", time_limit=1))


@pytest.mark.parametrize(
    "code,sig",
    [
        (-24, signal.SIGXCPU),  # the driver itself killed (subprocess's convention)
        (232, signal.SIGXCPU),  # the driver's sys.exit(-24) for a killed search, modulo 256
        (128 + 24, signal.SIGXCPU),  # a shell wrapper's convention
        (-9, signal.SIGKILL),
        (247, signal.SIGKILL),
        (137, signal.SIGKILL),
        (139, signal.SIGSEGV),
        (245, signal.SIGSEGV),
    ],
)
def test_signal_exit_codes_name_their_signal(code, sig):
    assert signal_of(code) == sig


def test_fast_downwards_own_codes_are_not_signals():
    assert all(signal_of(code) is None for code in range(0, 128))


@pytest.mark.parametrize(
    "code,outcome",
    [
        (0, SOLVED),
        (2, SOLVED),  # a plan, then out of time
        (11, UNSOLVABLE),
        (22, OUT_OF_MEMORY),
        (23, OUT_OF_TIME),
        (24, OUT_OF_TIME),  # out of memory and time
        (232, OUT_OF_TIME),  # SIGXCPU
        (-24, OUT_OF_TIME),
        (152, OUT_OF_TIME),
        (247, OUT_OF_MEMORY),  # SIGKILL: the OOM killer
        (-9, OUT_OF_MEMORY),
        (245, FAILED),  # SIGSEGV: a crash
        (35, FAILED),  # driver critical error
    ],
)
def test_exit_codes_classify(code, outcome):
    assert classify_exit(code) == outcome


def test_component_limits_round_up_to_whole_seconds():
    assert component_limit(0.2) == "1s"
    assert component_limit(1.0) == "1s"
    assert component_limit(2.01) == "3s"


def _fake_driver(tmp_path: Path, optimal: str, satisficing: str) -> Path:
    """A stand-in for fast-downward.py: each branch is Python run for the optimal
    (``--search``) or the satisficing (``--alias``) attempt."""
    driver = tmp_path / "fake-fast-downward.py"
    driver.write_text(
        textwrap.dedent(
            """\
            import os, signal, sys
            from pathlib import Path
            plan = Path(sys.argv[sys.argv.index("--plan-file") + 1])
            if "--search" in sys.argv:
                {optimal}
            else:
                {satisficing}
            """
        ).format(optimal=optimal, satisficing=satisficing)
    )
    return driver


WRITE_PLAN = 'plan.write_text("(pick d1)\\n(place d1 goal)\\n; cost = 2 (unit cost)\\n")'
SIGXCPU_EXIT = "sys.exit(-24)"  # what the real driver does when its search got SIGXCPU
SELF_KILL = "os.kill(os.getpid(), signal.SIGKILL)"


def test_a_cpu_limit_signal_in_the_optimal_attempt_moves_on(tmp_path, monkeypatch):
    monkeypatch.setenv(
        "SHYCOBRA_FAST_DOWNWARD", str(_fake_driver(tmp_path, SIGXCPU_EXIT, WRITE_PLAN))
    )
    result = run_fast_downward("", "", PlannerConfig(mode="auto", time_limit=5))
    assert result.status == "solved"
    assert result.configuration == "--alias lama-first"
    assert [name for name, _ in result.steps] == ["pick", "place"]


@pytest.mark.parametrize(
    "branch,message",
    [
        (SIGXCPU_EXIT, "Fast Downward hit the time limit of 5s"),
        (SELF_KILL, "Fast Downward ran out of memory (exit -9, SIGKILL)"),
        ("os.kill(os.getpid(), signal.SIGSEGV)", "Fast Downward failed (exit -11, SIGSEGV)"),
    ],
)
def test_signal_exits_are_the_documented_planner_failures(tmp_path, branch, message):
    driver = _fake_driver(tmp_path, WRITE_PLAN, branch)
    result = CliRunner().invoke(
        main,
        ["plan", *_packaged(*PLANAR), "--satisficing", "--time-limit", "5", "--skeleton-only"],
        env={"SHYCOBRA_FAST_DOWNWARD": str(driver)},
    )
    assert result.exit_code == 3, result.output
    err = result.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith(f"shycobra plan: error: {message}"), err


def test_a_hung_planner_is_stopped_at_the_deadline(tmp_path, monkeypatch):
    driver = _fake_driver(tmp_path, WRITE_PLAN, "import time; time.sleep(60)")
    monkeypatch.setenv("SHYCOBRA_FAST_DOWNWARD", str(driver))
    start = time.perf_counter()
    with pytest.raises(PlannerFailure, match="time limit of 1s"):
        run_fast_downward("", "", PlannerConfig(mode="satisficing", time_limit=1))
    assert time.perf_counter() - start < 5

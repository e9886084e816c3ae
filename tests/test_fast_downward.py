"""Fast Downward's limits: a tight limit still plans, exits by signal read as what they are."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import CORPUS, needs_corpus

from shycobra_cli.cli import main
from shycobra_cli.errors import PlannerFailure
from shycobra_cli.language.writer import write_domain, write_problem
from shycobra_cli.planner.fast_downward import (
    FAILED,
    OUT_OF_MEMORY,
    OUT_OF_TIME,
    SOLVED,
    UNSOLVABLE,
    PlannerConfig,
    _attempts,
    classify_exit,
    component_limit,
    find_driver,
    parse_plan,
    run_fast_downward,
    signal_of,
)
from shycobra_cli.planner.projection import project
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

PLANAR = ("domains/planar/domain.pddl", "problems/planar/pick-place.pddl")


def _packaged(*names: str) -> list[str]:
    return [str(data_root() / n) for n in names]


def test_a_one_second_limit_leaves_every_attempt_a_whole_second_of_cpu(tmp_path):
    # in auto mode the optimal attempt of a 1 s limit gets half a second: FD's own rounding
    # left its search a CPU limit of 0 s and an instant SIGXCPU (exit 232) before
    attempts = _attempts(PlannerConfig(mode="auto", time_limit=1))
    assert attempts[0].share == 0.5
    limit = component_limit(attempts[0].share)
    assert limit == "1s"
    # the real Fast Downward with that attempt's limits plans the planar task (CPU-time
    # limits: what they allow does not depend on how busy the machine is)
    root = data_root()
    task = load_task(root / PLANAR[0], root / PLANAR[1])
    projection = project(task.domain, task.problem)
    (tmp_path / "domain.pddl").write_text(write_domain(projection.domain))
    (tmp_path / "problem.pddl").write_text(write_problem(projection.problem))
    done = subprocess.run(
        [sys.executable, str(find_driver()), "--translate-time-limit", limit,
         "--search-time-limit", limit, "--plan-file", str(tmp_path / "sas_plan"),
         str(tmp_path / "domain.pddl"), str(tmp_path / "problem.pddl"),
         *attempts[0].search_options],
        cwd=tmp_path, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert classify_exit(done.returncode) == SOLVED, done.stdout[-2000:]
    steps, _ = parse_plan((tmp_path / "sas_plan").read_text())
    assert ("place", ("d1", "goal")) in steps


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


@needs_corpus
def test_an_optimal_attempt_that_cannot_finish_leaves_the_rest_to_the_satisficing_one(
    tmp_path, monkeypatch
):
    # an optimal search that does not end (as astar(lmcut()) on childsnack p01, for seconds)
    # is stopped at its share of the limit, and the real lama-first plans in what remains
    root = CORPUS / "classical" / "childsnack-opt14-strips"
    domain = (root / "domain.pddl").read_text()
    problem = (root / "child-snack_pfile01.pddl").read_text()
    pid = tmp_path / "optimal.pid"
    hang = f"Path({str(pid)!r}).write_text(str(os.getpid())); signal.pause()"
    real = f"os.execv(sys.executable, [sys.executable, {str(find_driver())!r}, *sys.argv[1:]])"
    monkeypatch.setenv("SHYCOBRA_FAST_DOWNWARD", str(_fake_driver(tmp_path, hang, real)))
    config = PlannerConfig(mode="auto", time_limit=120, optimal_seconds=2)
    result = run_fast_downward(domain, problem, config)
    assert result.status == "solved" and result.steps
    assert result.configuration == "--alias lama-first"
    assert _gone(int(pid.read_text()))  # the optimal search was killed, not left running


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
    # the hung driver would exit without a plan after a minute ("failed"); stopped at the
    # deadline it is "the time limit", and its process is gone
    pid = tmp_path / "hung.pid"
    hang = f"Path({str(pid)!r}).write_text(str(os.getpid())); time.sleep(60)"
    driver = _fake_driver(tmp_path, WRITE_PLAN, f"import time; {hang}")
    monkeypatch.setenv("SHYCOBRA_FAST_DOWNWARD", str(driver))
    with pytest.raises(PlannerFailure, match="time limit of 2s"):
        run_fast_downward("", "", PlannerConfig(mode="satisficing", time_limit=2))
    assert _gone(int(pid.read_text()))

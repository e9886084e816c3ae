"""Deadlines inside planning (issue #15): every loop of the pipeline stops at the deadline
with the best binding it has; ``plan`` says ``timeout`` (exit 3), ``simulate`` and ``bench``
end the run at its time budget. Whether a run stopped is judged by what it counted
(iterations, decoding sweeps, batches), never by the wall clock."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from test_inference import _chain, line_registry

from shycobra_cli import progress
from shycobra_cli.baseline import bind
from shycobra_cli.binding import plan_task
from shycobra_cli.cli.budgets import DEADLINE_LOOKS
from shycobra_cli.deadline import CountedDeadline, Deadline
from shycobra_cli.errors import PlannerFailure
from shycobra_cli.inference import PMPNBPConfig, infer
from shycobra_cli.planner.fast_downward import PlannerConfig, run_fast_downward
from shycobra_cli.resources import data_root, domain_file, problem_file
from shycobra_cli.task import load_task

KITCHEN = domain_file("kitchen")
COOK = problem_file("kitchen", "cook")


class Switch:
    """A deadline that passes when the test says so (``on``)."""

    def __init__(self) -> None:
        self.on = False

    def expired(self) -> bool:
        return self.on

    def remaining(self) -> float:
        return 0.0 if self.on else math.inf


class Left:
    """A deadline with ``seconds`` left, however long the test takes."""

    def __init__(self, seconds: float) -> None:
        self.seconds = seconds

    def expired(self) -> bool:
        return self.seconds <= 0

    def remaining(self) -> float:
        return self.seconds


class Counting(progress.Reporter):
    """Counts the iterations and the final decoding's sweeps; turns ``switch`` on when
    iteration ``at_iteration`` (or the final decoding's first sweep) starts."""

    def __init__(self, switch: Switch, at_iteration: int | None = None, at_decode=False):
        self.switch, self.at_iteration, self.at_decode = switch, at_iteration, at_decode
        self.iterations, self.sweeps = 0, 0

    def iteration(self, k: int, total: int, best_log_weight: float) -> None:
        self.iterations += 1
        if k == self.at_iteration:
            self.switch.on = True

    def decode_sweep(self, refine: bool, total: int) -> None:
        if refine:
            self.sweeps += 1
            if self.at_decode:
                self.switch.on = True


def test_a_deadline_is_a_point_on_the_monotonic_clock():
    assert not Deadline().expired() and Deadline().remaining() == math.inf
    assert Deadline.after(0).expired() and Deadline.after(0).remaining() == 0.0
    before = time.monotonic()
    later = Deadline.after(100)
    after = time.monotonic()
    assert before + 100 <= later.end <= after + 100
    assert later.remaining() <= 100 and not later.expired()


def test_a_counted_deadline_passes_after_its_looks_whatever_the_clock():
    counted = CountedDeadline(2)
    assert counted.remaining() == math.inf
    assert [counted.expired() for _ in range(4)] == [False, False, True, True]
    assert counted.remaining() == 0.0 and counted.seen == 4
    assert CountedDeadline(0).expired()


def _infer(config: PMPNBPConfig, reporter: progress.Reporter, n: int = 5, deadline=None):
    offsets = [0.5, 1.0, -0.3, 1.2, 0.4, 0.2][: n - 1]
    net, world = _chain(n, offsets, None, prior_std=0.1)
    with progress.reporting(reporter):
        result = infer(
            net,
            line_registry(),
            world,
            "line",
            np.random.default_rng(0),
            config,
            deadline=deadline,
        )
    return net, result


LONG = PMPNBPConfig(samples=50, iterations=10, patience=99, decode_min_gain=0.0)


def test_iterations_stop_at_the_deadline_and_the_half_done_one_is_dropped():
    switch = Switch()
    seen = Counting(switch, at_iteration=4)
    net, result = _infer(LONG, seen, deadline=switch)
    assert result.timed_out
    assert result.iterations == 3 and len(result.history) == 3  # the 4th was cut and dropped
    assert seen.iterations == 4 and seen.sweeps == 0  # no decoding after the deadline
    assert set(result.assignment) == {v.name for v in net.variables}
    assert len(result.factors) == len(net.factors)  # every factor reported at the binding
    # without the deadline the same run goes to K
    _, full = _infer(LONG, Counting(Switch()))
    assert not full.timed_out and full.iterations == LONG.iterations


def test_decoding_stops_at_the_deadline_with_the_best_assignment_so_far():
    # unchecked initial samples: the forward pass's particles bind this chain exactly (its
    # generators solve each factor), which would leave the decoding nothing to change
    short = PMPNBPConfig(
        samples=50, iterations=2, patience=99, decode_min_gain=0.0, forward_pass=False
    )
    free = Counting(Switch())
    _, full = _infer(short, free)
    assert free.sweeps >= 2, "the check needs a decoding of more than one sweep"
    switch = Switch()
    cut = Counting(switch, at_decode=True)
    net, result = _infer(short, cut, deadline=switch)
    assert result.timed_out and result.iterations == short.iterations
    assert cut.sweeps == 1  # the first sweep stopped at its first variable, no second one
    assert not full.timed_out
    # what it returns is the best assignment of the iterations, as if there were no decoding
    _, undecoded = _infer(replace(short, decode_sweeps=0), Counting(Switch()))
    assert all(
        np.array_equal(result.assignment[k], undecoded.assignment[k]) for k in full.assignment
    )
    assert any(
        not np.array_equal(full.assignment[k], undecoded.assignment[k]) for k in full.assignment
    )
    assert set(result.assignment) == {v.name for v in net.variables}
    assert all(np.isfinite(f.violation) for f in result.factors)


def test_an_expired_deadline_still_gives_a_binding_of_every_variable():
    net, result = _infer(LONG, Counting(Switch()), deadline=Deadline.after(0))
    assert result.timed_out and result.iterations == 0 and result.history == []
    assert all(np.all(np.isfinite(x)) for x in result.assignment.values())
    assert len(result.factors) == len(net.factors)


def test_windows_stop_at_the_deadline_and_the_rest_gets_generator_samples():
    switch = Switch()
    config = PMPNBPConfig(iterations=10, patience=99, window=2, window_commit=1)
    net, result = _infer(config, Counting(switch, at_iteration=3), n=7, deadline=switch)
    assert result.timed_out and result.iterations == 2  # the first window, cut in its third
    assert set(result.assignment) == {v.name for v in net.variables}
    assert len(result.factors) == len(net.factors)  # reported on the whole network


def test_ss_replan_stops_before_its_next_batch_and_reports_its_partial_binding():
    n, offsets = 6, [0.5, 1.0, -0.3, 1.2, 0.4]
    net, world = _chain(n, offsets, None, prior_std=0.1)
    registry = line_registry(tolerance=1e-9)
    full = bind(net, registry, world, "line", np.random.default_rng(0))
    assert full.solved and not full.timed_out and full.iterations == n - 1  # a batch a step
    cut = bind(net, registry, world, "line", np.random.default_rng(0), deadline=CountedDeadline(2))
    assert cut.timed_out and cut.iterations == 2
    got = np.array([cut.assignment[f"x{k}"][0] for k in range(n)])
    assert np.allclose(np.diff(got)[:2], offsets[:2])  # the committed steps
    # the steps not reached keep a generator sample each
    assert set(cut.assignment) == {v.name for v in net.variables}


def test_the_warm_start_stops_at_the_deadline():
    from shycobra_cli.inference.sequential import SequentialConfig, SequentialSampler

    net, world = _chain(6, [0.5, 1.0, -0.3, 1.2, 0.4], None, prior_std=0.1)
    registry = line_registry(tolerance=1e-9)
    rng = np.random.default_rng(0)
    sampler = SequentialSampler(
        net, registry, world, "line", rng, SequentialConfig(), CountedDeadline(3)
    )
    bound, complete = sampler.run()
    assert not complete and sampler.timed_out and sampler.batches == 3
    assert len(bound) == 1 + 3  # x0 (its belief) and the three steps committed


def _recording_driver(tmp_path: Path) -> Path:
    """A stand-in for fast-downward.py that writes a plan and the CPU limit it was given."""
    driver = tmp_path / "fake-fast-downward.py"
    driver.write_text(
        textwrap.dedent(
            """\
            import sys
            from pathlib import Path
            plan = Path(sys.argv[sys.argv.index("--plan-file") + 1])
            limit = sys.argv[sys.argv.index("--search-time-limit") + 1]
            (Path(__file__).parent / "limit.txt").write_text(limit)
            plan.write_text("(pick d1)\\n; cost = 1 (unit cost)\\n")
            """
        )
    )
    return driver


def test_fast_downward_has_what_remains_of_the_deadline(tmp_path, monkeypatch):
    monkeypatch.setenv("SHYCOBRA_FAST_DOWNWARD", str(_recording_driver(tmp_path)))
    config = PlannerConfig(mode="satisficing", time_limit=60)
    run_fast_downward("", "", config)
    assert (tmp_path / "limit.txt").read_text() == "60s"
    run_fast_downward("", "", config, Left(2.5))
    assert (tmp_path / "limit.txt").read_text() == "3s"  # 2.5 s left, rounded up
    with pytest.raises(PlannerFailure, match="time limit of 60s"):
        run_fast_downward("", "", config, Left(0.0))


def test_ss_replan_on_a_kitchen_task_stops_at_the_deadline():
    task = load_task(KITCHEN, COOK)
    full = plan_task(task, seed=0, algorithm="ss-replan", validate=False)
    assert full.status == "solved" and full.inference.iterations > 5
    cut = plan_task(task, seed=0, algorithm="ss-replan", deadline=CountedDeadline(5))
    assert cut.status == "timeout" and cut.timed_out
    assert cut.inference.iterations == 5  # batches sampled before the deadline
    assert cut.validation is None  # a plan cut short is not validated
    assert len(cut.inference.assignment) == len(cut.network.variables)


# a plan cut short, by a count: the first plan of a kitchen task checks its deadline once
# for every variable it draws initial samples of (cook: 37) before the warm start and the
# iterations check it again; a full plan checks it hundreds of times
LOOKS = "20"


def _cli(*args: str, looks: str | None = LOOKS) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != DEADLINE_LOOKS}
    if looks is not None:
        env[DEADLINE_LOOKS] = looks
    return subprocess.run(
        [sys.executable, "-m", "shycobra_cli", *args],
        capture_output=True,
        text=True,
        check=False,
        env=env,
    )


def test_plan_cut_short_by_its_time_limit_is_timeout_exit_3_with_the_best_binding():
    done = _cli("plan", str(KITCHEN), str(COOK), "--json", "--time-limit", "1.5")
    assert done.returncode == 3, done.stderr
    assert "Traceback" not in done.stderr
    out = json.loads(done.stdout)
    assert out["status"] == "timeout"
    assert out["iterations"] < PMPNBPConfig.iterations  # stopped: not every iteration ran
    assert "validation" not in out
    # the best binding so far: every continuous parameter of every step, finite
    bound = [s["bindings"] for s in out["steps"] if s["bindings"]]
    assert bound and all(np.isfinite(v).all() for b in bound for v in b.values())
    # its factors, and the violated ones among them
    assert len(out["factors"]) > 0
    assert len(out["violated"]) == sum(not f["satisfied"] for f in out["factors"])
    text = _cli("plan", str(KITCHEN), str(COOK), "--time-limit", "1.5")
    assert text.returncode == 3 and "; timeout:" in text.stdout


def test_a_deadline_counted_in_checks_must_be_a_whole_number():
    done = _cli("plan", str(KITCHEN), str(COOK), looks="soon")
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip() == (
        f"shycobra plan: error: {DEADLINE_LOOKS}=soon: expected a whole number of deadline checks"
    )


def test_simulate_ends_the_run_when_its_first_plan_is_cut_short():
    done = _cli("simulate", str(KITCHEN), str(COOK), "--json", "--time-budget", "2")
    assert done.returncode == 3, done.stderr
    out = json.loads(done.stdout)
    assert not out["success"] and out["timed_out"]
    assert out["reason"].startswith("time budget of 2 s spent")
    assert out["steps"] == []  # nothing executed after the budget
    assert len(out["plans"]) == 1 and out["plans"][0]["status"] == "timeout"
    assert out["plans"][0]["bindings"] == 1  # no second binding past the deadline


def test_a_bench_run_that_times_out_is_a_failure_for_its_time_budget():
    from shycobra_cli.bench.runs import RunSpec, execute

    spec = RunSpec("cook", 1, 11, 12, "shycobra", 0.0, 0.0, 50, 10, time_budget_s=1.0)
    row = execute(replace(spec, deadline_looks=int(LOOKS)))
    assert row["success"] is False
    assert row["reason"].startswith("time budget of 1 s spent"), row["reason"]
    assert row["steps"] == 0


def test_the_planar_world_plans_within_a_generous_deadline():
    task = load_task(
        data_root() / "domains/planar/domain.pddl", data_root() / "problems/planar/pick-place.pddl"
    )
    plan = plan_task(task, seed=0, deadline=Deadline.after(3600))
    assert plan.status == "solved" and not plan.timed_out

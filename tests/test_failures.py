"""A failed step changes the next binding (execution/failures.py), for both algorithms: its
configurations are excluded from the step's candidates in the replan, within 0.1 rad on
every joint; after CASCADE_RUN failures in a row, within a quarter turn (another branch)."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.binding import make_world, plan_task
from shycobra_cli.execution import NoiseModel, SimulationConfig, simulate
from shycobra_cli.execution.failures import CASCADE_RUN, Exclusion, FailureMemory, kept_out
from shycobra_cli.inference import PMPNBPConfig
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task
from shycobra_cli.worlds.kitchen.arm import DISTINCT_POSTURE, SAME_BRANCH

ALGORITHMS = ("shycobra", "ss-replan")
SMALL = PMPNBPConfig(samples=40, iterations=4)


def _retrieve():
    return load_task(domain_file("kitchen"), problem_file("kitchen", "retrieve"))


def _open_drawer_grip(plan) -> np.ndarray:
    net = plan.network
    return plan.inference.assignment[net.variables[net.step_bindings[0]["?q"]].name]


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_failed_grip_is_not_bound_again(algorithm):
    # the same seed binds open-drawer's grip the same way in a fresh world; with the grip
    # it was bound with excluded, it binds another IK solution of the handle
    task = _retrieve()
    bound = [
        plan_task(task, SMALL, seed=3, validate=False, algorithm=algorithm, world=make_world(task))
        for _ in range(2)
    ]
    grip = _open_drawer_grip(bound[0])
    assert np.allclose(_open_drawer_grip(bound[1]), grip)  # deterministic: the same again
    step = bound[0].symbolic.skeleton.steps[0]
    failed = Exclusion((step.name, tuple(step.args)), "?q", grip[None], DISTINCT_POSTURE, False)
    replan = plan_task(
        task, SMALL, seed=3, validate=False, algorithm=algorithm, world=make_world(task),
        exclusions=[failed],
    )  # fmt: skip
    assert replan.status == "solved"
    assert len(replan.excluded) == 1  # one Unlike factor, on open-drawer's ?q
    assert kept_out(failed, _open_drawer_grip(replan))
    assert np.max(np.abs(_open_drawer_grip(replan) - grip)) >= DISTINCT_POSTURE


def test_the_memory_widens_an_exclusion_after_a_run_of_failures_and_forgets_a_success():
    memory, step = FailureMemory(), ("close-drawer", ("drawer2",))
    radius = {"conf": lambda structural: SAME_BRANCH if structural else DISTINCT_POSTURE}

    def exclusions():
        return memory.exclusions(lambda t, s: radius[t](s) if t in radius else None)

    q = np.zeros(7)
    memory.failure(step, {"?q": ("conf", q), "?t": ("traj", np.zeros(14))})
    (only,) = exclusions()  # the trajectory is no type the world excludes
    assert (only.parameter, only.radius, only.structural) == ("?q", DISTINCT_POSTURE, False)
    for k in range(1, CASCADE_RUN):
        memory.failure(step, {"?q": ("conf", q + k)})
    (guard,) = exclusions()
    assert guard.structural and guard.radius == SAME_BRANCH and len(guard.values) == CASCADE_RUN
    memory.success(step)
    assert exclusions() == []


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_the_replan_after_a_missed_pick_binds_it_differently_and_says_so(algorithm):
    # the first grasp is forced 15 cm off: the replan's record names the rule, and the
    # pick's new grasp posture lies beyond 0.1 rad of the one that failed
    task = _retrieve()
    config = SimulationConfig(SMALL, NoiseModel(0.0, 0.0), faults=("grasp:1",), algorithm=algorithm)
    records, steps = [], []
    report = simulate(
        task,
        config,
        seed=0,
        on_event=lambda kind, r: (records if kind == "plan" else steps).append(r),
    )
    assert report.errors >= 1
    missed = next(s for s in steps if s.outcome == "error")
    assert missed.action == "pick-from-drawer"
    after = next(r for r in records if r.after_step == missed.index)
    assert f"(pick-from-drawer pear {missed.args[1]}) failed once in a row" in after.rule
    assert "bound beyond 0.1 of the 1 value that failed" in after.rule

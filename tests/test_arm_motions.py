"""The arm's executed motions: a motion that hits the kitchen at one station stops and backs
out to where it started, and nothing of its step happens (a guarded motion's reflex); the
arm is not left at the motion's end, inside what it hit."""

from __future__ import annotations

import numpy as np

from shycobra_cli.binding import make_world
from shycobra_cli.execution import NoiseModel
from shycobra_cli.execution.outcome import ErrorKind
from shycobra_cli.planner.skeleton import skeleton_from_plan
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task

DOMAIN = domain_file("kitchen")
# 6 cm inside the cabinet (tests/test_simulate.py: no binding of a motion from it is free)
INSIDE = np.array([0.0, 1.2, 0.0, -0.8, 0.0, 2.0, 0.785])


def test_a_motion_that_hits_the_kitchen_backs_out_to_where_it_started():
    task = load_task(DOMAIN, problem_file("kitchen", "retrieve"))
    world = make_world(task)
    executor = world.executor(task, NoiseModel(0.0, 0.0), np.random.default_rng(0))
    start = executor.q.copy()
    assert world.arm.penetration(start[None], "cabinet")[0] == 0.0
    assert world.arm.penetration(INSIDE[None], "cabinet")[0] > 0.02
    end = start + np.r_[0.3, np.zeros(6)]  # where the motion was to end: clear, elsewhere
    assert world.arm.penetration(end[None], "cabinet", "drawer2")[0] == 0.0
    step = skeleton_from_plan(task.domain, [("pick-from-drawer", ("pear", "drawer2"))], 1.0).steps[
        0
    ]
    executor.drawer = "drawer2"
    world.set_open_drawer("drawer2")
    executor.restore()
    values = {
        "?q0": start,
        "?t": np.concatenate([INSIDE, INSIDE]),  # through the cabinet and back
        "?q": end,
        "?p": np.array([1.29, 0.0, 0.77, 0.0]),  # the prior's mean
        "?g": np.zeros(2),
    }
    outcome = executor.execute(step, values)
    assert not outcome.ok and "hit the kitchen" in outcome.detail
    assert outcome.error is ErrorKind.HIT and outcome.error_kind is ErrorKind.HIT
    assert "backed out" in outcome.detail
    assert outcome.kept == () and outcome.ended == ()  # the state keeps its arm at ?q0
    assert np.array_equal(executor.q, start) and executor.held is None
    assert world.arm.penetration(executor.q[None], "cabinet", "drawer2")[0] == 0.0

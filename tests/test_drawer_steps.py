"""Drawer steps in physics: the executor grips a handle for every step whose Handle (or
Press) constraint is over the motion's end — the domain's lower-cased constraint names
included — and a pull or push that loses the bar leaves the hand at the bar, not inside the
drawer it did not move."""

from __future__ import annotations

import numpy as np

from shycobra_cli.binding import make_world
from shycobra_cli.execution import NoiseModel
from shycobra_cli.language.syntax import Atom
from shycobra_cli.planner.skeleton import skeleton_from_plan
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task
from shycobra_cli.worlds.kitchen.fixture_steps import fixture_of
from shycobra_cli.worlds.kitchen.geometry import matrix_from_quaternion

DOMAIN = domain_file("kitchen")


def _step(task, action: str, args: tuple[str, ...]):
    return skeleton_from_plan(task.domain, [(action, args)], 1.0).steps[0]


def test_the_drawer_and_button_steps_are_found_as_parsed():
    # the parser lower-cases constraint names: the check once compared them to "Handle" and
    # "Press", so no handle was ever gripped nor button pressed in physics
    task = load_task(DOMAIN, problem_file("kitchen", "cook"))
    assert fixture_of(_step(task, "open-drawer", ("drawer2",))) == ("Handle", "drawer2")
    assert fixture_of(_step(task, "close-drawer", ("drawer1",))) == ("Handle", "drawer1")
    assert fixture_of(_step(task, "wash", ("pear",)))[0] == "Press"
    assert fixture_of(_step(task, "inspect", ("drawer2", "pear"))) is None


def _close_drawer2(grip_offset, end_offset):
    """close-drawer of the pulled-out drawer2, from the hand at its grip moved by
    ``grip_offset`` (m, world) to the push's end at the closed grip moved by ``end_offset``,
    no noise: the outcome, the world, the executor, the grip and the push's end."""
    task = load_task(DOMAIN, problem_file("kitchen", "retrieve"))
    world = make_world(task)
    executor = world.executor(task, NoiseModel(0.0, 0.0), np.random.default_rng(0))
    executor.station, executor.drawer = "cabinet", "drawer2"
    world.set_open_drawer("drawer2")
    executor.restore()
    (closed, orn), (pulled, _) = world.handle_targets("drawer2")
    rotation = matrix_from_quaternion(orn)[None]
    rng = np.random.default_rng(1)
    grip = (pulled + np.asarray(grip_offset))[None]
    q, err = world.arm.inverse(grip, rotation, "cabinet", rng, restarts=8, clear_of="drawer2")
    end = (closed + np.asarray(end_offset))[None]
    q2, err2 = world.arm.inverse(end, rotation, "cabinet", rng, near=q, restarts=8)
    assert err[0] < 0.002 and err2[0] < 0.002
    executor.q = q[0].copy()
    step = _step(task, "close-drawer", ("drawer2",))
    values = {"?q0": q[0], "?q": q[0], "?q2": q2[0], "?t": np.zeros(14)}
    return executor.execute(step, values), world, executor, q[0], q2[0]


def test_a_push_that_loses_the_bar_leaves_the_hand_at_the_handle_of_the_open_drawer():
    # the push ends 3 cm short of the closed grip: the bar out of the fingers' reach, the
    # hand where the open drawer's front is
    outcome, world, executor, q, q2 = _close_drawer2((0.0, 0.0, 0.0), (-0.03, 0.0, 0.0))
    assert world.arm.penetration(q2[None], "cabinet", "drawer2")[0] > 0.01  # inside the drawer
    assert not outcome.ok and "the drawer did not follow" in outcome.detail
    assert outcome.kept == ("robot-at",) and outcome.ended == (Atom("arm-at", ("?q",)),)
    assert world.open_drawer == "drawer2"  # the drawer as it was
    # the hand let go at the bar: clear of the open drawer, where a replan starts from
    assert np.max(np.abs(executor.q - q)) < 0.05
    assert world.arm.penetration(executor.q[None], "cabinet", "drawer2")[0] < 0.002


def test_a_close_that_misses_the_bar_backs_out_to_where_it_started_not_to_the_push_end():
    # the fingers close 8 cm above the open drawer's bar, clear of it: the push never
    # happens, and the arm backs out to where the step started, where the robot's state has it (it was once
    # given the push's end, inside the drawer, and every replan's close-drawer started in
    # collision; then the grip it never reached, and the next one ran from the stop)
    outcome, world, executor, q, _ = _close_drawer2((0.0, 0.0, 0.08), (0.0, 0.0, 0.0))
    assert not outcome.ok and "missed the handle of drawer2" in outcome.detail
    assert "backed out" in outcome.detail
    assert outcome.kept == () and outcome.ended == ()  # arm-at stays the step's ?q0
    assert world.open_drawer == "drawer2"
    assert np.max(np.abs(executor.q - q)) < 1e-9  # ?q0 = ?q here: it started at the grip
    assert world.arm.penetration(executor.q[None], "cabinet", "drawer2")[0] < 0.002

"""A pick's approach is driven in physics: a hand that lands off the object's axis by more
than the fingers' clearance puts a finger on it, and the pick fails."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.worlds.kitchen.approach import approach_into, approach_start
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.world import KitchenWorld

PEAR = (0.42, -1.72, 0.9, 0.0)  # on the stove's counter
GRASP = np.array([[0.0, 0.065]])


def _pick(off: float):
    """The pick of the pear with the hand's target ``off`` m along the closing axis, from
    the hand backed off 8 cm up its approach axis; the outcome, the world, the target, the
    executor."""
    world = KitchenWorld.create(poses={"pear": PEAR})
    world.at_station("stove")
    position, rotation = world.arm.tcp_targets("pear", np.array([PEAR]), GRASP)
    target = position + off * rotation[:, :, 1]  # the fingers close along the hand's y
    rng = np.random.default_rng(1)
    q, err = world.arm.inverse(target, rotation, "stove", rng, restarts=8)
    into = approach_into(world.arm, "stove", rng, q[0])
    assert err[0] < 0.004 and into is not None
    back, path = into
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, back.copy(), "stove")
    executor.restore(save=True)
    outcome = executor._grasp("pear", path)
    return outcome, world, target[0], executor


def test_the_nominal_pick_holds_and_the_arm_ends_where_physics_drove_it():
    outcome, world, target, executor = _pick(0.0)
    assert outcome.ok and executor.held[0] == "pear"
    # the fingers closed where the drive got the hand: at the target, within 2 mm
    hand, _ = world.robot.tcp_pose(executor.q)
    assert np.linalg.norm(hand - target) < 0.002


@pytest.mark.parametrize("off", [0.015, -0.015])
def test_a_hand_15_mm_off_along_the_closing_axis_lands_a_finger_on_the_pear(off):
    outcome, world, target, executor = _pick(off)
    assert not outcome.ok and outcome.expected and executor.held is None
    assert "grasp missed pear" in outcome.detail
    # the finger landed on the pear's top and stopped the arm above its target (set there
    # kinematically, the hand had the pear shoved out between its fingers, and held it)
    hand, _ = world.robot.tcp_pose(executor.q)
    assert hand[2] - target[2] > 0.02


def test_the_approach_is_the_last_8_cm_of_the_hands_travel():
    hand = np.column_stack([np.zeros(11), np.zeros(11), np.linspace(0.3, 0.0, 11)])  # 3 cm steps
    assert approach_start(hand, 0.08) == 7  # 9 cm from the end; the next state is 6 cm away
    assert approach_start(hand, 0.5) == 0  # a path shorter than the approach: all of it

"""The systematic failures behind the benches' cascades, at their causes: close-drawer's grip
on the far wrist branch (the fingers swept round the bar, which the arm model let the hand
touch anywhere), and a cup knocked over by the lift that counted as picked (every fill after
planned it upright in the hand)."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.execution.belief import ParticleSet
from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.execution.outcome import ContactObservation, PoseObservation
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.worlds.kitchen.approach import approach_into
from shycobra_cli.worlds.kitchen.collisions import collision_free_drawer, shortest_motion
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.geometry import matrix_from_quaternion
from shycobra_cli.worlds.kitchen.object_steps import LIFT, LIFT_SHARE, _centre_height
from shycobra_cli.worlds.kitchen.world import KitchenWorld

# drawer2's pulled-out grip on the two wrist branches close-drawer bound in retrieve
# (bench --seed 77, problem 3): where open-drawer left the arm, and the grip bound after it,
# joint 7 wrapped by 5.5 rad (rounded to 0.01 rad; IK puts them back on the grip)
WHERE_OPEN_LEFT_IT = (-0.2, -1.47, 0.62, -3.14, 2.65, 2.92, -2.82)
FAR_BRANCH = (-0.06, -1.38, 0.21, -3.08, 2.97, 3.0, 2.73)
STILL = np.zeros((1, 14))  # the straight joint-space line


@pytest.fixture(scope="module")
def world():
    w = KitchenWorld.create()
    w.set_open_drawer("drawer2")
    return w


def _grip(world, near, offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    """IK for drawer2's pulled-out grip (moved by ``offset``, m, world) from ``near``."""
    _, (pulled, orn) = world.handle_targets("drawer2")
    rotation = matrix_from_quaternion(orn)[None]
    target = (pulled + np.asarray(offset))[None]
    rng = np.random.default_rng(0)
    q, err = world.arm.inverse(target, rotation, "cabinet", rng, near=np.asarray(near)[None])
    assert err[0] < 0.001
    return q


def test_the_turn_to_the_far_wrist_branch_at_the_bar_is_a_collision(world):
    here, far = _grip(world, WHERE_OPEN_LEFT_IT), _grip(world, FAR_BRANCH)
    assert abs(far[0, 6] - here[0, 6]) > np.pi  # the same grip, the wrist wrapped
    tolerance = REGISTRY.find_constraint("CFreeDrawer", "kitchen").tolerance
    # the straight line between them turns the open fingers round the bar: 13-18 mm deep
    # (the model let the hand touch a bar anywhere and saw 0)
    assert collision_free_drawer(world, "drawer2", here, STILL, far)[0] > 0.01
    # gripping in place is clear, and so is the far grip itself
    assert collision_free_drawer(world, "drawer2", here, STILL, here)[0] <= tolerance
    assert world.arm.penetration(far, "cabinet", "drawer2")[0] <= tolerance


def test_the_motion_cost_sees_the_wrist_turn(world):
    here, far = _grip(world, WHERE_OPEN_LEFT_IT), _grip(world, FAR_BRANCH)
    assert shortest_motion(world, here, STILL, here)[0] == 0.0
    assert shortest_motion(world, here, STILL, far)[0] > 3.0  # 5.5 rad, less a quarter turn
    # a turn within a quarter turn costs nothing: a pick may turn the hand to its grasp
    turned = here.copy()
    turned[0, 6] += 1.0
    assert shortest_motion(world, here, STILL, turned)[0] == 0.0


def test_a_hand_over_the_bar_not_astride_it_meets_it(world):
    # turned as a grip but 4 cm above the bar, the lower finger comes down on its top:
    # the model counts it (it let the hand through any bar); astride it, at the grip and
    # along its approach axis, it does not
    above = _grip(world, WHERE_OPEN_LEFT_IT, (0.0, 0.0, 0.04))
    here = _grip(world, WHERE_OPEN_LEFT_IT)
    back = _grip(world, WHERE_OPEN_LEFT_IT, (-0.05, 0.0, 0.0))  # 5 cm back, astride
    hand_in_bars = world.arm.bar_sweep(
        np.stack([above, here, back]), "cabinet", "drawer2", np.inf, 0.0
    )
    assert hand_in_bars[0] > 0.005
    assert np.all(hand_in_bars[1:] <= 0.0)


def test_a_cup_knocked_onto_its_side_did_not_rise_with_the_hand():
    # the lift's test measured the rise of the object's bottom: a cup knocked over as the
    # hand rose lies with its bottom one radius up, as much as the hand's 30 mm lift asks
    world = KitchenWorld.create()
    cup = world.movable("cup")
    x, y, z, _ = world.object_pose("cup")
    upright = world.object_frame("cup")
    on_its_side = (np.sin(np.pi / 4), 0.0, 0.0, np.cos(np.pi / 4))  # 90° about x
    world.place_object("cup", (x, y + cup.height / 2, z + cup.radius), on_its_side)
    lying = world.object_frame("cup")
    assert lying.position[2] - upright.position[2] >= LIFT_SHARE * LIFT  # the old test: risen
    assert _centre_height(lying, cup) - _centre_height(upright, cup) < 0.0


@pytest.mark.parametrize("off", [0.015, -0.015])
def test_a_pick_the_reflex_stopped_feels_the_object_was_not_between_the_fingers(off):
    # the hand aimed 15 mm off the pear along its closing axis, either way: a finger comes
    # down on it; what it felt rules out the pear between the fingers (where the hand
    # aimed) and beyond the other finger (the mirror of where it is), not where it is.
    # Before, only the look after it informed the next pick: six stopped picks in a row,
    # 3-7 mm off (retrieve, bench --seed 2027 problem 11, the baseline); with both flanks
    # kept, four in a row 10-16 mm off at δp 8 mm ×3 (retrieve, bench --seed 4242 problem 8)
    pear, grasp = np.array([0.42, -1.72, 0.9, 0.0]), np.array([[0.0, 0.065]])
    world = KitchenWorld.create(poses={"pear": tuple(pear)})
    world.at_station("stove")
    position, rotation = world.arm.tcp_targets("pear", pear[None], grasp)
    target = position + off * rotation[:, :, 1]
    rng = np.random.default_rng(1)
    q, err = world.arm.inverse(target, rotation, "stove", rng, restarts=8)
    assert err[0] < 0.004
    back, path = approach_into(world.arm, "stove", rng, q[0])
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.001), rng, back.copy(), "stove")
    executor.restore(save=True)
    outcome = executor._grasp("pear", path, (q[0], grasp[0]))
    assert not outcome.ok and "a finger on it" in outcome.detail
    felt = [o for o in outcome.observations if isinstance(o, ContactObservation)]
    assert len(felt) == 1 and isinstance(outcome.observations[-1], PoseObservation)
    between = pear + np.r_[off * rotation[0, :, 1], 0.0]  # where the hand aimed
    mirror = pear + np.r_[off * rotation[0, :, 1] * 2, 0.0]  # as far off, the other side
    likelihood = felt[0].likelihood(np.stack([pear, between, mirror]))
    # soft by the hand's spread under 1 mrad of joint noise (~2 mm, bounded from above):
    # a pad's 4 mm clearance two spreads away
    assert likelihood[0] > 0.99 and likelihood[1] < 0.05 and likelihood[2] < 0.05
    # the belief keeps where it could be, and drops where it could not
    belief = ParticleSet(np.stack([pear, between, mirror]), np.full(3, 1 / 3))
    belief.weigh(likelihood)
    assert belief.weights[0] > 0.95


def test_a_placement_that_missed_and_ran_into_the_counter_backs_out():
    # ?q puts the held pear 30 mm into the stove's counter: the placement misses ApproachH
    # (the descent is not clear), and followed as commanded it runs the pear in. It
    # backs out to where the step started; left there, every later motion started in
    # collision (eight hits in a row: serve-meal, --seed 2027 --joint-noise 0.010, problem 8)
    from shycobra_cli.planner.skeleton import skeleton_from_plan
    from shycobra_cli.resources import domain_file
    from shycobra_cli.task import load_domain

    pear, grasp = np.array([0.42, -1.72, 0.9, 0.0]), np.array([0.3, 0.065])
    step = skeleton_from_plan(
        load_domain(domain_file("kitchen")), [("place", ("pear", "stove-top", "stove"))], 1.0
    ).steps[0]
    world = KitchenWorld.create(poses={"pear": tuple(pear + [0.0, 0.0, 0.2, 0.0])})
    world.at_station("stove")
    rng = np.random.default_rng(0)
    low = pear - [0.0, 0.0, 0.03, 0.0]
    position, rotation = world.arm.tcp_targets("pear", low[None], grasp[None])
    q, err = world.arm.inverse(position, rotation, "stove", rng, restarts=8)
    up = world.arm.tcp_targets("pear", (pear + [0.0, 0.0, 0.1, 0.0])[None], grasp[None])
    q0, err0 = world.arm.inverse(*up, "stove", rng, near=q, restarts=8)
    assert err[0] < 0.002 and err0[0] < 0.002
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, q0[0].copy(), "stove")
    executor.held = ("pear", world.grasp_frame("pear", grasp).inverse())
    executor.restore(save=True)
    values = {"?q0": q0[0], "?t": np.zeros(14), "?q": q[0], "?g": grasp, "?p": pear}
    outcome = executor.execute(step, values)
    assert not outcome.ok and "backed out" in outcome.detail, outcome.detail
    assert outcome.kept == ()  # the state keeps its arm at ?q0, where it is
    assert np.allclose(executor.q, q0[0])
    assert world.body_penetration("pear") < 0.002


def test_picks_that_keep_stopping_on_an_object_the_belief_misplaces_re_seed_it_from_the_look():
    # the pear stands 15 mm from where the belief has it, believed within 1.5 mm (put down
    # from a hand that held it off its grasp): every pick aims at the belief and a finger
    # comes down on the pear. Each stop, weighed alone, only narrowed the belief round the
    # wrong place, and each look (8 mm, 24 along the ray) moved it a few per cent: nine
    # stopped picks in a row (cook, δp 8 mm ×3, bench --seed 6363 problem 4). Everything
    # felt since the belief was seeded, all but impossible under it, re-seeds it from the
    # next look, weighed by what was felt.
    from shycobra_cli.execution.belief import CONTRADICTED, Belief
    from shycobra_cli.execution.observing import observe
    from shycobra_cli.execution.outcome import StepOutcome
    from shycobra_cli.execution.state import BelievedState
    from shycobra_cli.language.formulas import Atom

    off = 0.015
    pear, grasp = np.array([0.42, -1.72, 0.9, 0.0]), np.array([[0.0, 0.065]])
    world = KitchenWorld.create(poses={"pear": tuple(pear)})
    world.at_station("stove")
    position, rotation = world.arm.tcp_targets("pear", pear[None], grasp)
    believed = pear + np.r_[off * rotation[0, :, 1], 0.0]  # where the belief puts it
    target = position + off * rotation[:, :, 1]
    rng = np.random.default_rng(1)
    q, err = world.arm.inverse(target, rotation, "stove", rng, restarts=8)
    assert err[0] < 0.004
    back, path = approach_into(world.arm, "stove", rng, q[0])
    noise = NoiseModel(0.008, 0.001, 3.0)
    executor = KitchenExecutor(world, noise, rng, back.copy(), "stove")
    executor.restore(save=True)
    outcome = executor._grasp("pear", path, (q[0], grasp[0]))
    assert not outcome.ok and "a finger on it" in outcome.detail
    felt = next(o for o in outcome.observations if isinstance(o, ContactObservation))
    look = next(o for o in outcome.observations if isinstance(o, PoseObservation))
    values = believed + np.c_[rng.normal(0.0, 0.0015, (100, 3)), np.zeros(100)]
    belief = Belief([], {"p": ParticleSet(values, np.full(100, 0.01))})
    state = BelievedState({Atom("at", ("pear", "p"))}, {"pear": ("movable",), "p": ("pose",)})
    errors, reseeded = [], False
    for _ in range(6):  # the same pick stopped again, and the look after it
        particles = belief.continuous["p"]
        reseeded |= (
            particles.felt * (particles.weights @ felt.likelihood(particles.values)) < CONTRADICTED
        )
        seen = pear + np.r_[rng.multivariate_normal(np.zeros(3), look.covariance), 0.0]
        again = StepOutcome(
            False, "stopped", observations=[felt, PoseObservation("pear", seen, look.covariance)]
        )
        observe(again, state, belief, noise, world, rng, {})
        particles = belief.continuous["p"]
        spread = particles.position_covariance()
        d = (pear - particles.mean)[:2]
        errors.append(float(d @ np.linalg.solve(spread[:2, :2], d)))
    assert reseeded  # within six stops
    # the belief ends where the pear could be: within its 99.9 % region (chi-square, 2 dof),
    # where before it stayed ~10 of its own standard deviations off
    assert errors[-1] < 13.8, errors

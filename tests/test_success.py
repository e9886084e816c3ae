"""A factor's declared success probability (``constraint(success=…)``) as its robust weight:
the engine passes it the noise's and the belief's spread and ranks by its log; the kitchen's
Grip declares the Gaussian mass of its capture region, checked here against Monte Carlo of
the Grip constraint itself and against picks in physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_inference import LineWorld

from shycobra_cli.language.syntax import Gaussian
from shycobra_cli.network import ConstraintNetwork, Factor, Variable
from shycobra_cli.plugins import Registry, Spread
from shycobra_cli.worlds.gaussian_mass import box_mass, interval_mass, normal_cdf

NOISE, BELIEF = 0.03, 0.04  # x's execution noise, b's belief std


def _engine(weights: str, seen: list):
    """|x - b| <= 0.1 for a noisy x and a believed b, declaring its success probability."""
    from shycobra_cli.inference.pmpnbp import PMPNBPConfig, _Inference

    reg = Registry(loaded=True)

    def near_success(world, x, b, *, spread: Spread):
        seen.append(spread)
        std = np.sqrt(spread.of(0, 1)[0, 0] + spread.of(1, 1)[0, 0])
        return interval_mass(x[:, 0] - b[:, 0], np.full(len(x), std), -0.1, 0.1)

    @reg.constraint(
        "Near", world="band", args=("x", "b"), scale=0.01, tolerance=0.02, success=near_success
    )
    def near(world, x, b):
        return np.maximum(0.0, np.abs(x[:, 0] - b[:, 0]) - 0.1)

    net = ConstraintNetwork(
        [
            Variable("x", "x", 1, "free"),
            Variable("b", "b", 1, "initial b", belief=Gaussian("b", (0.0,), (BELIEF,))),
        ],
        [Factor("Near", (0, 1), 1)],
    )
    config = PMPNBPConfig(noise_subsamples=16, subsample_weights=weights)
    rng = np.random.default_rng(0)
    return _Inference(net, reg, LineWorld({}), "band", rng, config, {"x": np.array([NOISE])})


def test_the_normal_cdf_agrees_with_erf():
    z = np.linspace(-7, 7, 561)
    exact = np.array([0.5 * (1 + math.erf(v / math.sqrt(2))) for v in z])
    assert np.abs(normal_cdf(z) - exact).max() < 2e-7


def test_a_box_mass_is_its_axes_product_and_matches_sampling_for_independent_axes():
    rng = np.random.default_rng(5)
    mean = np.array([[0.01, -0.02, 0.0]])
    cov = np.diag([0.02, 0.01, 0.03]) ** 2
    draws = rng.multivariate_normal(mean[0], cov, 200_000)
    low, high = np.array([-0.02, -0.03, -0.01]), np.array([0.03, 0.0, 0.05])
    inside = np.all((draws >= low) & (draws <= high), axis=1).mean()
    assert box_mass(mean, cov[None], low, high)[0] == pytest.approx(inside, abs=0.005)


def test_a_declared_success_is_the_weight_of_the_rows_that_hold_and_gets_both_spreads():
    seen: list = []
    engine = _engine("success", seen)
    mode = engine.believed[1][0]
    rows = np.array([[0.0], [0.08], [0.11], [0.2]])  # the last beyond the 2 cm tolerance
    w = engine._robust(0, {0: rows, 1: mode}, None, len(rows))
    # the spread passed is the execution noise's (x) and the belief's (b), each its own
    spread = seen[-1]
    assert spread.of(0, 1)[0, 0] == pytest.approx(NOISE**2)
    assert spread.of(1, 1)[0, 0] == pytest.approx(BELIEF**2)
    p = interval_mass(rows[:3, 0], np.full(3, math.hypot(NOISE, BELIEF)), -0.1, 0.1)
    np.testing.assert_allclose(w[:3], np.log(p), rtol=1e-9)
    # the centred row is the most likely to hold; the one beyond tolerance ranks below all
    assert w[0] > w[1] > w[2] > w[3] and w[3] < w[2] - 50


def test_the_sampled_weights_ignore_a_declared_success():
    seen: list = []
    engine = _engine("per-source", seen)
    mode = engine.believed[1][0]
    engine._robust(0, {0: np.array([[0.0], [0.08]]), 1: mode}, None, 2)
    assert seen == []


# ---------------------------------------------------------------- the kitchen's Grip

PEAR = np.array([0.42, -1.72, 0.9, 0.0])  # on the stove's counter, its height known
CENTRED = (0.0, 0.065)  # yaw, height: the middle of the pear's band (0.05, 0.08)


def _kitchen():
    from shycobra_cli.plugins import REGISTRY
    from shycobra_cli.worlds.kitchen.world import KitchenWorld

    world = KitchenWorld.create(poses={"pear": tuple(PEAR)})
    world.at_station("stove")
    return world, REGISTRY.find_constraint("Grip", "kitchen")


def _postures(world, grasps, rng, off=0.0):
    """IK postures (N, 7) for grasps (N, 2) of the pear, the hand ``off`` m along its
    closing axis, each one whose approach is clear (as every plan's pick's is)."""
    from shycobra_cli.plugins import REGISTRY

    approach = REGISTRY.find_constraint("Approach", "kitchen")
    g = np.asarray(grasps, float)
    position, rotation = world.arm.tcp_targets("pear", np.tile(PEAR, (len(g), 1)), g)
    target = position + off * rotation[:, :, 1]
    q = np.zeros((len(g), 7))
    for k in range(len(g)):
        for _ in range(20):
            qk, err = world.arm.inverse(target[k : k + 1], rotation[k : k + 1], "stove", rng)
            if err[0] < 0.002 and approach.function(world, "stove", qk)[0] <= approach.tolerance:
                q[k] = qk[0]
                break
        else:
            raise AssertionError(f"no posture with a clear approach for the grasp {g[k]}")
    return q, g


def _spread(joint: float, pose: float) -> Spread:
    return Spread({2: joint**2 * np.eye(7), 3: np.diag([pose**2, pose**2, 0.0, 0.0])})


@pytest.mark.parametrize("joint,pose", [(0.001, 0.003), (0.010, 0.001), (0.003, 0.0)])
def test_grips_success_is_the_chance_grip_holds_under_that_noise(joint, pose):
    """To first order, the probability equals the share of Monte Carlo draws of the same
    noise under which the Grip constraint holds, over grasps of every yaw, at the band's
    middle and near its edge, on the axis and 2 mm off it."""
    world, grip = _kitchen()
    rng = np.random.default_rng(11)
    grasps = [(yaw, h) for yaw in np.linspace(0, np.pi, 5) for h in (0.052, 0.065)]
    rows = [_postures(world, grasps, rng, off) for off in (0.0, 0.002)]
    q = np.concatenate([r[0] for r in rows])
    g = np.concatenate([r[1] for r in rows])
    n, draws = len(q), 2000
    p = np.tile(PEAR, (n, 1))
    predicted = grip.success(world, "stove", "pear", q, p, g, spread=_spread(joint, pose))
    qs = (q[:, None] + joint * rng.standard_normal((n, draws, 7))).reshape(-1, 7)
    ps = np.repeat(p, draws, axis=0)
    ps[:, :2] += pose * rng.standard_normal((n * draws, 2))
    v = grip.function(world, "stove", "pear", qs, ps, np.repeat(g, draws, axis=0))
    sampled = (v.reshape(n, draws) <= grip.tolerance).mean(axis=1)
    assert predicted.min() < 0.9 and predicted.max() - predicted.min() > 0.1  # not trivial
    np.testing.assert_allclose(predicted, sampled, atol=0.06)


def _physics_picks(world, q, g, joint: float, pose: float, n: int, rng) -> int:
    """Picks of the pear in physics from posture q with grasp g, each with fresh joint noise
    and the pear's true position off the believed one by the belief's error: how many held."""
    from shycobra_cli.execution.noise import NoiseModel
    from shycobra_cli.worlds.kitchen.approach import approach_into
    from shycobra_cli.worlds.kitchen.execution import KitchenExecutor

    # as the executor: the Approach check's pre-grasp, the whole motion off by its noise
    planned = approach_into(world.arm, "stove", np.random.default_rng(0), q, shared_restarts=True)
    assert planned is not None
    held = 0
    for _ in range(n):
        true = PEAR.copy()
        true[:2] += pose * rng.standard_normal(2)
        world.place_object("pear", true[:3])
        off = joint * rng.standard_normal(7)
        back, path = planned[0] + off, planned[1] + off
        executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, back.copy(), "stove")
        executor.restore(save=True)
        held += bool(executor._grasp("pear", path).ok)
    return held


def test_grips_success_predicts_how_often_200_picks_of_one_binding_hold_in_physics():
    """Physics is the oracle: 200 picks in PyBullet of one binding at the band's middle, each
    with fresh joint noise (δc 3 mrad) and the pear off its believed position (δp 2 mm), hold
    as often as predicted, within three binomial standard errors."""
    world, grip = _kitchen()
    rng = np.random.default_rng(23)
    n = 200
    q, g = _postures(world, [CENTRED], rng)
    spread = _spread(0.003, 0.002)
    predicted = float(grip.success(world, "stove", "pear", q, PEAR[None], g, spread=spread)[0])
    assert 0.5 < predicted < 0.95  # a binding the noise decides, not a sure one
    rate = _physics_picks(world, q[0], g, 0.003, 0.002, n, rng) / n
    assert abs(rate - predicted) <= 3 * np.sqrt(predicted * (1 - predicted) / n), (predicted, rate)


def test_grips_success_tells_noise_levels_apart_and_is_conservative_at_the_bands_edge():
    """At δc 10 mrad the same grasp's predicted probability falls, and physics with it
    (40 picks, within three binomial standard errors and 5 points); near the band's lower
    edge it is conservative (the scene's band is narrower than the fingers' measured reach,
    benchmarks/capture.py)."""
    world, grip = _kitchen()
    rng = np.random.default_rng(29)
    n = 40
    for grasp, joint, pose, centred in [
        (CENTRED, 0.010, 0.0, True),
        ((1.0, 0.05), 0.003, 0.002, False),
    ]:
        q, g = _postures(world, [grasp], rng)
        predicted = float(
            grip.success(world, "stove", "pear", q, PEAR[None], g, spread=_spread(joint, pose))[0]
        )
        rate = _physics_picks(world, q[0], g, joint, pose, n, rng) / n
        slack = 3 * np.sqrt(predicted * (1 - predicted) / n) + 0.05
        if centred:
            assert predicted < 0.7 and abs(rate - predicted) <= slack, (grasp, predicted, rate)
        else:
            assert rate >= predicted - slack, (grasp, joint, predicted, rate)


def _fixed_postures(world, target, station: str, offsets, rng):
    """IK postures (N, 7) for the hand at the fixed (position, quaternion) target moved by
    ``offsets`` (N, 3) in its own frame."""
    from shycobra_cli.worlds.kitchen.geometry import matrix_from_quaternion

    position, quaternion = target
    rotation = matrix_from_quaternion(quaternion)
    points = np.asarray(position) + np.asarray(offsets) @ rotation.T
    q, err = world.arm.inverse(
        points, np.repeat(rotation[None], len(points), 0), station, rng, restarts=8
    )
    assert np.all(err < 0.002)
    return q


@pytest.mark.parametrize("joint", [0.003, 0.010])
def test_handle_and_press_success_is_the_chance_they_hold_under_the_joint_noise(joint):
    """Handle's (both grips of the bar, closed and pulled out) and Press's success against
    Monte Carlo of their constraints, the hand sent to the target and off it."""
    from shycobra_cli.plugins import REGISTRY

    world, _ = _kitchen()
    rng = np.random.default_rng(31)
    offsets = np.array([[0.0, 0.0, 0.0], [0.0, 0.005, 0.0], [0.02, -0.004, 0.005]])
    spread = Spread({1: joint**2 * np.eye(7), 2: joint**2 * np.eye(7)})
    draws = 1500
    closed, opened = world.handle_targets("drawer2")
    qc = _fixed_postures(world, closed, "cabinet", offsets, rng)
    qo = _fixed_postures(world, opened, "cabinet", offsets, rng)
    world.at_station("stove")
    qp = _fixed_postures(world, world.button_target("cook"), "stove", offsets, rng)
    handle = REGISTRY.find_constraint("Handle", "kitchen")
    press = REGISTRY.find_constraint("Press", "kitchen")
    n = len(offsets)

    def noisy(q):
        return (q[:, None] + joint * rng.standard_normal((n, draws, 7))).reshape(-1, 7)

    cases = [
        (
            handle.success(world, "drawer2", qc, qo, spread=spread),
            handle.function(world, "drawer2", noisy(qc), noisy(qo)) <= handle.tolerance,
        ),
        (
            press.success(world, "stove", "cook", qp, spread=spread),
            press.function(world, "stove", "cook", noisy(qp)) <= press.tolerance,
        ),
    ]
    if joint == 0.010:  # not trivially 1: the bar's 10 mm across its thickness decides
        assert cases[0][0].min() < 0.9
    for predicted, held in cases:
        np.testing.assert_allclose(predicted, held.reshape(n, draws).mean(axis=1), atol=0.06)

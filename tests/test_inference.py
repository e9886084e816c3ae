"""PMPNBP on networks with known answers, vectorized calls, noise-robust weighting."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from shycobra_cli.errors import InputError
from shycobra_cli.inference import PMPNBPConfig, infer
from shycobra_cli.language.syntax import Gaussian
from shycobra_cli.network import ConstraintNetwork, Factor, Variable
from shycobra_cli.plugins import Clearance, Registry
from shycobra_cli.worlds.contract import WorldBase


class LineWorld(WorldBase):
    """Offsets for the Diff constraint, named by symbols; values live in [-5, 5]."""

    def __init__(self, offsets: dict[str, float]):
        self.offsets = offsets

    def bounds(self, type_name):
        return np.array([-5.0]), np.array([5.0])


def line_registry(calls: list | None = None, tolerance: float = 0.0) -> Registry:
    reg = Registry(loaded=True)

    @reg.constraint("Diff", world="line", args=("x", "x", "offset"), scale=0.2, tolerance=tolerance)
    def diff(world, a, b, c):
        """b - a equals the offset c."""
        if calls is not None:
            calls.append((a.shape, b.shape))
        return np.abs(b[:, 0] - a[:, 0] - world.offsets[c])

    @reg.generator("x", world="line")
    def anywhere(world, rng, n, ctx):
        return rng.uniform(-5, 5, size=(n, 1))

    @reg.generator("x", world="line", via="Diff")
    def across(world, rng, n, ctx):
        """The value that satisfies Diff given the other end (as IK does for Kin)."""
        a, b, c = ctx.args
        return b - world.offsets[c] if ctx.target == 0 else a + world.offsets[c]

    return reg


def _chain(n: int, offsets: list[float], loop: float | None, prior_std: float):
    """x0 has a Gaussian prior at 0; x_{k+1} - x_k = offsets[k]; optionally x_{n-1} - x_0 = loop."""
    variables = [Variable("x0", "x", 1, "prior", Gaussian("x0", (0.0,), (prior_std,)))]
    variables += [Variable(f"x{k}", "x", 1, "free", step=k) for k in range(1, n)]
    factors = [Factor("Diff", (k, k + 1, f"c{k}"), k) for k in range(n - 1)]
    offs = {f"c{k}": o for k, o in enumerate(offsets)}
    if loop is not None:
        factors.append(Factor("Diff", (0, n - 1, "loop"), n))
        offs["loop"] = loop
    return ConstraintNetwork(variables, factors), LineWorld(offs)


def _exact_map(n, offsets, loop, prior_std, scale=0.2):
    """Least squares: rows (x_b - x_a - c)/scale and (x0 - 0)/prior_std."""
    rows, rhs = [], []
    for k, o in enumerate(offsets):
        r = np.zeros(n)
        r[k], r[k + 1] = -1 / scale, 1 / scale
        rows.append(r)
        rhs.append(o / scale)
    if loop is not None:
        r = np.zeros(n)
        r[0], r[n - 1] = -1 / scale, 1 / scale
        rows.append(r)
        rhs.append(loop / scale)
    r = np.zeros(n)
    r[0] = 1 / prior_std
    rows.append(r)
    rhs.append(0.0)
    return np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]


@pytest.mark.parametrize("loop", [None, 2.6], ids=["chain", "loop"])
def test_map_of_gaussian_network_matches_linear_solve(loop):
    n, offsets = 5, [0.5, 1.0, -0.3, 1.2]
    net, world = _chain(n, offsets, loop, prior_std=0.1)
    exact = _exact_map(n, offsets, loop, 0.1)
    errors = []
    for seed in range(5):
        res = infer(
            net,
            line_registry(),
            world,
            "line",
            np.random.default_rng(seed),
            # estimation: the priors are inferred with the rest, not held at their means
            PMPNBPConfig(samples=100, iterations=15, robust_beliefs=False),
        )
        got = np.array([res.assignment[f"x{k}"][0] for k in range(n)])
        errors.append(np.max(np.abs(got - exact)))
    # tolerance: a tenth of the factors' scale (0.2)
    assert np.median(errors) < 0.02, errors
    assert max(errors) < 0.05, errors


def test_loop_with_inconsistent_offsets_spreads_the_error():
    # offsets sum to 2.4 around the chain but the loop factor says 2.6: no assignment satisfies
    # all, the MAP splits the 0.2 disagreement over the five Diff factors
    n, offsets = 5, [0.5, 1.0, -0.3, 1.2]
    net, world = _chain(n, offsets, 2.6, prior_std=0.1)
    res = infer(
        net,
        line_registry(),
        world,
        "line",
        np.random.default_rng(1),
        PMPNBPConfig(iterations=15, robust_beliefs=False),
    )
    residuals = [f.violation for f in res.factors]
    assert all(0.01 < r < 0.08 for r in residuals), residuals


def test_constraint_function_called_once_per_message_not_per_sample():
    counts = {}
    for m in (20, 200):
        calls: list = []
        net, world = _chain(4, [1.0, 1.0, 1.0], None, prior_std=0.1)
        infer(
            net,
            line_registry(calls),
            world,
            "line",
            np.random.default_rng(0),
            PMPNBPConfig(samples=m, iterations=5, patience=99, decode_sweeps=1),
        )
        counts[m] = len(calls)
        # messages carry the whole (M, d) sample array in one call
        assert max(rows for (rows, _), _b in calls) >= m
    # per-sample calls would scale with M
    assert counts[20] == counts[200]


def test_no_nan_when_every_weight_underflows():
    # offsets far outside [-5, 5]: every sample has a log weight far below float range
    net, world = _chain(3, [40.0, 40.0], None, prior_std=0.1)
    res = infer(net, line_registry(), world, "line", np.random.default_rng(0))
    values = np.concatenate(list(res.assignment.values()))
    assert np.all(np.isfinite(values))
    assert all(np.isfinite(f.log_weight) for f in res.factors)
    assert not res.solved


def _band_network():
    reg = Registry(loaded=True)

    @reg.constraint("Band", world="band", args=("x",), scale=0.01, tolerance=0.0)
    def band(world, x):
        """|x| <= 0.1."""
        return np.maximum(0.0, np.abs(x[:, 0]) - 0.1)

    var = Variable("x", "x", 1, "prior", Gaussian("x", (0.095,), (0.2,)))
    return ConstraintNetwork([var], [Factor("Band", (0,), 1)]), reg


def test_execution_noise_moves_the_map_away_from_the_edge():
    net, reg = _band_network()
    world = LineWorld({})
    # x is a choice with a preference (its prior), not a believed value: robust_beliefs off
    config = PMPNBPConfig(robust_beliefs=False)
    plain = [
        infer(net, reg, world, "band", np.random.default_rng(s), config).assignment["x"][0]
        for s in range(5)
    ]
    robust = [
        infer(
            net,
            reg,
            world,
            "band",
            np.random.default_rng(s),
            config,
            noise={"x": np.array([0.08])},
        ).assignment["x"][0]
        for s in range(5)
    ]
    # without noise the prior mean 0.095 is inside the band and is the MAP; with noise of
    # 0.08 a value that close to the edge lands outside half the time, so the MAP moves inwards
    # (the robust optimum of this prior and band is near 0.03)
    assert np.median(plain) > 0.09
    assert np.median(robust) < 0.06


def test_same_seed_same_assignment_and_different_seed_differs():
    net, world = _chain(4, [0.5, 1.0, -0.3], None, prior_std=0.1)
    # with a tolerance, the bindings that hold are weighed by the draws of x0's belief (an
    # exact constraint admits one binding, the same whatever the seed)
    reg = line_registry(tolerance=0.05)
    a = infer(net, reg, world, "line", np.random.default_rng(7))
    b = infer(net, reg, world, "line", np.random.default_rng(7))
    c = infer(net, reg, world, "line", np.random.default_rng(8))
    assert all(np.array_equal(a.assignment[k], b.assignment[k]) for k in a.assignment)
    assert any(not np.array_equal(a.assignment[k], c.assignment[k]) for k in a.assignment)


def test_windows_commit_every_step_once_and_reach_the_end():
    from shycobra_cli.inference.windowed import windows

    ws = windows(23, 8, 4)
    assert ws[0].start == 0 and ws[-1].stop == 23 and ws[-1].commit == 23
    committed = []
    start = 0
    for w in ws:
        assert w.stop - w.start <= 8
        committed.extend(range(start, w.commit))
        start = w.commit
    assert committed == list(range(23))
    assert windows(5, 8, 4) == [windows(5, 8, 4)[0]] and windows(5, 8, 4)[0].stop == 5


def test_long_chain_bound_window_by_window_matches_the_exact_map():
    n = 12
    offsets = [0.3, -0.2, 0.4, 0.1, -0.3, 0.2, 0.25, -0.15, 0.3, -0.1, 0.2]
    net, world = _chain(n, offsets, None, prior_std=0.1)
    exact = _exact_map(n, offsets, None, 0.1)
    res = infer(
        net,
        line_registry(tolerance=0.01),
        world,
        "line",
        np.random.default_rng(0),
        PMPNBPConfig(iterations=10, window=4, window_commit=2),
    )
    got = np.array([res.assignment[f"x{k}"][0] for k in range(n)])
    assert len(res.factors) == len(net.factors)  # reported on the whole network
    assert res.solved and np.max(np.abs(got - exact)) < 0.05, got - exact


def test_window_commit_larger_than_window_is_refused():
    net, world = _chain(3, [0.1, 0.2], None, prior_std=0.1)
    with pytest.raises(InputError, match="window_commit"):
        infer(
            net,
            line_registry(),
            world,
            "line",
            np.random.default_rng(0),
            PMPNBPConfig(window=2, window_commit=3),
        )


def test_ss_replan_commits_a_satisfying_sample_from_the_most_likely_value():
    from shycobra_cli.baseline import bind

    n, offsets = 6, [0.5, 1.0, -0.3, 1.2, 0.4]
    net, world = _chain(n, offsets, None, prior_std=0.1)
    res = bind(net, line_registry(tolerance=1e-9), world, "line", np.random.default_rng(0))
    assert res.assignment["x0"][0] == 0.0  # the Gaussian's mean, not a sample of it
    assert res.solved
    got = np.array([res.assignment[f"x{k}"][0] for k in range(n)])
    assert np.allclose(np.diff(got), offsets)


def test_noise_sub_samples_come_in_antithetic_pairs():
    # fixed for the run, independent draws let the inference fit the binding to them (a
    # pick's hand 1-2 mm off where its 15 draws landed inside); paired, no shift favours a side
    from shycobra_cli.inference.robust import mirrored

    draws = np.random.default_rng(0).standard_normal((16, 3))
    m = mirrored(draws)
    np.testing.assert_array_equal(m[0], draws[0])
    np.testing.assert_array_equal(m[1:15:2], draws[1:15:2])
    np.testing.assert_array_equal(m[2:16:2], -draws[1:15:2])
    assert np.allclose(m[1:15].sum(axis=0), 0.0)  # every odd-length prefix from 1 is paired
    assert np.allclose(m[1:7].sum(axis=0), 0.0)


def _engine(
    expensive: bool,
    calls: list,
    expensive_subsamples: int = 8,
    weights: str = "mean",
    clearance: bool = False,
    tolerance: float = 0.02,
    world=None,
):
    from shycobra_cli.inference.pmpnbp import _Inference

    reg = Registry(loaded=True)
    signed = Clearance(  # |x| - 0.1, moved by at most |Δx|
        lambda world, x, floor: np.maximum(np.abs(x[:, 0]) - 0.1, -floor),
        lambda world, x: {0: np.ones((len(x), 1))},
    )

    @reg.constraint(
        "Band",
        world="band",
        args=("x",),
        scale=0.01,
        tolerance=tolerance,
        expensive=expensive,
        clearance=signed if clearance else None,
    )
    def band(world, x):
        """|x| <= 0.1 (a 2 cm tolerance beyond)."""
        calls.append(x[:, 0].copy())
        return np.maximum(0.0, np.abs(x[:, 0]) - 0.1)

    net = ConstraintNetwork([Variable("x", "x", 1, "free")], [Factor("Band", (0,), 1)])
    config = PMPNBPConfig(
        noise_subsamples=16, expensive_subsamples=expensive_subsamples, subsample_weights=weights
    )
    rng = np.random.default_rng(0)
    world = LineWorld({}) if world is None else world
    return _Inference(net, reg, world, "band", rng, config, {"x": np.array([0.05])})


ROWS = np.array([[0.0], [0.09], [0.115], [0.13], [0.3]])  # the last two beyond tolerance


def test_sub_samples_weigh_only_the_rows_that_hold_as_planned():
    calls: list = []
    w = _engine(True, calls)._robust(0, {0: ROWS}, None, len(ROWS))
    # an expensive factor is asked for the values themselves first, then for the other 7
    # sub-samples of the three rows that hold as planned, never for those of the others
    assert [len(c) for c in calls] == [5, 3 * 7]
    np.testing.assert_array_equal(calls[0], ROWS[:, 0])
    assert np.abs(calls[1] - 0.13).min() > 1e-3 and np.abs(calls[1] - 0.3).min() > 0.05
    # rows that hold rank by robustness; rows that fail rank below them, by how far they fail
    assert w[0] > w[1] > w[2] > w[3] > w[4]
    # a cheap factor is evaluated on every sub-sample at once, and weighs the same
    cheap_calls: list = []
    cheap = _engine(False, cheap_calls)._robust(0, {0: ROWS}, None, len(ROWS))
    assert [len(c) for c in cheap_calls] == [5 * 16]
    all_of_them = _engine(True, [], expensive_subsamples=16)._robust(0, {0: ROWS}, None, 5)
    np.testing.assert_allclose(all_of_them, cheap, rtol=0, atol=1e-12)


def test_sub_samples_a_declared_clearance_says_hold_are_not_evaluated_and_weigh_alike():
    calls: list = []
    engine = _engine(True, calls, clearance=True)
    w = engine._robust(0, {0: ROWS}, None, len(ROWS))
    np.testing.assert_array_equal(w, _engine(True, [])._robust(0, {0: ROWS}, None, len(ROWS)))
    # only the sub-samples whose move (0.05 × draw) may close their row's clearance
    # (0.1 - |x|) are evaluated, of the rows that hold as planned (the first three)
    moves = 0.05 * engine.eps[0][1:8, 0]
    expected = [x + m for x in ROWS[:3, 0] for m in moves if abs(m) > 0.1 - abs(x)]
    assert len(calls) == 1 and 0 < len(expected) < 3 * 7
    np.testing.assert_allclose(np.sort(calls[0]), np.sort(expected), rtol=0, atol=1e-12)


def test_a_soft_factor_weighs_the_binding_as_planned_not_its_noisy_copies():
    calls: list = []
    w = _engine(False, calls, tolerance=np.inf)._robust(0, {0: ROWS}, None, len(ROWS))
    assert [len(c) for c in calls] == [len(ROWS)]  # not 16 copies of each row
    np.testing.assert_allclose(w, -0.5 * (np.maximum(0.0, np.abs(ROWS[:, 0]) - 0.1) / 0.01) ** 2)


class _RefinedWorld(LineWorld):
    """A world with refine(): whether it checked finely at each constraint call."""

    def __init__(self):
        super().__init__({})
        self.fine = False
        self.seen: list[bool] = []

    def refine(self, fine: bool) -> bool:
        before, self.fine = self.fine, fine
        return before


def test_decoding_checks_the_binding_finely_and_its_noisy_copies_coarsely():
    world = _RefinedWorld()
    calls: list = []
    engine = _engine(True, calls, world=world)
    original = engine.specs[0].function

    def recording(w, x):
        world.seen.append(world.fine)
        return original(w, x)

    engine.specs[0] = dataclasses.replace(engine.specs[0], function=recording)
    world.refine(True)  # as ``refined`` does around decoding
    engine._robust(0, {0: ROWS}, None, len(ROWS))
    assert world.seen == [True, False] and world.fine  # the binding, then its copies
    assert [len(c) for c in calls] == [5, 3 * 7]


def test_decoding_evaluates_an_expensive_factor_once_a_row_and_weighs_alike():
    calls: list = []
    engine = _engine(True, calls)
    plain = engine._robust(0, {0: ROWS}, None, len(ROWS))
    engine.memo = {}  # as while decoding
    first = engine._robust(0, {0: ROWS[[0, 3]]}, None, 2)
    calls.clear()
    again = engine._robust(0, {0: ROWS}, None, len(ROWS))
    # only the three rows not seen yet are evaluated, and every weight is what it was
    assert sorted(calls[0]) == sorted(ROWS[[1, 2, 4], 0])
    np.testing.assert_array_equal(again, plain)
    np.testing.assert_array_equal(first, plain[[0, 3]])


def test_the_mixture_is_the_mean_weight_over_the_noise_not_the_density_weighted_one():
    from shycobra_cli.inference.weights import logsumexp

    edge = np.array([[0.1]])  # on the band's edge: about half its sub-samples fall outside
    mean = _engine(False, [])
    subs = 0.1 + 0.05 * mean.eps[0][:, 0]
    each = mean.specs[0].log_weight(np.maximum(0.0, np.abs(subs) - 0.1))
    # the draws follow the noise: their plain mean estimates the expected weight
    got = mean._robust(0, {0: edge}, None, 1)[0]
    assert got == pytest.approx(float(logsumexp(each) - np.log(16)), abs=1e-9)
    # weighted by their density as well (the paper's p̂, literally), the value as planned
    # (ε = 0, the density's peak) weighs most, and the edge looks better than it is (with a
    # 7-joint configuration sub-sample 0 took 50-85 % of the mixture: docs/noise.md)
    density = _engine(False, [], weights="density")
    p = np.exp(density._mixture([0], [], 16))
    assert p[0] == p.max() and p[0] > 1 / 16
    assert density._robust(0, {0: edge}, None, 1)[0] > got


def test_a_factor_report_carries_the_robust_weight_the_inference_maximised():
    engine = _engine(False, [])
    edge = [np.array([0.1])]  # inside the band as planned, outside for half the noise
    (plain,) = engine.reports(edge)
    (report,) = engine.reports(edge, robust=True)
    assert plain.robust_log_weight is None and report.log_weight == 0.0
    assert report.robust_log_weight == pytest.approx(engine._robust(0, {0: edge[0]}, None, 1)[0])
    assert report.robust_log_weight < -0.1  # the noise takes it out of the band
    (inner,) = engine.reports([np.array([0.0])], robust=True)
    assert inner.robust_log_weight > report.robust_log_weight


def _paired_engine(weights: str):
    """A factor over a noisy x (execution noise 0.05) and a believed b (N(0, 0.05)):
    |x - b| <= 0.1, a 2 cm tolerance beyond."""
    from shycobra_cli.inference.pmpnbp import _Inference

    reg = Registry(loaded=True)

    @reg.constraint("Near", world="band", args=("x", "b"), scale=0.01, tolerance=0.02)
    def near(world, x, b):
        return np.maximum(0.0, np.abs(x[:, 0] - b[:, 0]) - 0.1)

    net = ConstraintNetwork(
        [
            Variable("x", "x", 1, "free"),
            Variable("b", "b", 1, "initial b", belief=Gaussian("b", (0.0,), (0.05,))),
        ],
        [Factor("Near", (0, 1), 1)],
    )
    config = PMPNBPConfig(noise_subsamples=16, subsample_weights=weights)
    rng = np.random.default_rng(0)
    return _Inference(net, reg, LineWorld({}), "band", rng, config, {"x": np.array([0.05])})


def test_per_source_weights_mix_each_source_on_its_own_and_combine_them_as_independent():
    """``per-source``: the noise's sub-samples by their density with the belief at its
    mode, the belief's draws by their mean with x as planned, combined as E_ε · E_b / σ_0;
    paired (``density``), the value as planned with the belief's mode takes the largest
    share, and a binding at the belief's edge looks more robust than the belief says."""
    from shycobra_cli.inference.weights import logsumexp

    engine = _paired_engine("per-source")
    x = np.array([[0.1]])  # holds as planned (b's mode 0), on the edge of the band
    mode, draws = engine.believed[1]
    spec = engine.specs[0]

    def lw(xs, bs):
        return spec.log_weight(np.maximum(0.0, np.abs(xs - bs) - 0.1))

    noise = lw(0.1 + 0.05 * engine.eps[0][:, 0], mode[0])
    belief = lw(np.full(16, 0.1), draws[:, 0])
    expected = (
        logsumexp(noise + engine._mixture([0], [], 16))
        + logsumexp(belief - np.log(16))
        - lw(np.array([0.1]), mode[0])[0]
    )
    got = engine._robust(0, {0: x, 1: mode}, None, 1)[0]
    assert got == pytest.approx(float(expected), abs=1e-9)
    paired = _paired_engine("density")._robust(0, {0: x, 1: mode}, None, 1)[0]
    assert paired > got
    # a binding nearer the belief's mode is more robust, per source as paired
    inner = engine._robust(0, {0: np.array([[0.0]]), 1: mode}, None, 1)[0]
    assert inner > got


def test_no_gain_elsewhere_outweighs_a_factor_beyond_its_tolerance():
    """One variable, a hard factor |x| ≤ 0.1 graded gently (scale 1: at 0.4 it loses 0.08 of
    log weight) and a soft preference for x = 0.5 graded sharply (scale 0.1): the product of
    the two peaks near 0.46, beyond the hard factor's tolerance. A binding that fails as
    planned ranks below every one that holds, so the result holds."""
    reg = Registry(loaded=True)

    @reg.constraint("Near", world="line", args=("x",), scale=1.0, tolerance=0.1)
    def near(world, x):
        return np.abs(x[:, 0])

    @reg.constraint("Prefer", world="line", args=("x",), scale=0.1, tolerance=np.inf)
    def prefer(world, x):
        return np.abs(x[:, 0] - 0.5)

    @reg.generator("x", world="line")
    def anywhere(world, rng, n, ctx):
        return rng.uniform(-1, 1, size=(n, 1))

    net = ConstraintNetwork(
        [Variable("x", "x", 1, "free", step=0)],
        [Factor("Near", (0,), 0), Factor("Prefer", (0,), 0)],
    )
    for seed in range(3):
        res = infer(net, reg, LineWorld({}), "line", np.random.default_rng(seed))
        assert res.solved, res.violated
        assert 0.05 < res.assignment["x"][0] <= 0.1  # as near the preference as it may go

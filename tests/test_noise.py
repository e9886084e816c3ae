"""The noise model: a depth camera's perception noise, larger along its viewing ray, and the
belief's Bayes update with that shape."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.errors import InputError
from shycobra_cli.execution.belief import ParticleSet
from shycobra_cli.execution.noise import NoiseModel

CAMERA = np.array([0.72, 0.0, 1.2])  # the head camera at the cabinet
PEAR = np.array([1.29, 0.0, 0.77, 0.0])  # in drawer 2, pulled out


def _ray() -> np.ndarray:
    ray = PEAR[:3] - CAMERA
    return ray / np.linalg.norm(ray)


def test_perception_noise_is_ratio_times_larger_along_the_viewing_ray():
    noise = NoiseModel(0.005, 0.0, ray_ratio=3.0)
    rng = np.random.default_rng(0)
    seen = np.array([noise.perceive(PEAR, rng, CAMERA) for _ in range(20000)])
    offsets = seen[:, :3] - PEAR[:3]
    assert np.std(offsets @ _ray()) == pytest.approx(0.015, rel=0.03)
    across = np.cross(_ray(), [0.0, 1.0, 0.0])
    assert np.std(offsets @ across) == pytest.approx(0.005, rel=0.03)
    assert np.std(offsets[:, 1]) == pytest.approx(0.005, rel=0.03)
    assert np.all(seen[:, 3] == PEAR[3])  # the yaw is read exactly


def test_without_a_ratio_or_a_camera_the_noise_is_isotropic_as_before():
    iso = NoiseModel(0.005, 0.0)
    np.testing.assert_allclose(iso.covariance(PEAR, CAMERA), 0.005**2 * np.eye(3))
    np.testing.assert_allclose(
        NoiseModel(0.005, 0.0, 3.0).covariance(PEAR, None), 0.005**2 * np.eye(3)
    )
    # the same draws as the isotropic model always made: std times a standard normal
    a = iso.perceive(PEAR, np.random.default_rng(4))
    b = PEAR.copy()
    b[:3] += 0.005 * np.random.default_rng(4).standard_normal(3)
    np.testing.assert_allclose(a, b)


@pytest.mark.parametrize("ratio", [0.0, -1.0, float("nan")])
def test_a_ray_ratio_that_is_not_positive_is_refused(ratio):
    with pytest.raises(InputError, match="ray ratio"):
        NoiseModel(0.005, 0.0, ray_ratio=ratio)


def test_bayes_with_the_ray_shaped_noise_leaves_the_belief_longest_along_the_ray():
    rng = np.random.default_rng(1)
    noise = NoiseModel(0.005, 0.0, ray_ratio=3.0)
    spread = np.column_stack([0.02 * rng.standard_normal((2000, 3)), np.zeros(2000)])
    prior = ParticleSet(PEAR + spread, np.full(2000, 1 / 2000))  # 2 cm every way
    z = noise.perceive(PEAR, rng, CAMERA)
    prior.observe(z, noise.covariance(z, CAMERA), rng)
    offsets = prior.values[:, :3] - prior.mean[:3]
    along, across = np.std(offsets @ _ray()), np.std(offsets[:, 1])
    assert along > 2.0 * across
    # the posterior sits within its own spread of the truth on every axis
    assert np.all(np.abs(prior.mean[:3] - PEAR[:3]) < 3 * np.array([along, across, along]))


def test_a_height_the_prior_declares_exact_stays_exact_and_sharpens_the_look_along_the_ray():
    """The pear on its drawer's floor (the prior's z std 0): every update, re-seeds after a
    disturbance included, keeps its height, and a look is conditioned on it — the error
    along a downward camera ray, mostly vertical, is then largely known, and a re-seeded
    belief lands nearer the truth across many looks than one that ignores the height."""
    from shycobra_cli.language.syntax import Gaussian

    noise = NoiseModel(0.004, 0.0, ray_ratio=3.0)
    prior = Gaussian("p-pear", tuple(PEAR), (0.01, 0.01, 0.0, 0.0))
    rng = np.random.default_rng(2)
    assert ParticleSet.from_belief(prior, rng).known == (2,)
    errors = {True: [], False: []}
    for _ in range(300):
        z = noise.perceive(PEAR, rng, CAMERA)
        cov = noise.covariance(z, CAMERA)
        for exact in (True, False):
            belief = ParticleSet.from_belief(prior, rng)
            if not exact:
                belief.known = ()
            belief.observe(z, cov, rng, reseed=True)
            if exact:
                assert np.all(belief.values[:, 2] == PEAR[2])
            errors[exact].append(np.linalg.norm(belief.mean[:2] - PEAR[:2]))
    rms = {k: float(np.sqrt(np.mean(np.square(v)))) for k, v in errors.items()}
    assert rms[True] < 0.8 * rms[False]
    # a plain update (no re-seed) keeps it exact too, resampling jitter and all
    belief = ParticleSet.from_belief(prior, rng)
    belief.observe(noise.perceive(PEAR, rng, CAMERA), cov, rng)
    assert np.all(belief.values[:, 2] == PEAR[2])


def test_repeated_looks_narrow_the_belief_as_bayes_does_and_it_stays_calibrated():
    """Eight looks at a pear that does not move (8 mm std a look, the prior 1 cm, its height
    known): the posterior of a Gaussian prior and eight Gaussian looks has the std
    1 / sqrt(1/prior^2 + 8/look^2) = 2.7 mm, against 6.2 mm after one. The resampling
    kernel keeps the posterior's spread (it used to add a quarter of the look's variance at
    every update, which held the belief near 0.8 of one look's spread however often the
    robot looked), and the mean's error matches the spread the belief claims."""
    from shycobra_cli.language.syntax import Gaussian

    prior = Gaussian("p-pear", tuple(PEAR), (0.01, 0.01, 0.0, 0.0))
    look = np.array([0.008, 0.008, 0.0])
    rng = np.random.default_rng(5)
    spread, error = np.zeros((200, 8)), np.zeros((200, 8))
    for t in range(200):
        belief = ParticleSet.from_belief(prior, rng)
        for k in range(8):
            z = PEAR.copy()
            z[:3] += look * rng.standard_normal(3)
            belief.observe(z, np.diag(np.maximum(look, 1e-9) ** 2), rng)
            spread[t, k] = np.std(belief.values[:, 0])
            error[t, k] = belief.mean[0] - PEAR[0]
    first, last = spread[:, 0].mean(), spread[:, -1].mean()
    exact = 1 / np.sqrt(1 / 0.01**2 + 8 / 0.008**2)
    assert last < 0.55 * first
    assert 0.8 * exact < last < 1.25 * exact
    rms = np.sqrt(np.mean(np.square(error), axis=0))
    assert np.all((0.7 * spread.mean(axis=0) < rms) & (rms < 1.4 * spread.mean(axis=0)))


def test_a_problem_declares_its_camera_and_a_replan_keeps_the_declaration(tmp_path):
    from shycobra_cli.execution.belief import Belief
    from shycobra_cli.execution.state import BelievedState
    from shycobra_cli.resources import data_root
    from shycobra_cli.task import load_task

    root = data_root()
    text = (root / "problems/kitchen/retrieve.pddl").read_text()
    text = text.replace(
        "(:belief", "(:belief (perception pose :std 0.01 :ray-ratio 3 :camera (0.1 0 1.3))", 1
    )
    path = tmp_path / "retrieve.pddl"
    path.write_text(text)
    task = load_task(root / "domains/kitchen/domain.pddl", path)
    declared = task.problem.perception()
    assert (declared.type, declared.std, declared.ray_ratio) == ("pose", 0.01, 3.0)
    assert tuple(declared.camera) == (0.1, 0.0, 1.3)
    continuous = {t.name for t in task.domain.continuous_types}
    belief = Belief.from_problem(task.problem, np.random.default_rng(0))
    again = BelievedState.from_problem(task.problem).to_problem(task.problem, belief, continuous)
    assert again.perception() == declared


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["simulate", "--camera", "1,2"], "expected three numbers X,Y,Z"),
        (["simulate", "--camera", "0,0,nan"], "expected three numbers X,Y,Z"),
        (["simulate", "--ray-ratio", "0"], "not in the range x>0"),
        (["bench", "--sweep", "subsamples=0.5"], "whole numbers >= 1"),
        (["bench", "--sweep", "ray-ratio=0"], "numbers > 0"),
    ],
)
def test_bad_perception_flags_are_usage_errors(args, fragment):
    from click.testing import CliRunner

    from shycobra_cli.cli import main

    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2 and fragment in result.output
    assert "Traceback" not in result.output


def test_a_sweep_over_j_and_the_ray_ratio_is_a_grid_of_runs_with_both_in_every_row():
    from shycobra_cli.bench.runs import plan_runs

    specs = plan_runs(
        ["retrieve"], 2, ["shycobra"], [0.002], [0.001], 100, 10, 0,
        subsamples=[1, 16], ray_ratios=[1.0, 3.0],
    )  # fmt: skip
    assert len(specs) == 2 * 2 * 2
    assert {(s.subsamples, s.ray_ratio) for s in specs} == {
        (1, 1.0),
        (1, 3.0),
        (16, 1.0),
        (16, 3.0),
    }
    # the same problems and seeds at every level
    assert len({(s.problem, s.problem_seed, s.seed) for s in specs}) == 2


def test_a_put_down_object_keeps_what_was_known_of_it_and_one_look_adds_to_that():
    """An object taken from a pose believed to 8 mm (its height known) is put down where the
    robot aimed it; the error it inherited rides along, so it rests there with that error.
    The look after the placement (δp 8 mm ×3 from the head camera) is fused with the put-down
    belief: across many such placements its mean is nearer the truth than the look alone,
    its spread is below both, and the error matches the spread it claims. As one exact
    particle, the look re-seeded it and the belief was the look."""
    from shycobra_cli.language.syntax import Gaussian

    noise = NoiseModel(0.008, 0.0, ray_ratio=3.0)
    rng = np.random.default_rng(11)
    taken = ParticleSet.from_belief(Gaussian("p-pear", tuple(PEAR), (0.008, 0.008, 0, 0)), rng)
    aimed = PEAR + np.array([-0.9, 1.1, 0.03, 0.0])
    fused, looked, spread = [], [], []
    for _ in range(300):
        truth = aimed.copy()
        truth[:2] += 0.008 * rng.standard_normal(2)
        belief = ParticleSet.put_down(aimed, taken, rng)
        assert belief.known == (2,) and np.all(belief.values[:, 2] == aimed[2])
        assert np.allclose(np.sqrt(np.diag(belief.position_covariance()))[:2], 0.008, rtol=0.3)
        z = noise.perceive(truth, rng, CAMERA)
        belief.observe(z, noise.covariance(z, CAMERA), rng)
        fused.append(np.linalg.norm(belief.mean[:2] - truth[:2]))
        looked.append(np.linalg.norm(z[:2] - truth[:2]))
        spread.append(np.sqrt(np.trace(belief.position_covariance())))
    rms_fused, rms_look = np.sqrt(np.mean(np.square(fused))), np.sqrt(np.mean(np.square(looked)))
    assert rms_fused < 0.8 * rms_look
    assert rms_fused < 0.008 * np.sqrt(2)  # below the put-down belief's own spread
    assert 0.7 < rms_fused / np.sqrt(np.mean(np.square(spread))) < 1.4
    # one exact particle, as a placement's belief was: the look replaces it
    exact = ParticleSet(aimed[None].copy(), np.ones(1))
    z = noise.perceive(aimed, rng, CAMERA)
    exact.observe(z, noise.covariance(z, CAMERA), rng)
    assert np.linalg.norm(exact.mean[:2] - z[:2]) < 0.004


def test_the_run_gives_a_placed_pose_the_spread_of_where_its_object_was_taken():
    """The loop's rule (``observing.put_down``): a pose a step's effect gives an object starts
    as the aimed value with the covariance of the object's last pose belief; a pose of an
    object taken from an exact pose, or one no ``at`` fact names, stays the aimed value."""
    from shycobra_cli.execution.belief import Belief
    from shycobra_cli.execution.observing import put_down
    from shycobra_cli.execution.state import BelievedState
    from shycobra_cli.language.syntax import Atom
    from shycobra_cli.worlds.contract import WorldBase

    rng = np.random.default_rng(3)
    spread = np.c_[0.01 * rng.standard_normal((100, 2)), np.zeros((100, 2))]
    belief = Belief(
        continuous={
            "p-pear": ParticleSet(PEAR + spread, np.full(100, 0.01), known=(2,)),
            "p-cup": ParticleSet(PEAR[None].copy(), np.ones(1)),
            "p1": ParticleSet(PEAR[None] + 1.0, np.ones(1)),
            "p2": ParticleSet(PEAR[None] + 2.0, np.ones(1)),
            "q3": ParticleSet(np.zeros((1, 7)), np.ones(1)),
        }
    )
    facts = {Atom("at", ("pear", "p1")), Atom("at", ("cup", "p2"))}
    state = BelievedState(facts, {})
    put_down(
        ["p1", "p2", "q3"], state, belief, {"pear": "p-pear", "cup": "p-cup"}, rng, WorldBase()
    )
    placed = belief.continuous["p1"]
    assert len(placed.values) == 100 and placed.known == (2,)
    assert np.allclose(placed.mean[:3], PEAR[:3] + 1.0, atol=0.004)
    assert np.allclose(np.sqrt(np.diag(placed.position_covariance()))[:2], 0.01, rtol=0.3)
    assert len(belief.continuous["p2"].values) == 1 and len(belief.continuous["q3"].values) == 1


def test_an_object_put_down_from_an_exact_pose_is_believed_at_its_surfaces_height():
    """A tray the problem places exactly, carried and put on a table: the surface fixes its
    height (``World.resting_axes``), so the placed belief is exact there and the look after
    the placement is conditioned on it, which takes out most of its error along the ray.
    Re-seeded from the look alone, the tray was believed 14.6 mm below the table and 27 mm
    off along the ray, and the pear it carried as low (serve-meal, δp 8 mm ×3, bench --seed
    6363 problem 7)."""
    from shycobra_cli.execution.belief import Belief
    from shycobra_cli.execution.observing import put_down
    from shycobra_cli.execution.state import BelievedState
    from shycobra_cli.language.syntax import Atom
    from shycobra_cli.worlds.contract import WorldBase

    class OnSurfaces(WorldBase):
        def resting_axes(self, obj):
            return (2,)

    noise = NoiseModel(0.008, 0.0, ray_ratio=3.0)
    rng = np.random.default_rng(5)
    aimed = PEAR + np.array([0.0, 0.1, 0.0, 0.0])
    state = BelievedState({Atom("at", ("tray", "p1"))}, {})
    believed, looked = [], []
    for _ in range(200):
        truth = aimed.copy()
        truth[:2] += 0.005 * rng.standard_normal(2)  # the hand's error at the placement
        belief = Belief(
            continuous={
                "p0": ParticleSet(PEAR[None].copy(), np.ones(1)),  # where it was taken: exact
                "p1": ParticleSet(aimed[None].copy(), np.ones(1)),
            }
        )
        put_down(["p1"], state, belief, {"tray": "p0"}, rng, OnSurfaces())
        placed = belief.continuous["p1"]
        assert placed.known == (2,)
        z = noise.perceive(truth, rng, CAMERA)
        placed.observe(z, noise.covariance(z, CAMERA), rng)
        assert np.all(placed.values[:, 2] == aimed[2])  # at the surface's height, exactly
        believed.append(np.linalg.norm(placed.mean[:2] - truth[:2]))
        looked.append(np.linalg.norm(z[:2] - truth[:2]))
    # the look's x, y given its height error, as a Gaussian conditioned on part of it
    # gives them: 14.6 mm rms here against the raw look's 21 mm
    cov = noise.covariance(aimed, CAMERA)
    conditioned = cov[:2, :2] - np.outer(cov[:2, 2], cov[2, :2]) / cov[2, 2]
    rms = np.sqrt(np.mean(np.square(believed)))
    assert abs(rms / np.sqrt(np.trace(conditioned)) - 1.0) < 0.2
    assert rms < 0.8 * np.sqrt(np.mean(np.square(looked)))

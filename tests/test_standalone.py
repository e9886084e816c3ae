"""PMPNBP on its own: the default binds without the sequential sampler (the SS-Replan*
baseline's binder), ``--warm-start`` restores it as an ablation, and the iterations stop by
the documented criterion and say at which iteration and why."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from shycobra_cli.binding import make_world
from shycobra_cli.cli import main
from shycobra_cli.deadline import CountedDeadline
from shycobra_cli.inference import PMPNBPConfig, infer
from shycobra_cli.inference import run as inference_run
from shycobra_cli.inference.pmpnbp import STOP_CEILING, STOP_CONVERGED, STOP_DEADLINE
from shycobra_cli.network import compile_network
from shycobra_cli.planner.symbolic import plan_skeleton
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.task import load_task


@pytest.fixture
def pick_place(planar_domain, planar_problems):
    task = load_task(planar_domain, planar_problems / "pick-place.pddl")
    net = compile_network(task.domain, task.problem, plan_skeleton(task).skeleton)
    return net, make_world(task)


@pytest.fixture
def sequential_runs(monkeypatch) -> list[int]:
    """Counts the sequential sampler's runs inside the inference (the real one runs)."""
    calls: list[int] = []
    real = inference_run.SequentialSampler

    class Counted(real):
        def run(self):
            calls.append(1)
            return super().run()

    monkeypatch.setattr(inference_run, "SequentialSampler", Counted)
    return calls


def test_the_default_binds_without_the_sequential_sampler(pick_place, sequential_runs):
    net, world = pick_place
    assert PMPNBPConfig().warm_start is False
    res = infer(net, REGISTRY, world, "planar", np.random.default_rng(0), PMPNBPConfig())
    assert sequential_runs == []
    stages = set(res.seconds)  # which stages ran, not how long they took
    assert "warm_start" not in stages and {"generators", "pmpnbp", "decode"} <= stages
    assert res.solved


def test_warm_start_restores_the_sequential_sampler(pick_place, sequential_runs):
    net, world = pick_place
    res = infer(
        net, REGISTRY, world, "planar", np.random.default_rng(0), PMPNBPConfig(warm_start=True)
    )
    assert sequential_runs == [1]
    assert "warm_start" in set(res.seconds) and res.solved  # the stage ran, whatever its time


def _plan(planar_domain, planar_problems, *flags) -> dict:
    result = CliRunner().invoke(
        main,
        [
            "plan",
            str(planar_domain),
            str(planar_problems / "pick-place.pddl"),
            "--json",
            "--seed",
            "1",
            *flags,
        ],
    )
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_plan_json_shows_warm_start_only_when_asked(planar_domain, planar_problems):
    default = _plan(planar_domain, planar_problems)
    assert "warm_start" not in default["timing"] and default["status"] == "solved"
    warm = _plan(planar_domain, planar_problems, "--warm-start")
    assert "warm_start" in warm["timing"] and warm["status"] == "solved"
    # the default's own spelling is accepted and changes nothing
    spelled = _plan(planar_domain, planar_problems, "--no-warm-start")
    default.pop("timing"), spelled.pop("timing")
    assert spelled == default


def test_plan_reports_the_iteration_it_stopped_at_and_why(planar_domain, planar_problems):
    out = _plan(planar_domain, planar_problems, "--iterations", "50")
    assert out["stop"]["reason"] == STOP_CONVERGED
    assert out["stop"]["iteration"] == out["iterations"] < 50
    text = CliRunner().invoke(
        main,
        ["plan", str(planar_domain), str(planar_problems / "pick-place.pddl"), "-K", "50"],
    )
    assert f"PMPNBP stopped at iteration {out['iterations']}: converged" in text.output
    baseline = _plan(planar_domain, planar_problems, "--algorithm", "ss-replan")
    assert "stop" not in baseline  # no PMPNBP iterations to report


def test_an_easy_problem_stops_early_once_converged(pick_place):
    net, world = pick_place
    cfg = PMPNBPConfig(iterations=50)
    for seed in range(3):
        res = infer(net, REGISTRY, world, "planar", np.random.default_rng(seed), cfg)
        # every factor within tolerance, and no iteration after the last improvement
        # beyond ``patience`` of them
        assert res.stop == STOP_CONVERGED and res.solved
        assert cfg.patience <= res.iterations < cfg.iterations
        assert len(res.history) == res.iterations


def test_the_ceiling_and_the_deadline_are_reported(pick_place):
    net, world = pick_place
    rng = np.random.default_rng(0)
    capped = infer(net, REGISTRY, world, "planar", rng, PMPNBPConfig(iterations=2))
    # two iterations cannot show ``patience`` (3) without improvement: K stops it
    assert capped.stop == STOP_CEILING and capped.iterations == 2
    cut = infer(
        net, REGISTRY, world, "planar", np.random.default_rng(0), PMPNBPConfig(),
        deadline=CountedDeadline(12),
    )  # fmt: skip
    assert cut.timed_out and cut.stop == STOP_DEADLINE and cut.iterations < 10

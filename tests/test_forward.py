"""The forward pass (inference/forward.py): PMPNBP's initial samples as M particles swept along
the skeleton, each step's factors checked and the failed particles drawn again or replaced."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.binding import make_world
from shycobra_cli.inference import PMPNBPConfig, infer
from shycobra_cli.inference import run as inference_run
from shycobra_cli.inference.forward import forward_pass
from shycobra_cli.inference.pmpnbp import _Inference
from shycobra_cli.network import compile_network
from shycobra_cli.planner.symbolic import plan_skeleton
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

UNREACHABLE = """(define (problem unreachable)
  (:domain planar)
  (:objects d1 - disc goal - region q-init - conf p-d1 - pose)
  (:init (arm-at q-init) (handempty) (at d1 p-d1))
  (:goal (in d1 goal))
  (:belief (known q-init :value (1.2 0.3)) (known p-d1 :value (-0.35 0.45)))
  (:world planar
    (arm :links (0.5 0.4) :limits ((-3.1 3.1) (-2.6 2.6)))
    (table :low (-3 -3) :high (3 3))
    (disc d1 :radius 0.05)
    (region goal :low (2.0 2.0) :high (2.2 2.2))))
"""


def network(domain, problem):
    task = load_task(domain, problem)
    return compile_network(task.domain, task.problem, plan_skeleton(task).skeleton), make_world(
        task
    )


def engine(net, world, world_name, seed=0):
    return _Inference(
        net, REGISTRY, world, world_name, np.random.default_rng(seed), PMPNBPConfig(), {}
    )


@pytest.fixture
def unchecked_draws(monkeypatch) -> list[int]:
    """Counts the inference's unchecked initial draws (the real ``initial_samples`` runs)."""
    calls: list[int] = []
    real = inference_run.initial_samples

    def counted(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(inference_run, "initial_samples", counted)
    return calls


@pytest.fixture(scope="module")
def cook():
    root = data_root()
    return network(root / "domains/kitchen/domain.pddl", root / "problems/kitchen/cook.pddl")


def holding_particles_satisfy_every_factor(net, world, world_name, m=100):
    eng = engine(net, world, world_name)
    out = forward_pass(eng, REGISTRY, world_name, m, eng.deadline)
    assert all(s.shape == (m, v.dimension) for s, v in zip(out.samples, net.variables))
    assert out.holding > 0  # a feasible problem: some particle holds every step
    # the particles counted as holding come first after the elite only by chance: check the
    # elite and every particle identical in all free values to a holding one, by checking
    # each particle on its own and counting
    held = []
    for k in range(m):
        assign = [
            eng.believed[i][0] if i in eng.believed else s[k] for i, s in enumerate(out.samples)
        ]
        with eng.finely():
            held.append(all(r.satisfied for r in eng.reports(assign)))
    assert held[0]  # the elite holds
    assert sum(held) >= out.holding  # as many hold as it says (a copy of one holds too)
    return out


def test_the_planar_forward_pass_particles_that_hold_satisfy_every_factor(
    planar_domain, planar_problems
):
    net, world = network(planar_domain, planar_problems / "pick-place.pddl")
    holding_particles_satisfy_every_factor(net, world, "planar")


def test_the_kitchen_forward_pass_elite_satisfies_every_factor_as_the_replay_checks(cook):
    net, world = cook
    out = holding_particles_satisfy_every_factor(net, world, "kitchen")
    assert out.redrawn >= 0


def test_a_step_no_particle_satisfies_leaves_them_all_swept_and_the_binding_reported_violated(
    planar_domain, tmp_path
):
    problem = tmp_path / "unreachable.pddl"
    problem.write_text(UNREACHABLE)
    net, world = network(planar_domain, problem)
    eng = engine(net, world, "planar")
    out = forward_pass(eng, REGISTRY, "planar", 30, eng.deadline)
    assert out.holding == 0
    assert all(np.all(np.isfinite(s)) for s in out.samples)
    res = infer(net, REGISTRY, world, "planar", np.random.default_rng(0), PMPNBPConfig(samples=30))
    assert not res.solved  # the arm's reach ends 0.9 from its base: no pose there is reached
    assert {f.constraint.lower() for f in res.violated} & {"kin", "stable"}


def test_the_forward_pass_is_the_default_and_unchecked_samples_the_ablation(
    planar_domain, planar_problems, unchecked_draws
):
    calls = unchecked_draws
    net, world = network(planar_domain, planar_problems / "pick-place.pddl")
    assert PMPNBPConfig().forward_pass
    infer(net, REGISTRY, world, "planar", np.random.default_rng(0), PMPNBPConfig())
    assert calls == []
    infer(
        net, REGISTRY, world, "planar", np.random.default_rng(0), PMPNBPConfig(forward_pass=False)
    )
    assert calls == [1]


def test_the_same_seed_sweeps_the_same_particles(planar_domain, planar_problems):
    net, world = network(planar_domain, planar_problems / "pick-place.pddl")
    runs = []
    for _ in range(2):
        eng = engine(net, world, "planar", seed=7)
        runs.append(forward_pass(eng, REGISTRY, "planar", 40, eng.deadline).samples)
    assert all(np.array_equal(a, b) for a, b in zip(*runs))


def test_plan_no_forward_pass_draws_the_initial_samples_unchecked(
    planar_domain, planar_problems, unchecked_draws
):
    calls = unchecked_draws
    import json

    from click.testing import CliRunner

    from shycobra_cli.cli import main

    args = ["plan", str(planar_domain), str(planar_problems / "pick-place.pddl"), "--json"]
    for extra, expected in (([], []), (["--no-forward-pass"], [1])):
        calls.clear()
        out = CliRunner().invoke(main, args + extra)
        assert out.exit_code == 0, out.output
        assert json.loads(out.output)["status"] == "solved" and calls == expected


def test_a_network_no_particle_holds_quits_before_iterating_only_when_asked(
    planar_domain, tmp_path
):
    """A replan's kept values that leave a step no binding are released at once: the
    forward pass says so, and no iteration or decoding runs towards a violated binding."""
    from shycobra_cli.deadline import Deadline
    from shycobra_cli.inference.config import STOP_UNHELD

    problem = tmp_path / "unreachable.pddl"
    problem.write_text(UNREACHABLE)
    net, world = network(planar_domain, problem)
    config = PMPNBPConfig(samples=30)

    def whole(quit_unheld):
        return inference_run._infer_whole(
            net, REGISTRY, world, "planar", np.random.default_rng(0), config, {}, Deadline(),
            quit_unheld=quit_unheld,
        )  # fmt: skip

    quit = whole(True)
    assert quit.stop == STOP_UNHELD and quit.iterations == 0 and not quit.solved
    assert "pmpnbp" not in quit.seconds and quit.violated
    full = whole(False)
    assert full.iterations > 0 and "pmpnbp" in full.seconds


def test_a_sweep_that_quits_where_no_particle_holds_checks_no_step_after_it(
    planar_domain, tmp_path, monkeypatch
):
    """``quit_unheld``: after the first step no particle satisfies, the rest of the skeleton is
    drawn once and its factors are not evaluated, and the step is named; without it, every
    step is checked."""
    from shycobra_cli.inference import forward

    problem = tmp_path / "out-of-reach.pddl"  # the disc beyond reach, the goal within it
    problem.write_text(
        UNREACHABLE.replace("(-0.35 0.45)", "(1.5 1.5)").replace(
            ":low (2.0 2.0) :high (2.2 2.2)", ":low (0.3 0.3) :high (0.5 0.5)"
        )
    )
    net, world = network(planar_domain, problem)
    weighed: list[int] = []
    real = forward._Sweep._weigh

    def counted(self, factors, rows, at):
        weighed.extend(net.factors[j].step for j in factors)
        return real(self, factors, rows, at)

    monkeypatch.setattr(forward._Sweep, "_weigh", counted)
    eng = engine(net, world, "planar")
    out = forward_pass(eng, REGISTRY, "planar", 30, eng.deadline, quit_unheld=True)
    assert out.unheld is not None and out.unheld < max(f.step for f in net.factors)
    assert max(weighed) == out.unheld and out.holding == 0
    assert all(np.all(np.isfinite(s)) for s in out.samples)
    weighed.clear()
    eng = engine(net, world, "planar")
    out = forward_pass(eng, REGISTRY, "planar", 30, eng.deadline)
    assert out.unheld is None and max(weighed) == max(f.step for f in net.factors)


def test_once_no_particle_holds_every_step_so_far_no_later_step_draws_the_one_before_again(
    cook, monkeypatch
):
    # a kept value no binding of its step holds (a replan's, inference/reuse.py) leaves no
    # particle holding from that step on; drawing the step before a later one again cannot
    # mend it. Before, every later step drew the one before it again LOOKBACK times: a cook
    # replan's forward pass took 12 s where the others took 2.5
    from shycobra_cli.inference import forward
    from shycobra_cli.inference.reuse import with_kept
    from shycobra_cli.inference.windowed import choice_steps

    net, world = cook
    chosen = choice_steps(net)
    confs = [i for i, v in enumerate(net.variables) if v.belief is None and v.type == "conf"]
    first = min(confs, key=lambda i: chosen[i])
    bad = with_kept(net, {first: np.full(net.variables[first].dimension, 3.0)})
    steps: list[int] = []
    real = forward._Sweep._step

    def counted(self, s, *args):
        steps.append(s)
        return real(self, s, *args)

    monkeypatch.setattr(forward._Sweep, "_step", counted)
    eng = engine(bad, world, "kitchen")
    out = forward_pass(eng, REGISTRY, "kitchen", 30, eng.deadline)
    assert out.holding == 0
    assert len(steps) == len(set(steps))  # each step drawn once: none again with a later one

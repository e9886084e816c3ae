"""Acting under uncertainty in the kitchen: the execute-observe-replan loop, in DIRECT mode."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from shycobra_cli.binding import make_world
from shycobra_cli.execution import NoiseModel, SimulationConfig, simulate
from shycobra_cli.execution.belief import CategoricalBelief, ParticleSet
from shycobra_cli.execution.outcome import ErrorKind
from shycobra_cli.execution.replanning import excess as _excess
from shycobra_cli.execution.replanning import plan_bound as _plan
from shycobra_cli.execution.step_check import step_violations
from shycobra_cli.inference import PMPNBPConfig
from shycobra_cli.language.syntax import Atom
from shycobra_cli.planner.skeleton import skeleton_from_plan
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task

DOMAIN = domain_file("kitchen")
QUIET = NoiseModel(0.0, 0.0)


def _retrieve_with_pear_at(tmp_path, y: float):
    """The packaged retrieve problem, with the pear really in the drawer at y."""
    text = problem_file("kitchen", "retrieve").read_text()
    text = text.replace(
        "(:world kitchen)", f"(:world kitchen (object pear :at (1.29 {y} 0.77 0.0)))"
    )
    path = tmp_path / "retrieve.pddl"
    path.write_text(text)
    return path


def _replanned_after_every_surprise(report) -> None:
    """Every executed step whose effect was not the expected one (an error, an unexpected
    observation) is followed by a replan from the step count it ended at."""
    surprises = {s.index for s in report.steps if s.outcome != "ok"}
    replanned_at = {p.after_step for p in report.plans[1:]}
    assert surprises <= replanned_at, (sorted(surprises), sorted(replanned_at))


def test_pear_in_the_last_drawer_tried_takes_two_replans(tmp_path):
    # prior: drawer2 0.34, drawer1 0.33, drawer3 0.33 -> tried in the order 2, 1, 3
    task = load_task(DOMAIN, _retrieve_with_pear_at(tmp_path, 0.26))
    report = simulate(task, SimulationConfig(noise=QUIET), seed=0)
    assert report.success
    _replanned_after_every_surprise(report)  # the two empty drawers, and any error
    inspected = [s for s in report.steps if s.action == "inspect"]
    assert [(s.args[0], s.outcome) for s in inspected] == [
        ("drawer2", "unexpected"),
        ("drawer1", "unexpected"),
        ("drawer3", "ok"),
    ]
    assert report.steps[-1].action == "pick-from-drawer" and report.steps[-1].outcome == "ok"


def test_a_forced_grasp_miss_is_an_error_and_is_recovered(tmp_path):
    task = load_task(DOMAIN, _retrieve_with_pear_at(tmp_path, 0.0))
    report = simulate(task, SimulationConfig(noise=QUIET, faults=("grasp:1",)), seed=0)
    picks = [s for s in report.steps if s.action == "pick-from-drawer"]
    assert picks[0].outcome == "error" and "missed" in picks[0].detail  # the fault
    assert picks[-1].outcome == "ok" and report.success  # recovered
    assert report.errors >= 1
    _replanned_after_every_surprise(report)


@pytest.mark.parametrize("recheck", [True, False])
def test_a_step_the_observed_belief_moved_away_from_is_replanned_not_executed(tmp_path, recheck):
    # the pear lies 6 cm (6 sigma) from where the prior has it: the pick bound before the
    # inspection reaches for the prior. Checked against the belief after the inspection, it
    # is replanned first; unchecked, it is executed and misses.
    task = load_task(DOMAIN, _retrieve_with_pear_at(tmp_path, 0.06))
    config = SimulationConfig(
        noise=QUIET, recheck_margin=0.01 if recheck else None, max_replans=12 if recheck else 2
    )
    report = simulate(task, config, seed=0)
    picks = [s.outcome for s in report.steps if s.action == "pick-from-drawer"]
    if recheck:
        assert report.success and picks[-1] == "ok"
        assert report.plans[1].reason.startswith("the belief moved before (pick-from-drawer")
        assert "Grip(cabinet, pear" in report.plans[1].reason
        # the stale pick was not executed: every pick comes after that replan
        first_pick = min(s.index for s in report.steps if s.action == "pick-from-drawer")
        assert first_pick > report.plans[1].after_step
        _replanned_after_every_surprise(report)
    else:
        # executed, the stale pick is an error: the hand comes down 6 cm off, a finger lands
        # on the pear (with the approach driven in physics it knocks the pear over, and a
        # pear on its side is in no place the domain picks from: docs/noise.md)
        assert picks[0] == "error" and report.errors >= 1
        assert "finger" in next(s for s in report.steps if s.action == "pick-from-drawer").detail


def test_putting_down_with_an_empty_hand_is_an_error_not_an_effect():
    # a placement step whose object is not in the hand must not "succeed" (it once did: a
    # put-in-basin replanned after a failed release reported ok with nothing released)
    task = load_task(DOMAIN, problem_file("kitchen", "wash"))
    world = make_world(task)
    executor = world.executor(task, QUIET, np.random.default_rng(0))
    pose, grasp = np.array([0.0, 1.82, 0.8, 0.0]), np.array([0.0, 0.06])
    executor.station = "sink"
    executor.restore()
    q, err = world.robot.inverse(*world.tcp_target("pear", pose, grasp), np.random.default_rng(1))
    assert err < 0.004
    executor.q = q
    step = skeleton_from_plan(task.domain, [("put-in-basin", ("pear",))], 1.0).steps[0]
    values = {"?p": pose, "?g": grasp, "?q0": q, "?q": q, "?t": np.zeros(14)}
    outcome = executor.execute(step, values)
    assert not outcome.ok
    assert outcome.detail == "cannot put pear down: the hand holds nothing"
    assert "in-basin" not in outcome.kept and "handempty" not in outcome.kept


def test_a_missed_placement_says_where_the_object_came_to_rest():
    # the hand lets go over the counter beside the basin, not over the basin the step names:
    # the pear lands on the counter — an error — and the world names where it now stands
    task = load_task(DOMAIN, problem_file("kitchen", "wash"))
    world = make_world(task)
    executor = world.executor(task, QUIET, np.random.default_rng(0))
    counter, grasp = np.array([-0.3, 1.62, 0.9, 0.0]), np.array([0.0, 0.06])
    executor.station = "sink"
    executor.restore()
    q, err = world.robot.inverse(
        *world.tcp_target("pear", counter, grasp), np.random.default_rng(1)
    )
    assert err < 0.004
    executor.q, executor.held = q, ("pear", world.grasp_frame("pear", grasp).inverse())
    step = skeleton_from_plan(task.domain, [("put-in-basin", ("pear",))], 1.0).steps[0]
    basin = np.array([0.0, 1.82, 0.8, 0.0])
    values = {"?p": basin, "?g": grasp, "?q0": q, "?q": q, "?t": np.zeros(14)}
    outcome = executor.execute(step, values)
    assert not outcome.ok and "did not stay" in outcome.detail
    assert outcome.error is ErrorKind.PLACEMENT  # the kind the bench counts
    assert outcome.found == (Atom("on", ("pear", "sink-top")),)
    assert executor.held is None and "handempty" in outcome.kept


def test_a_load_put_down_outside_the_load_area_still_rides_the_tray():
    # let go in front of the tray's handle instead of behind it: an error (OnTray's load area
    # is missed), but the pear stands on the tray, so it is loaded and rides with it
    task = load_task(DOMAIN, problem_file("kitchen", "serve-meal"))
    world = make_world(task)
    executor = world.executor(task, QUIET, np.random.default_rng(0))
    tray = world.object_pose("tray")  # its +x (the front) along the world's +y
    front = tray + [0.0, 0.09, world.movable("tray").load_height, 0.0]
    back = tray + [0.0, -0.094, world.movable("tray").load_height, 0.0]
    grasp = np.array([0.0, 0.06])
    executor.station = "stove"
    executor.restore()
    q, err = world.robot.inverse(*world.tcp_target("pear", front, grasp), np.random.default_rng(1))
    assert err < 0.004
    executor.q, executor.held = q, ("pear", world.grasp_frame("pear", grasp).inverse())
    step = skeleton_from_plan(task.domain, [("put-on-tray", ("pear", "tray", "stove-top"))], 1.0)
    values = {"?p": back, "?pc": tray, "?g": grasp, "?q0": q, "?q": q, "?t": np.zeros(14)}
    outcome = executor.execute(step.steps[0], values)
    assert not outcome.ok and "rests on tray" in outcome.detail
    assert "loaded" in outcome.kept and "handempty" in outcome.kept
    assert [r for r, _ in executor.riders["tray"]] == ["pear"]
    assert world.stands_in("pear", "tray")


def _timeless(d: dict) -> dict:
    d = {k: v for k, v in d.items() if not k.endswith("_s")}
    d["plans"] = [{k: v for k, v in p.items() if not k.endswith("_s")} for p in d["plans"]]
    return d


def test_same_seed_same_report(tmp_path):
    problem = _retrieve_with_pear_at(tmp_path, -0.26)
    cmd = [sys.executable, "-m", "shycobra_cli", "simulate", str(DOMAIN), str(problem), "--json"]
    runs = [subprocess.run(cmd + ["--seed", "3"], capture_output=True, text=True) for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    a, b = (json.loads(r.stdout) for r in runs)
    assert _timeless(a) == _timeless(b)
    assert {"success", "errors", "replans", "planning_time_s", "steps"} <= a.keys()
    assert {"action", "args", "outcome"} <= a["steps"][0].keys()


def test_same_seed_same_report_twice_in_one_process():
    # every random choice flows from the seed (OMPL's too: motion.seed_from), not from what
    # ran before in the process
    task = load_task(DOMAIN, problem_file("kitchen", "retrieve"))
    a, b = (simulate(task, SimulationConfig(), seed=3).to_dict() for _ in range(2))
    assert a["steps"] and _timeless(a) == _timeless(b)


@pytest.mark.parametrize(
    "flag", [["--pose-noise", "-0.1"], ["--joint-noise", "-1"], ["--fault", "elbow:1"]]
)
def test_bad_noise_flags_exit_2(flag):
    r = subprocess.run(
        [sys.executable, "-m", "shycobra_cli", "simulate", *flag], capture_output=True, text=True
    )
    assert r.returncode == 2
    assert "Traceback" not in r.stderr


def test_inspecting_an_empty_drawer_zeroes_it():
    facts = [Atom("in-drawer", ("pear", d)) for d in ("drawer1", "drawer2", "drawer3")]
    cat = CategoricalBelief(facts, np.array([0.5, 0.3, 0.2]))
    cat.observe(facts[0], holds=False)
    np.testing.assert_allclose(cat.probabilities, [0.0, 0.6, 0.4])
    assert cat.most_likely == facts[1]
    cat.observe(facts[2], holds=True)
    assert cat.as_entry() is None  # certain now


def test_pose_observation_pulls_the_particles_towards_it():
    rng = np.random.default_rng(0)
    prior = ParticleSet(
        np.c_[rng.normal(0.0, 0.02, (200, 3)), np.zeros(200)], np.full(200, 1 / 200)
    )
    z = np.array([0.015, -0.01, 0.0, 0.0])
    prior.observe(z, 0.005, rng)
    assert np.linalg.norm(prior.mean[:3] - z[:3]) < 0.006
    assert np.all(np.std(prior.values[:, :3], axis=0) < 0.01)
    # an observation the prior does not cover re-seeds the particles at it
    far = np.array([0.5, 0.5, 0.0, 0.0])
    prior.observe(far, 0.005, rng)
    assert np.linalg.norm(prior.mean[:3] - far[:3]) < 0.005


def test_an_object_pushed_off_a_confident_belief_is_believed_where_it_is_seen():
    # a missed pick pushed the pear 35 mm off a 1 mm belief: the few particles nearest the
    # observation would keep an effective size above 2, and resampling them moved the belief
    # 5 mm (simulate seed 0: two more picks missed the same way); no particle is within the
    # 99.9 % of the noise, so the observation re-seeds the belief
    rng = np.random.default_rng(0)
    belief = ParticleSet(np.c_[rng.normal(0.0, 0.001, (100, 3)), np.zeros(100)], np.full(100, 0.01))
    z = np.array([0.03, -0.018, 0.0, 0.0])  # 35 mm away, seen with 3 mm noise
    belief.observe(z, 0.003, rng)
    assert np.linalg.norm(belief.mean[:3] - z[:3]) < 0.003
    # one the belief explains, of an object the robot disturbed (a miss pushed it 14 mm,
    # 3.9 sigma from the nearest particle: seed 1's tray), re-seeds it too
    pushed = np.array([0.014, 0.0, 0.0, 0.0])
    wide = ParticleSet(np.c_[rng.normal(0.0, 0.003, (100, 3)), np.zeros(100)], np.full(100, 0.01))
    wide.observe(pushed, 0.003, rng, reseed=True)
    assert np.linalg.norm(wide.mean[:3] - pushed[:3]) < 0.002
    # an observation the belief explains still only updates it
    near = np.array([0.001, 0.0, 0.0, 0.0])
    tight = ParticleSet(np.c_[rng.normal(0.0, 0.001, (100, 3)), np.zeros(100)], np.full(100, 0.01))
    tight.observe(near, 0.003, rng)
    assert np.linalg.norm(tight.mean[:3]) < 0.001


def test_a_violated_binding_is_bound_again_and_the_least_violated_is_kept(tmp_path):
    # the goal region, in a corner of the table, is out of the planar arm's reach (0.9 m):
    # every binding leaves Kin violated
    text = problem_file("planar", "pick-place").read_text()
    text = text.replace(
        "(region goal :low (0.45 -0.35) :high (0.7 -0.1))",
        "(region goal :low (0.85 0.85) :high (0.95 0.95))",
    )
    path = tmp_path / "far.pddl"
    path.write_text(text)
    task = load_task(domain_file("planar"), path)
    world = make_world(task)
    small = PMPNBPConfig(samples=8, iterations=2)

    def bind(attempts: int):
        config = SimulationConfig(inference=small, rebind_attempts=attempts)
        return _plan(task, world, config, np.random.default_rng(0), REGISTRY)

    (once, n_once), (again, n_again) = bind(0), bind(2)
    assert once.status == again.status == "violated"
    assert (n_once, n_again) == (1, 3)
    # the first binding of both is the same (same seed); the kept one is no worse
    assert _excess(again.inference) <= _excess(once.inference)
    assert set(once.timing) == set(again.timing)


@pytest.mark.parametrize("recheck", [True, False])
def test_a_step_bound_in_violation_is_not_executed(tmp_path, recheck):
    # the arm starts 6 cm inside the cabinet: no binding of its first motion is free, and
    # executing one is no noise's error; with the check off it is executed and hits
    text = problem_file("kitchen", "retrieve").read_text()
    inside = "(known q-start :value (0.0 1.2 0.0 -0.8 0.0 2.0 0.785))"
    text = text.replace("(known q-start :value (0.0 -0.494 0.0 -1.361 0.0 0.866 0.785))", inside)
    path = tmp_path / "stuck.pddl"
    path.write_text(text)
    config = SimulationConfig(
        noise=QUIET,
        max_replans=4,
        algorithm="ss-replan",
        recheck_margin=0.01 if recheck else None,
    )
    report = simulate(load_task(DOMAIN, path), config, seed=0)
    first = report.plans[0]
    assert first.status == "violated" and first.bindings == 3
    if recheck:  # nothing runs: refused twice from the same belief, the run ends there
        assert not report.success and report.reason.startswith("infeasible: no binding of")
        assert "refused twice" in report.reason
        assert report.steps == [] and report.errors == 0
        assert len(report.plans) == 2 and "not executed" in report.plans[1].reason
    else:  # executed, it hits the cabinet: an error (after which the arm is elsewhere)
        assert report.errors >= 1 and "hit the kitchen" in report.steps[0].detail
        assert report.steps[0].error is ErrorKind.HIT  # the record carries the kind


def test_a_pick_the_inspection_moved_out_of_its_capture_region_is_replanned(tmp_path):
    # the pear 10 mm from the prior's mean: within the old 1 cm recheck margin of Grip's
    # tolerance, but a pick closing along that axis would land a finger on it (the capture
    # region is 4 mm each way along the closing axis, 33 mm across). A step the belief says
    # would fail is not executed: with the noise off, the belief after the inspection is
    # where the pear is, and no pick executed misses it
    task = load_task(DOMAIN, _retrieve_with_pear_at(tmp_path, 0.010))
    checked = simulate(task, SimulationConfig(noise=QUIET), seed=0)
    assert checked.success
    assert not [s for s in checked.steps if "grasp missed" in s.detail]
    _replanned_after_every_surprise(checked)


def test_the_belief_margin_decides_whether_a_pick_the_belief_moved_is_executed():
    # a pick bound where the prior has the pear, which is 10 mm along the fingers' closing
    # axis from there: 6 mm outside the capture region (4 mm each way along it); Grip says
    # so at the believed pose, and with a margin of 1 cm it is let through
    task = load_task(DOMAIN, problem_file("kitchen", "retrieve"))
    world = make_world(task)
    pose, grasp = np.array([1.29, 0.0, 0.77, 0.0]), np.array([0.0, 0.06])
    target_p, target_r = world.arm.tcp_targets("pear", pose[None], grasp[None])
    q, err = world.arm.inverse(target_p, target_r, "cabinet", np.random.default_rng(1))
    assert err[0] < 0.004
    _, rotation = world.arm.tcp(q, "cabinet")
    moved = pose.copy()
    moved[:3] += 0.010 * rotation[0, :, 1]  # the hand's y: its closing axis on the pear
    step = skeleton_from_plan(task.domain, [("pick-from-drawer", ("pear", "drawer2"))], 1.0)
    values = {"?p": moved, "?g": grasp, "?q": q[0]}

    def violated(slack: float) -> list[str]:
        found = step_violations(step.steps[0], values, world, "kitchen", REGISTRY, slack=slack)
        return [v.constraint for v in found]

    assert violated(0.0) == ["Grip"]
    assert violated(0.01) == []  # 10 mm of Grip's value against its 4 mm tolerance + 1 cm
    values["?p"] = pose  # where it was bound: holds
    assert violated(0.0) == []


def test_simulate_binds_with_pmpnbp_alone_unless_the_warm_start_is_asked_for(tmp_path):
    # the ablation's flag reaches every plan of the run: only then does the sequential
    # binder run (its time is in the breakdown)
    problem = _retrieve_with_pear_at(tmp_path, -0.26)
    cmd = [sys.executable, "-m", "shycobra_cli", "simulate", str(DOMAIN), str(problem), "--json"]
    cmd += ["--max-steps", "2"]
    alone, warm = (
        subprocess.run(cmd + extra, capture_output=True, text=True)
        for extra in ([], ["--warm-start"])
    )
    breakdowns = [json.loads(r.stdout)["planning_breakdown_s"] for r in (alone, warm)]
    assert "warm_start" not in breakdowns[0] and "pmpnbp" in breakdowns[0]
    assert "warm_start" in breakdowns[1]

"""The planar domain end to end: success rate over seeds, determinism, infeasibility report."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from shycobra_cli.binding import make_world
from shycobra_cli.cli import main
from shycobra_cli.inference import PMPNBPConfig, infer
from shycobra_cli.network import compile_network
from shycobra_cli.planner.symbolic import plan_skeleton
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.task import load_task

PROBLEMS = ["pick-place", "two-discs", "pillars"]


@pytest.mark.parametrize("problem", PROBLEMS)
def test_planar_problem_solved_in_95_percent_of_20_seeds(problem, planar_domain, planar_problems):
    task = load_task(planar_domain, planar_problems / f"{problem}.pddl")
    skeleton = plan_skeleton(task).skeleton
    net = compile_network(task.domain, task.problem, skeleton)
    world = make_world(task)
    solved = 0
    for seed in range(20):
        res = infer(net, REGISTRY, world, "planar", np.random.default_rng(seed), PMPNBPConfig())
        solved += res.solved
        if res.solved:  # spot-check the solution independently of the factor reports
            assignment = res.assignment
            assert all(np.all(np.isfinite(v)) for v in assignment.values())
    print(f"{problem}: solved {solved}/20 with M=100, K=10")
    assert solved >= 19


def test_two_discs_end_up_side_by_side_inside_the_shelf(planar_domain, planar_problems):
    result = CliRunner().invoke(
        main,
        [
            "plan",
            str(planar_domain),
            str(planar_problems / "two-discs.pddl"),
            "--json",
            "--seed",
            "3",
        ],
    )
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    places = [s for s in out["steps"] if s["action"] == "place"]
    p1, p2 = (np.array(s["bindings"]["p"]) for s in places)
    assert np.linalg.norm(p1 - p2) >= 0.1 - 0.001  # two 5 cm discs do not overlap
    for p in (p1, p2):
        assert 0.4 + 0.05 - 0.001 <= p[0] <= 0.65 - 0.05 + 0.001
        assert -0.52 + 0.05 - 0.001 <= p[1] <= -0.38 - 0.05 + 0.001
    assert out["violated"] == [] and out["status"] == "solved"
    assert {f["name"] for f in out["factors"]} == {
        "Motion",
        "CFree",
        "CFreeH",
        "GraspH",
        "Kin",
        "Stable",
        "NoOverlap",
    }
    # the grasp chosen at pick is the one used at place
    picks = [s for s in out["steps"] if s["action"] == "pick"]
    assert picks[0]["variables"]["g"] == places[0]["variables"]["g"]
    assert set(out["timing"]) >= {"fast_downward", "compile", "pmpnbp"}


def test_same_seed_gives_identical_json(planar_domain, planar_problems):
    def run(seed):
        r = CliRunner().invoke(
            main,
            [
                "plan",
                str(planar_domain),
                str(planar_problems / "pillars.pddl"),
                "--json",
                "--seed",
                str(seed),
            ],
        )
        out = json.loads(r.stdout)
        out.pop("timing")  # wall-clock seconds are the only field that varies
        return out

    first = run(5)
    assert run(5) == first
    assert run(6) != first


def test_infeasible_bindings_exit_1_and_name_the_violated_factors(
    tmp_path, planar_domain, planar_problems
):
    # a goal region smaller than the disc: no placement is stable
    text = (
        (planar_problems / "pick-place.pddl")
        .read_text()
        .replace(
            "(region goal :low (0.45 -0.35) :high (0.7 -0.1))",
            "(region goal :low (0.45 -0.35) :high (0.5 -0.3))",
        )
    )
    prob = tmp_path / "tiny-goal.pddl"
    prob.write_text(text)
    result = CliRunner().invoke(main, ["plan", str(planar_domain), str(prob), "--json"])
    assert result.exit_code == 1
    out = json.loads(result.stdout)
    assert out["status"] == "violated"
    assert {"name": "Stable(d1, p2, goal)", "variables": ["p2"]} in out["violated"]
    text_out = CliRunner().invoke(main, ["plan", str(planar_domain), str(prob)]).stdout
    assert "; infeasible:" in text_out and "Stable(d1, p2, goal)" in text_out


def test_graph_option_writes_dot(tmp_path, planar_domain, planar_problems):
    dot = tmp_path / "net.dot"
    result = CliRunner().invoke(
        main,
        ["plan", str(planar_domain), str(planar_problems / "pick-place.pddl"), "--graph", str(dot)],
    )
    assert result.exit_code == 0
    assert dot.read_text().count("shape=box") == 8


def test_noise_flag_is_validated_and_used(planar_domain, planar_problems):
    bad = CliRunner().invoke(
        main,
        [
            "plan",
            str(planar_domain),
            str(planar_problems / "pick-place.pddl"),
            "--noise",
            "conf=-1",
        ],
    )
    assert bad.exit_code == 2 and "--noise" in bad.stderr
    unknown = CliRunner().invoke(
        main,
        [
            "plan",
            str(planar_domain),
            str(planar_problems / "pick-place.pddl"),
            "--noise",
            "banana=0.1",
        ],
    )
    assert unknown.exit_code == 2 and "unknown continuous type 'banana'" in unknown.stderr

    def bindings(extra):
        r = CliRunner().invoke(
            main,
            [
                "plan",
                str(planar_domain),
                str(planar_problems / "pick-place.pddl"),
                "--json",
                *extra,
            ],
        )
        return json.loads(r.stdout)["steps"]

    assert bindings(["--noise", "conf=0.05"]) != bindings([])

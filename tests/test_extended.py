"""The extension: continuous parameters, constraints and beliefs survive parse → projection →
Fast Downward → skeleton, and the determinisation picks the most likely world."""

from __future__ import annotations

import json

from click.testing import CliRunner

from shycobra_cli.cli import main
from shycobra_cli.language import parse
from shycobra_cli.language.syntax import Categorical, ConditionalConstraint, Gaussian, Known
from shycobra_cli.language.writer import write_domain, write_problem
from shycobra_cli.planner import project
from shycobra_cli.planner.symbolic import plan_skeleton
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

DRAWERS_DOMAIN = """\
(define (domain drawers)
  (:requirements :strips :typing)
  (:types fruit drawer - object)
  (:continuous-types (pose 3) (conf 2))
  (:predicates (in ?f - fruit ?d - drawer) (at ?f - fruit ?p - pose) (open ?d - drawer)
               (holding ?f - fruit) (arm ?q - conf))
  (:action open
    :parameters (?d - drawer ?q - conf)
    :constraints (and (Reach ?q))
    :precondition (arm ?q)
    :effect (open ?d))
  (:action pick
    :parameters (?f - fruit ?d - drawer ?p - pose ?q0 ?q - conf)
    :constraints (and (Kin ?q ?p) (Motion ?q0 ?q))
    :precondition (and (open ?d) (in ?f ?d) (at ?f ?p) (arm ?q0))
    :effect (and (holding ?f) (not (in ?f ?d)) (not (at ?f ?p)) (arm ?q) (not (arm ?q0)))))
"""

DRAWERS_PROBLEM = """\
(define (problem find-pear)
  (:domain drawers)
  (:objects pear - fruit d1 d2 d3 - drawer p0 - pose q0 - conf)
  (:init (at pear p0) (arm q0))
  (:goal (holding pear))
  (:belief
    (categorical (in pear d1) 0.2 (in pear d2) 0.5 (in pear d3) 0.3)
    (gaussian p0 :mean (0.1 0.2 0.3) :std 0.05)
    (known q0 :value (0 0))))
"""


def test_extension_is_read_into_dataclasses(planar_domain):
    task = load_task(planar_domain, data_root() / "problems" / "planar" / "two-discs.pddl")
    dom = task.domain
    assert {t.name: t.dimension for t in dom.continuous_types} == {
        "conf": 2,
        "pose": 2,
        "grasp": 2,
        "traj": 6,
    }
    place = dom.action("place")
    assert [p.name for p in dom.continuous_parameters(place)] == ["?p", "?g", "?q0", "?q", "?t"]
    assert [p.name for p in dom.symbolic_parameters(place)] == ["?d", "?r"]
    names = [
        c.constraint.name if isinstance(c, ConditionalConstraint) else c.name
        for c in place.constraints
    ]
    assert names == ["motion", "cfreeh", "kin", "stable", "nooverlap"]
    beliefs = {b.target: b for b in task.problem.belief}
    assert isinstance(beliefs["q-init"], Known) and beliefs["q-init"].value == (1.57, 0.0)
    assert isinstance(beliefs["p-d1"], Gaussian) and beliefs["p-d1"].std == (0.005, 0.005)
    assert task.problem.world.name == "planar"


def test_projection_strips_continuous_arguments(planar_domain):
    task = load_task(planar_domain, data_root() / "problems" / "planar" / "two-discs.pddl")
    proj = project(task.domain, task.problem)
    assert proj.domain.continuous_types == ()
    assert {p.name: p.arity for p in proj.domain.predicates} == {
        "arm-at": 0,
        "at": 1,
        "holding": 1,
        "handempty": 0,
        "in": 2,
    }
    assert [p.name for p in proj.domain.action("place").parameters] == ["?d", "?r"]
    assert {o.name for o in proj.problem.objects} == {"d1", "d2", "shelf"}
    text = write_domain(proj.domain)
    assert "pose" not in text and "constraints" not in text and "?q" not in text
    # the projection is itself valid PDDL that our reader accepts
    assert parse(text).name == "planar"
    assert parse(write_problem(proj.problem)).init == proj.problem.init


def test_planar_skeleton_maps_back_with_continuous_parameters(planar_domain):
    task = load_task(planar_domain, data_root() / "problems" / "planar" / "two-discs.pddl")
    result = plan_skeleton(task)
    assert result.status == "solved"
    steps = [str(s) for s in result.skeleton.steps]
    assert sorted(steps) == ["(pick d1)", "(pick d2)", "(place d1 shelf)", "(place d2 shelf)"]
    for s in result.skeleton.steps:
        assert [p.name for p in s.continuous] == [
            p.name for p in task.domain.continuous_parameters(s.action)
        ]
    assert result.skeleton.steps[1].symbolic == {
        "?d": result.skeleton.steps[0].args[0],
        "?r": "shelf",
    }


def test_categorical_belief_is_determinised_to_the_most_likely_drawer(tmp_path):
    (tmp_path / "d.pddl").write_text(DRAWERS_DOMAIN)
    (tmp_path / "p.pddl").write_text(DRAWERS_PROBLEM)
    task = load_task(tmp_path / "d.pddl", tmp_path / "p.pddl")
    cat = next(b for b in task.problem.belief if isinstance(b, Categorical))
    assert str(cat.most_likely) == "(in pear d2)"
    result = plan_skeleton(task)
    assert [str(s) for s in result.skeleton.steps] == ["(open d2)", "(pick pear d2)"]
    assert [str(a) for a in result.projection.assumed] == ["(in pear d2)"]


def test_plan_json_reports_status_cost_steps_timing(tmp_path):
    (tmp_path / "d.pddl").write_text(DRAWERS_DOMAIN)
    (tmp_path / "p.pddl").write_text(DRAWERS_PROBLEM)
    result = CliRunner().invoke(
        main,
        ["plan", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "--json", "--skeleton-only"],
    )
    assert result.exit_code == 0, result.output
    out = json.loads(result.stdout)
    assert out["status"] == "solved" and out["cost"] == 2
    assert out["steps"][1]["action"] == "pick" and out["steps"][1]["args"] == ["pear", "d2"]
    assert set(out["timing"]) >= {"parse", "fast_downward", "total"}
    assert all(v >= 0 for v in out["timing"].values())


def test_unsolvable_goal_exits_1(tmp_path):
    (tmp_path / "d.pddl").write_text(DRAWERS_DOMAIN)
    unsolvable = DRAWERS_PROBLEM.replace(
        "(:goal (holding pear))", "(:goal (and (holding pear) (in pear d1)))"
    )
    (tmp_path / "p.pddl").write_text(unsolvable)
    result = CliRunner().invoke(
        main,
        ["plan", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "--json", "--skeleton-only"],
    )
    assert result.exit_code == 1
    assert json.loads(result.stdout)["status"] == "unsolvable"


def test_planner_missing_exits_3(tmp_path, monkeypatch):
    (tmp_path / "d.pddl").write_text(DRAWERS_DOMAIN)
    (tmp_path / "p.pddl").write_text(DRAWERS_PROBLEM)
    monkeypatch.setenv("SHYCOBRA_FAST_DOWNWARD", str(tmp_path / "no-such-driver.py"))
    result = CliRunner().invoke(
        main, ["plan", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "--skeleton-only"]
    )
    assert result.exit_code == 3
    assert "SHYCOBRA_FAST_DOWNWARD" in result.stderr


def test_fond_domain_is_rejected_at_its_oneof(tmp_path):
    dom = tmp_path / "d.pddl"
    dom.write_text(DRAWERS_DOMAIN.replace(":effect (open ?d))", ":effect (oneof (open ?d) (and)))"))
    (tmp_path / "p.pddl").write_text(DRAWERS_PROBLEM)
    result = CliRunner().invoke(
        main, ["plan", str(dom), str(tmp_path / "p.pddl"), "--skeleton-only"]
    )
    assert result.exit_code == 2
    assert f"{dom}:11:13: action 'open' has a non-deterministic" in result.stderr


def test_packaged_domains_and_problems_are_reachable():
    root = data_root()
    assert (root / "domains" / "planar" / "domain.pddl").is_file()
    assert {p.stem for p in (root / "problems" / "planar").glob("*.pddl")} >= {
        "pick-place",
        "two-discs",
        "pillars",
    }

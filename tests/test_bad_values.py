"""Values no world can use, and input too deep or too large: each refused by the CLI with exit
2 and one line naming ``file:line:column`` at the value — no traceback, nothing planned on.

One case per rule: sizes, radii, link lengths and standard deviations that must be positive
(or not negative), boxes and uniform beliefs with their corners out of order, joint limits the
wrong way round, poses outside the world's bounds, dimensions that do not match, names a world
section gives twice — for the planar world and the kitchen — then nesting and file size.
"""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import dataclass

import pytest
from click.testing import CliRunner

from shycobra_cli.cli import main
from shycobra_cli.language import MAX_FILE_BYTES, MAX_NESTING
from shycobra_cli.resources import data_root

PLANAR_DOMAIN = data_root() / "domains" / "planar" / "domain.pddl"
PLANAR_PROBLEM = (data_root() / "problems" / "planar" / "pick-place.pddl").read_text()
KITCHEN_DOMAIN = data_root() / "domains" / "kitchen" / "domain.pddl"
KITCHEN_PROBLEM = (data_root() / "problems" / "kitchen" / "cook.pddl").read_text()


@dataclass(frozen=True)
class Case:
    """``old`` replaced by ``new`` in the problem; the error is expected at the first
    occurrence of ``at`` inside ``new``, with ``fragment`` in its message."""

    id: str
    old: str
    new: str
    at: str
    fragment: str
    command: str = "plan"  # language-level checks are made by `check` already


PLANAR = [
    Case(
        "disc radius negative",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radius -0.05)",
        "-0.05",
        "(disc d1 …) :radius must be positive",
    ),
    Case(
        "disc radius zero",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radius 0.0)",
        "0.0",
        "(disc d1 …) :radius must be positive",
    ),
    Case(
        "pillar radius negative",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radius 0.05) (pillar w1 :center (0 0.6) :radius -0.1)",
        "-0.1",
        "(pillar w1 …) :radius must be positive",
    ),
    Case(
        "link length negative",
        ":links (0.5 0.4)",
        ":links (0.5 -0.4)",
        "-0.4",
        "(arm …) :links must be positive",
    ),
    Case(
        "region corners out of order",
        ":high (0.7 -0.1)",
        ":high (0.7 -0.4)",
        "-0.4",
        ":high must be above :low on axis 1",
    ),
    Case(
        "table corners out of order",
        "(table :low (-1 -1) :high (1 1))",
        "(table :low (-1 -1) :high (1 -2))",
        "-2",
        ":high must be above :low on axis 1",
    ),
    Case(
        "joint limits lower above upper",
        ":limits ((-3.1 3.1) (-2.6 2.6))",
        ":limits ((-3.1 3.1) (2.6 -2.6))",
        "(2.6",
        "the lower 2.6 is above the upper -2.6",
    ),
    Case(
        "region off the table",
        ":high (0.7 -0.1)",
        ":high (1.7 -0.1)",
        "1.7",
        "lies outside the table",
    ),
    Case(
        "pillar off the table",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radius 0.05) (pillar w1 :center (3 0.6) :radius 0.1)",
        "3",
        "lies outside the table",
    ),
    Case(
        "pose belief off the table",
        ":mean (-0.35 0.45)",
        ":mean (-0.35 1.45)",
        "1.45",
        "p-d1's :mean (-0.35 1.45) lies outside the table",
    ),
    Case(
        "conf belief beyond the joint limits",
        "(known q-init :value (1.2 0.3))",
        "(known q-init :value (1.2 2.9))",
        "2.9",
        "lies outside the joint limits",
    ),
    Case(
        "radius of two numbers",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radius (0.05 0.05))",
        "(0.05",
        "must have shape (1,), got (2,)",
    ),
    Case(
        "table corner of three numbers",
        "(table :low (-1 -1) :high (1 1))",
        "(table :low (-1 -1 0) :high (1 1))",
        "(-1 -1 0)",
        "must have shape (2,), got (3,)",
    ),
    Case(
        "disc described twice",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radius 0.05) (disc d1 :radius 0.06)",
        "d1 :radius 0.06",
        "'d1' is described twice (first at line 16)",
    ),
    Case(
        "table described twice",
        "(table :low (-1 -1) :high (1 1))",
        "(table :low (-1 -1) :high (1 1)) (table :low (-2 -2) :high (2 2))",
        "table :low (-2",
        "(table …) is described twice",
    ),
    Case(
        "unknown keyword",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radios 0.05)",
        ":radios",
        "planar world: (disc d1 …) takes no :radios (it takes :radius)",
    ),
    Case(
        "missing keyword",
        "(disc d1 :radius 0.05)",
        "(disc d1)",
        "(disc d1)",
        "planar world: (disc d1 …) needs :radius",
    ),
    Case(
        "unknown entry",
        "(disc d1 :radius 0.05)",
        "(disc d1 :radius 0.05) (shelf s1 :low (0 0))",
        "shelf",
        "unknown entry 'shelf'",
    ),
    # language-level (checker.py): the same with `check`
    Case(
        "gaussian std negative",
        ":std (0.005 0.005)",
        ":std (0.005 -0.005)",
        "-0.005",
        ":std must not be negative",
        "check",
    ),
    Case(
        "uniform low above high",
        "(gaussian p-d1 :mean (-0.35 0.45) :std (0.005 0.005))",
        "(uniform p-d1 :low (-0.4 0.5) :high (-0.3 0.4))",
        "0.4)",
        ":high is below :low on axis 1",
        "check",
    ),
    Case(
        "noise std negative",
        "(known q-init :value (1.2 0.3))",
        "(known q-init :value (1.2 0.3)) (noise conf :std -0.1)",
        "-0.1",
        ":std must not be negative",
        "check",
    ),
    Case(
        "belief dimension",
        ":mean (-0.35 0.45)",
        ":mean (-0.35 0.45 0)",
        "(-0.35",
        ":mean has 3 number(s), the type has dimension 2",
        "check",
    ),
    Case(
        "belief keyword given twice",
        ":std (0.005 0.005)",
        ":std (0.005 0.005) :std 0.1",
        ":std 0.1",
        ":std is given twice",
        "check",
    ),
]

KITCHEN = [
    Case(
        "perception ray ratio zero",
        "  (:belief\n",
        "  (:belief (perception pose :std 0.005 :ray-ratio 0.0)\n",
        "0.0)",
        ":ray-ratio must be a number > 0",
    ),
    Case(
        "perception std negative",
        "  (:belief\n",
        "  (:belief (perception pose :std -0.005)\n",
        "-0.005",
        ":std must be a number >= 0",
    ),
    Case(
        "perception camera of two numbers",
        "  (:belief\n",
        "  (:belief (perception pose :std 0.005 :camera (0 1.2))\n",
        "(0 1.2)",
        ":camera must be three numbers",
    ),
    Case(
        "perception of a type the domain does not have",
        "  (:belief\n",
        "  (:belief (perception colour :std 0.005)\n",
        "perception colour",
        "must name a continuous type",
    ),
    Case(
        "unknown object",
        "(:world kitchen)",
        "(:world kitchen (object banana :at (1.29 0.0 0.77 0.0)))",
        "banana",
        "unknown object 'banana'",
    ),
    Case(
        "object described twice",
        "(:world kitchen)",
        "(:world kitchen (object pear :at (1.29 0.0 0.77 0.0)) (object pear :at (1.3 0 0.77 0)))",
        "pear :at (1.3",
        "'pear' is described twice",
    ),
    Case(
        "pose of three numbers",
        "(:world kitchen)",
        "(:world kitchen (object pear :at (1.29 0.0 0.77)))",
        "(1.29",
        "must have shape (4,), got (3,)",
    ),
    Case(
        "pose below the floor",
        "(:world kitchen)",
        "(:world kitchen (object pear :at (1.29 0.0 -0.77 0.0)))",
        "-0.77",
        "pear's :at (1.29 0 -0.77 0) lies outside the kitchen",
    ),
    Case(
        "pose belief outside the kitchen",
        "(known p-cup :value (-0.35 1.72 0.9 -1.5708))",
        "(known p-cup :value (-0.35 9.72 0.9 -1.5708))",
        "9.72",
        "p-cup's :value (-0.35 9.72 0.9 -1.5708) lies outside the kitchen",
    ),
    Case(
        "unknown keyword",
        "(:world kitchen)",
        "(:world kitchen (object pear :pose (1.29 0.0 0.77 0.0)))",
        ":pose",
        "takes no :pose (it takes :at)",
    ),
    Case(
        "unknown entry",
        "(:world kitchen)",
        "(:world kitchen (pear :at (1.29 0.0 0.77 0.0)))",
        "pear",
        "unknown entry 'pear' (object, robot)",
    ),
    Case(
        "unknown robot",
        "(:world kitchen)",
        "(:world kitchen (robot ur5))",
        "ur5",
        "unknown robot 'ur5' (known: panda",
    ),
    Case(
        "two robots",
        "(:world kitchen)",
        "(:world kitchen (robot panda) (robot ur5))",
        "ur5",
        "the robot is described twice",
    ),
]


def _assert_one_line_at(stderr: str, path, line: int, column: int, fragment: str) -> None:
    err = stderr.strip()
    assert "\n" not in err and "Traceback" not in err, err
    m = re.search(re.escape(str(path)) + r":(\d+):(\d+): (.*)", err)
    assert m, err
    assert (int(m.group(1)), int(m.group(2))) == (line, column), err
    assert fragment in m.group(3), err


def _run_case(tmp_path, domain, problem: str, case: Case) -> None:
    assert case.old in problem
    text = problem.replace(case.old, case.new, 1)
    start = text.index(case.new) + case.new.index(case.at)
    line = text.count("\n", 0, start) + 1
    column = start - (text.rfind("\n", 0, start) + 1) + 1
    path = tmp_path / "problem.pddl"
    path.write_text(text)
    args = [case.command, str(domain), str(path)]
    if case.command == "plan":
        args += ["--samples", "4", "--iterations", "1"]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2, result.output
    assert result.stdout == ""  # nothing planned on
    _assert_one_line_at(result.stderr, path, line, column, case.fragment)


@pytest.mark.parametrize("case", PLANAR, ids=[c.id for c in PLANAR])
def test_planar_values(tmp_path, case):
    _run_case(tmp_path, PLANAR_DOMAIN, PLANAR_PROBLEM, case)


@pytest.mark.parametrize("case", KITCHEN, ids=[c.id for c in KITCHEN])
def test_kitchen_values(tmp_path, case):
    _run_case(tmp_path, KITCHEN_DOMAIN, KITCHEN_PROBLEM, case)


def test_a_disc_of_the_problem_with_no_world_entry_is_refused_at_its_declaration(tmp_path):
    text = PLANAR_PROBLEM.replace("(disc d1 :radius 0.05)", "")
    path = tmp_path / "problem.pddl"
    path.write_text(text)
    result = CliRunner().invoke(main, ["plan", str(PLANAR_DOMAIN), str(path)])
    assert result.exit_code == 2, result.output
    declared = text.splitlines()[3]  # "  (:objects d1 - disc"
    _assert_one_line_at(result.stderr, path, 4, declared.index("d1") + 1, "disc 'd1' has no")


# ------------------------------------------------------------------ deep and huge input
DOMAIN = """\
(define (domain d)
  (:requirements :strips)
  (:predicates (clear ?b) (done))
  (:action finish
    :parameters (?b)
    :precondition {precondition}
    :effect (done)))
"""
PROBLEM = """\
(define (problem p)
  (:domain d)
  (:objects a)
  (:init (clear a))
  (:goal {goal}))
"""


def _nested(atom: str, levels: int) -> str:
    return "(and " * levels + atom + ")" * levels


def test_nesting_up_to_the_limit_plans(tmp_path):
    # (define (:goal (and … (done)))): the atom's parenthesis is at depth levels + 3
    levels = MAX_NESTING - 3
    (tmp_path / "d.pddl").write_text(DOMAIN.format(precondition=_nested("(clear ?b)", levels)))
    (tmp_path / "p.pddl").write_text(PROBLEM.format(goal=_nested("(done)", levels)))
    proc = subprocess.run(
        [sys.executable, "-m", "shycobra_cli", "plan", "d.pddl", "p.pddl"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "(finish a)" in proc.stdout


def test_a_goal_nested_thousands_deep_is_one_line_exit_2(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN.format(precondition="(clear ?b)"))
    problem = PROBLEM.format(goal=_nested("(done)", 3000))
    (tmp_path / "p.pddl").write_text(problem)
    proc = subprocess.run(
        [sys.executable, "-m", "shycobra_cli", "plan", "d.pddl", "p.pddl"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2, proc.stderr
    # (define = 1, (:goal = 2, the k-th (and = k + 2: the first too deep is and number
    # MAX_NESTING - 1, on line 5 after "  (:goal "
    column = len("  (:goal ") + len("(and ") * (MAX_NESTING - 2) + 1
    _assert_one_line_at(proc.stderr, "p.pddl", 5, column, f"deeper than {MAX_NESTING}")


def test_a_file_larger_than_the_limit_is_one_line_exit_2(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN.format(precondition="(clear ?b)"))
    padding = "; " + "x" * (MAX_FILE_BYTES) + "\n"
    (tmp_path / "p.pddl").write_text(padding + PROBLEM.format(goal="(done)"))
    result = CliRunner().invoke(main, ["check", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")])
    assert result.exit_code == 2, result.output
    _assert_one_line_at(result.stderr, tmp_path / "p.pddl", 1, 1, "larger than the limit of 10 MB")

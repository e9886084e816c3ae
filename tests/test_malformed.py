"""Bad input: exit 2, one line on stderr naming file:line:column, no traceback."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap

import pytest
from click.testing import CliRunner

from shycobra_cli.cli import main

DOMAIN = """\
(define (domain d)
  (:requirements :strips :typing)
  (:types block - object)
  (:continuous-types (pose 2))
  (:predicates (at ?b - block ?p - pose) (clear ?b - block))
  (:action move
    :parameters (?b - block ?p ?p2 - pose)
    :constraints (and (Reach ?p2))
    :precondition (and (at ?b ?p) (clear ?b))
    :effect (and (at ?b ?p2) (not (at ?b ?p)))))
"""

PROBLEM = """\
(define (problem p)
  (:domain d)
  (:objects a - block p0 - pose)
  (:init (at a p0) (clear a))
  (:goal (clear a))
  (:belief (known p0 :value (0 0))))
"""


def _break(text: str, old: str, new: str) -> str:
    assert old in text
    return text.replace(old, new, 1)


# (what is wrong, domain text, problem text or None, expected line, expected message fragment)
CASES = [
    ("unbalanced", DOMAIN[:-2], None, 10, "unexpected end of file"),
    (
        "bad token",
        _break(DOMAIN, "(:types block - object)", "(:types block - )"),
        None,
        3,
        "syntax error",
    ),
    (
        "bad character",
        _break(DOMAIN, "(clear ?b - block))", "(clear ?b - block) #)"),
        None,
        5,
        "unexpected character",
    ),
    (
        "undeclared type",
        _break(DOMAIN, "(clear ?b - block)", "(clear ?b - brick)"),
        None,
        5,
        "undeclared type 'brick'",
    ),
    (
        "predicate arity",
        _break(DOMAIN, "(clear ?b))", "(clear ?b ?b))"),
        None,
        9,
        "takes 1 argument(s), given 2",
    ),
    (
        "undeclared predicate",
        _break(DOMAIN, "(clear ?b))", "(free ?b))"),
        None,
        9,
        "undeclared predicate 'free'",
    ),
    (
        "unknown variable",
        _break(DOMAIN, "(not (at ?b ?p))", "(not (at ?c ?p))"),
        None,
        10,
        "unknown variable '?c'",
    ),
    (
        "unknown constraint parameter",
        _break(DOMAIN, "(Reach ?p2)", "(Reach ?p3)"),
        None,
        8,
        "'?p3', which is not a parameter",
    ),
    (
        "constraint names no parameter",
        _break(DOMAIN, "(Reach ?p2)", "(Reach ?b)"),
        None,
        8,
        "names no continuous parameter",
    ),
    (
        "continuous arg in symbolic slot",
        _break(DOMAIN, "(clear ?b))", "(clear ?p))"),
        None,
        9,
        "has type pose, expected block",
    ),
    (
        "forall shadows a parameter",
        _break(
            DOMAIN,
            "(and (Reach ?p2))",
            "(and (Reach ?p2) (forall (?b - block ?p - pose) (imply (at ?b ?p) (Reach ?p))))",
        ),
        None,
        8,
        "forall variable '?b' shadows a parameter of 'move'",
    ),
    (
        "duplicate action part",
        _break(DOMAIN, ":effect", ":precondition (clear ?b) :effect"),
        None,
        10,
        ":precondition twice",
    ),
    (
        "problem unknown object",
        DOMAIN,
        _break(PROBLEM, "(clear a))", "(clear b))"),
        4,
        "unknown object or constant 'b'",
    ),
    (
        "problem wrong domain",
        DOMAIN,
        _break(PROBLEM, "(:domain d)", "(:domain e)"),
        2,
        "problem is for domain 'e'",
    ),
    (
        "belief dimension",
        DOMAIN,
        _break(PROBLEM, ":value (0 0)", ":value (0 0 0)"),
        6,
        "3 number(s), the type has dimension 2",
    ),
    (
        "belief unknown kind",
        DOMAIN,
        _break(PROBLEM, "(known p0", "(wishful p0"),
        6,
        "unknown belief 'wishful'",
    ),
    (
        "missing belief",
        DOMAIN,
        _break(PROBLEM, "(:belief (known p0 :value (0 0)))", ""),
        3,
        "has no belief",
    ),
    (
        "categorical sum",
        DOMAIN,
        _break(
            PROBLEM,
            "(known p0 :value (0 0))",
            "(known p0 :value (0 0)) (categorical (clear a) 0.5 (at a p0) 0.2)",
        ),
        6,
        "sum to 1",
    ),
]


@pytest.mark.parametrize("name,domain,problem,line,fragment", CASES, ids=[c[0] for c in CASES])
def test_bad_input_exits_2_with_location(tmp_path, name, domain, problem, line, fragment):
    dom = tmp_path / "domain.pddl"
    dom.write_text(domain)
    args = ["check", str(dom)]
    if problem is not None:
        prob = tmp_path / "problem.pddl"
        prob.write_text(problem)
        args.append(str(prob))
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 2, result.output
    err = result.stderr.strip()
    assert "\n" not in err and "Traceback" not in err
    target = prob if problem is not None else dom
    m = re.search(re.escape(str(target)) + r":(\d+):(\d+): ", err)
    assert m, err
    assert int(m.group(1)) == line, err
    assert int(m.group(2)) >= 1
    assert fragment in err


def test_the_clean_domain_and_problem_pass(tmp_path):
    # with a constraint the planar world registers (GraspH takes two arguments)
    (tmp_path / "d.pddl").write_text(DOMAIN.replace("(Reach ?p2)", "(GraspH ?b ?p2)"))
    (tmp_path / "p.pddl").write_text(PROBLEM)
    result = CliRunner().invoke(main, ["check", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")])
    assert result.exit_code == 0, result.output
    assert "move" in result.stdout and "grasph" in result.stdout.lower()


def test_missing_file_is_one_line_exit_2(tmp_path):
    result = CliRunner().invoke(
        main, ["plan", str(tmp_path / "nope.pddl"), str(tmp_path / "p.pddl")]
    )
    assert result.exit_code == 2
    assert result.stderr.strip() == f"shycobra plan: error: no such file: {tmp_path / 'nope.pddl'}"


def test_bad_flag_exits_2():
    result = CliRunner().invoke(main, ["plan", "--time-limit", "-3", "a", "b"])
    assert result.exit_code == 2
    assert "--time-limit" in result.stderr


def test_console_script_reports_syntax_error_without_traceback(tmp_path):
    dom = tmp_path / "domain.pddl"
    dom.write_text(textwrap.dedent(DOMAIN).replace("(:predicates", "(:predicates )", 1))
    proc = subprocess.run(
        [sys.executable, "-m", "shycobra_cli", "check", str(dom)], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert re.match(
        rf"shycobra check: error: {re.escape(str(dom))}:5:\d+: syntax error", proc.stderr
    )


BOM = "\ufeff"


def test_a_byte_order_mark_at_the_start_of_a_file_is_not_text(tmp_path):
    # as Windows editors write UTF-8: the mark is read past, in the domain and the problem
    domain = DOMAIN.replace("(Reach ?p2)", "(GraspH ?b ?p2)")
    (tmp_path / "d.pddl").write_text(BOM + domain, encoding="utf-8")
    (tmp_path / "p.pddl").write_text(BOM + PROBLEM, encoding="utf-8")
    result = CliRunner().invoke(main, ["check", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")])
    assert result.exit_code == 0, result.output
    # and a file with one is read as the same file without it: an error's column is the same
    broken = _break(domain, "(:types block - object)", "(:types block - )")
    for name, text in (("bom.pddl", BOM + broken), ("plain.pddl", broken)):
        (tmp_path / name).write_text(text, encoding="utf-8")
    errors = [
        CliRunner().invoke(main, ["check", str(tmp_path / name)]).stderr.split(": ", 2)[-1]
        for name in ("bom.pddl", "plain.pddl")
    ]
    assert errors[0].replace("bom.pddl", "plain.pddl") == errors[1]


def test_a_byte_order_mark_anywhere_else_is_still_refused(tmp_path):
    dom = tmp_path / "domain.pddl"
    dom.write_text(_break(DOMAIN, "(:requirements", BOM + "(:requirements"), encoding="utf-8")
    result = CliRunner().invoke(main, ["check", str(dom)])
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        f"shycobra check: error: {dom}:2:3: syntax error: unexpected character '\\ufeff'"
    )
    # two marks: the first is the file's, the second a character the language has not
    dom.write_text(BOM + BOM + DOMAIN, encoding="utf-8")
    result = CliRunner().invoke(main, ["check", str(dom)])
    assert result.exit_code == 2 and f"{dom}:1:1: syntax error" in result.stderr

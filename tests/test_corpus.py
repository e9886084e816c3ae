"""The real IPC corpus: everything parses and checks; known optimal costs are met exactly."""

from __future__ import annotations

import re

import pytest
from conftest import CORPUS, corpus_files, domain_for, needs_corpus

from shycobra_cli.language import check_domain, check_problem, read
from shycobra_cli.language.syntax import Domain, Problem
from shycobra_cli.planner import PlannerConfig
from shycobra_cli.planner.symbolic import plan_skeleton
from shycobra_cli.task import load_task

pytestmark = needs_corpus


@pytest.mark.parametrize("path", corpus_files(), ids=lambda p: str(p.relative_to(CORPUS)))
def test_every_corpus_file_parses_and_checks(path):
    parsed = read(path)
    if path.name == "domain.pddl":
        assert isinstance(parsed, Domain)
        check_domain(parsed)
        assert parsed.actions, "a domain file with no action was read"
    else:
        assert isinstance(parsed, Problem)
        domain = read(domain_for(path))
        check_problem(parsed, domain)
        assert parsed.objects and (parsed.init or parsed.init_numeric)


def _manifest_costs() -> list[tuple[str, float, float]]:
    """(file, optimal cost, seconds FD took in the manifest) for every problem with a cost."""
    rows = []
    if CORPUS is None:
        return rows
    for line in (CORPUS / "MANIFEST.txt").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        cols = line.split("\t")
        if re.fullmatch(r"\d+(\.\d+)?", cols[7]):
            secs = re.search(r"([\d.]+)s\)", cols[8])
            rows.append((cols[0], float(cols[7]), float(secs.group(1)) if secs else 0.0))
    return rows


COSTS = _manifest_costs()
# Problems whose optimal search takes minutes (barman p01: 222 s in the manifest) stay out of
# the suite; they are listed by the test below so the cut is visible.
FAST = [(f, c) for f, c, secs in COSTS if secs <= 30]


def test_manifest_lists_costs_and_only_slow_ones_are_left_out():
    assert len(COSTS) >= 30
    slow = sorted(f for f, _, secs in COSTS if secs > 30)
    assert slow == ["pddl-pkg-fixtures/barman-sequential-optimal/p01.pddl"]


@pytest.mark.parametrize("file,cost", FAST, ids=[f for f, _ in FAST])
def test_optimal_plan_has_the_manifest_cost(file, cost):
    problem = CORPUS / file
    task = load_task(domain_for(problem), problem)
    result = plan_skeleton(task, PlannerConfig(mode="optimal", time_limit=60))
    assert result.status == "solved"
    assert result.skeleton.cost == cost
    # each step is an action of the domain with the right number of arguments
    for step in result.skeleton.steps:
        assert len(step.args) == len(task.domain.symbolic_parameters(step.action))


def test_corpus_files_fast_downward_cannot_plan_exit_2_with_the_reason():
    from click.testing import CliRunner

    from shycobra_cli.cli import main

    fond = CORPUS / "pddl-pkg-fixtures/blocksworld-ipc08-FOND"
    result = CliRunner().invoke(main, ["plan", str(fond / "domain.pddl"), str(fond / "p01.pddl")])
    assert result.exit_code == 2
    assert re.search(
        r"domain\.pddl:\d+:\d+: action '[\w-]+' has a non-deterministic \(oneof", result.stderr
    )
    mincut = CORPUS / "tarski-data/min_cut"
    result = CliRunner().invoke(
        main, ["plan", str(mincut / "domain.pddl"), str(mincut / "p00.pddl"), "--json"]
    )
    assert result.exit_code == 2
    assert "Fast Downward rejected the input: object fluents not supported" in result.stderr
    assert '"status": "error"' in result.stdout


def test_planner_time_limit_is_exit_3():
    from click.testing import CliRunner

    from shycobra_cli.cli import main

    barman = CORPUS / "pddl-pkg-fixtures/barman-sequential-optimal"  # 222 s to solve optimally
    args = [
        "plan",
        str(barman / "domain.pddl"),
        str(barman / "p01.pddl"),
        "--optimal",
        "--time-limit",
        "2",
    ]
    result = CliRunner().invoke(main, args)
    assert result.exit_code == 3
    assert result.stderr.strip() == "shycobra plan: error: Fast Downward hit the time limit of 2s"

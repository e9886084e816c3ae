"""The tutorial world (examples/tabletop, docs/tutorial-world.md) works as a user gets it: pip
installs it as a distribution of its own, shycobra finds it by its entry points alone, and
its problem plans (every constraint satisfied) and simulates (the goal reached, also after a
pick forced to miss). The installation is pip's real one, offline and without build isolation
(the build backend, hatchling, is in the test extra), into a directory of the test's own that
the commands get on their PYTHONPATH: nothing is installed into the environment running the
tests, and the example's directory is copied first so that a build leaves nothing in it."""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
EXAMPLE = REPO / "examples" / "tabletop"
DOMAIN = EXAMPLE / "domain.pddl"
PROBLEM = EXAMPLE / "problem.pddl"
TIMEOUT_S = 300  # a hang, not a slow machine: each command takes seconds


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """The directory pip installed the example's distribution into."""
    assert importlib.util.find_spec("hatchling"), "the build backend: pip install '.[test]'"
    root = tmp_path_factory.mktemp("tabletop")
    source = root / "source"
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    site = root / "site"
    command = [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps"]
    command += ["--no-build-isolation", "--no-index", "--target", str(site), str(source)]
    done = subprocess.run(
        command, capture_output=True, text=True, cwd=root, timeout=TIMEOUT_S, check=False
    )
    assert done.returncode == 0, done.stderr
    return site


def run(site: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    """``python -m shycobra_cli ARGS`` (``python ARGS`` when the first is ``-c``) with the
    installed example on the path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(site), env.get("PYTHONPATH")]))
    command = (
        [sys.executable, *args]
        if args[0] == "-c"
        else [sys.executable, "-m", "shycobra_cli", *args]
    )
    return subprocess.run(
        command, capture_output=True, text=True, cwd=cwd, env=env, timeout=TIMEOUT_S, check=False
    )


FIND_WORLD = """
import importlib.metadata, sys
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.worlds.contract import Executable, World
world = REGISTRY.find_world("tabletop")
(ep,) = [e for e in importlib.metadata.entry_points(group="shycobra.worlds") if e.name == "tabletop"]
print(ep.dist.name, sys.modules[world.__module__].__file__, issubclass(world, World),
      issubclass(world, Executable), sorted(REGISTRY.names("tabletop")))
"""


def test_shycobra_finds_the_installed_world_by_its_entry_point(installed, tmp_path):
    done = run(installed, "-c", FIND_WORLD, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    dist, module_file, is_world, executable, constraints = done.stdout.split(maxsplit=4)
    assert dist == "shycobra-tabletop"
    assert Path(module_file).is_relative_to(installed)  # the installed copy, not the source
    assert (is_world, executable) == ("True", "True")
    for name in ("CFree", "CFreeH", "Inside", "Kin", "Motion", "TopGrasp"):
        assert f"'{name}'" in constraints


def test_the_tutorial_problem_plans_with_every_constraint_satisfied(installed, tmp_path):
    done = run(installed, "plan", str(DOMAIN), str(PROBLEM), "--json", "--seed", "1", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    plan = json.loads(done.stdout)
    assert plan["status"] == "solved" and plan["violated"] == []
    assert [s["action"] for s in plan["steps"]] == ["pick", "place"]
    assert all(f["satisfied"] for f in plan["factors"])
    # the motion over the wall is one of them, bound and checked
    assert any(f["name"] == "CFreeH" for f in plan["factors"])
    assert tmp_path.exists() and not any(tmp_path.iterdir())  # it wrote nothing


def test_the_tutorial_problem_simulates_to_its_goal(installed, tmp_path):
    done = run(installed, "simulate", str(DOMAIN), str(PROBLEM), "--json", "--seed", "2",
               cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["success"] and report["reason"] == "goal reached"
    assert report["steps"][-1]["action"] == "place" and report["steps"][-1]["outcome"] == "ok"


def test_a_missed_pick_is_an_error_the_run_replans_from(installed, tmp_path):
    """``--fault grasp:1``: the first pick's shoulder ends 0.1 rad off and its cup misses the
    block; the robot looks, replans from what it saw, and still reaches the goal."""
    args = ["simulate", str(DOMAIN), str(PROBLEM), "--json", "--seed", "3", "--fault", "grasp:1"]
    done = run(installed, *args, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    first = report["steps"][0]
    assert (first["action"], first["outcome"]) == ("pick", "error")
    assert report["errors"] >= 1 and report["replans"] >= 1
    assert report["success"] and report["reason"] == "goal reached"


def test_a_value_the_world_cannot_use_is_one_line_at_its_place(installed, tmp_path):
    """The example's from_spec refuses a block off the table at the number, exit 2."""
    text = PROBLEM.read_text()
    assert ":at 0.342" in text
    bad = tmp_path / "off-the-table.pddl"
    bad.write_text(text.replace(":at 0.342", ":at 1.5"))
    done = run(installed, "plan", str(DOMAIN), str(bad), cwd=tmp_path)
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    row = next(i for i, t in enumerate(text.splitlines(), 1) if ":at 0.342" in t)
    assert f"{bad}:{row}:" in line and "outside the table" in line
    assert "Traceback" not in done.stderr

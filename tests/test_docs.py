"""The docs a user reads hold: every command the README and docs/ show parses as the CLI (or
the benchmark script) would take it, every file they link to exists, and every results table
they name has the bench's columns and says which commit and command made each row."""

from __future__ import annotations

import csv
import re
import shlex
import subprocess
import sys
from pathlib import Path

import click
import pytest
from conftest import CORPUS

from shycobra_cli.bench.runs import COLUMNS, LATER
from shycobra_cli.bench.summary import PAIRED_COLUMNS, SUMMARY_COLUMNS
from shycobra_cli.cli import main as cli

REPO = Path(__file__).resolve().parent.parent
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
FENCE = re.compile(r"```(?:console|bash|sh)\n(.*?)```", re.S)
INLINE = re.compile(r"`((?:shycobra |python benchmarks/|python scripts/)[^`]*)`")
# a shown command with one of these is a pattern, not a command: DOMAIN, T.pddl, S, …
PLACEHOLDER = re.compile(r"…|\bDOMAIN\b|\bPROBLEM\b|\b[A-Z]\.pddl\b|\s[A-Z]{1,2}(\s|$)|\[|\|")


def shown_commands() -> list[tuple[str, str]]:
    """(where, command) of every command in a console block, and every inline one that is
    complete (no placeholder)."""
    found = []
    for page in PAGES:
        text = page.read_text()
        name = page.relative_to(REPO).as_posix()
        for block in FENCE.findall(text):
            for line in block.splitlines():
                line = line.removeprefix("$ ").strip()
                if line.startswith(("shycobra ", "python benchmarks/", "python scripts/")):
                    found.append((name, line))
        for span in INLINE.findall(text):
            if not PLACEHOLDER.search(span):
                found.append((name, span))
    return found


COMMANDS = shown_commands()


def test_the_docs_show_commands_to_check():
    assert len(COMMANDS) > 30
    assert any(c.startswith("shycobra bench") for _, c in COMMANDS)


@pytest.mark.parametrize("where, command", COMMANDS, ids=[c for _, c in COMMANDS])
def test_a_shown_command_parses(where, command, monkeypatch):
    argv = shlex.split(command, comments=True)
    monkeypatch.chdir(REPO)
    if argv[0] == "python":
        script = REPO / argv[1]
        assert script.is_file(), f"{where}: {argv[1]} does not exist"
        # the results script validates its own flags without running; the others show help
        extra = ["--dry-run"] if script.name == "results.py" else ["--help"]
        args = argv[2:] if script.name == "results.py" else []
        done = subprocess.run(
            [sys.executable, str(script), *args, *extra],
            capture_output=True,
            text=True,
            check=False,
            timeout=120,
        )
        assert done.returncode == 0, f"{where}: {command}\n{done.stderr}"
        return
    if any(a.startswith("../shared/") for a in argv) and CORPUS is None:
        pytest.skip("../shared/pddl-corpus not found")
    ctx = click.Context(cli, info_name="shycobra")
    sub = cli.get_command(ctx, argv[1])
    assert sub is not None, f"{where}: no command {argv[1]!r}"
    if len(argv) == 2:
        return  # "`shycobra plan`" in a sentence names the command: it exists
    try:
        sub.make_context(argv[1], argv[2:], parent=ctx)  # parses, converts and checks the flags
    except click.ClickException as err:
        pytest.fail(f"{where}: {command}: {err.format_message()}")


def linked_files() -> list[tuple[str, Path]]:
    out = []
    for page in PAGES:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
            if not target.startswith(("http://", "https://")):
                out.append((page.relative_to(REPO).as_posix(), (page.parent / target).resolve()))
    return out


def test_every_linked_file_exists():
    missing = [f"{where}: {path}" for where, path in linked_files() if not path.exists()]
    assert not missing, missing


def named_results() -> list[Path]:
    names = set()
    for page in PAGES:
        names.update(re.findall(r"results/([\w.-]+\.csv)", page.read_text()))
    return sorted(REPO / "docs" / "results" / n for n in names)


def test_the_docs_name_their_results_tables():
    assert {p.stem for p in named_results()} >= {"table1-defaults", "table1-dc10", "sweep-joint"}


@pytest.mark.parametrize("path", named_results(), ids=lambda p: p.name)
def test_a_results_table_the_docs_name_has_the_bench_columns(path):
    assert path.is_file(), f"{path.name} is named in the docs but not in docs/results/"
    with path.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert rows, f"{path.name} has no rows"
    if path.name.endswith(".summary.csv"):
        assert tuple(rows[0]) == SUMMARY_COLUMNS
    elif path.name.endswith(".paired.csv"):
        assert tuple(rows[0]) == PAIRED_COLUMNS
    else:
        # the bench's columns in order; a column added since the table was run is one the
        # bench reads it without (its LATER value: the robot column, "panda")
        assert tuple(rows[0]) == tuple(c for c in COLUMNS if c in rows[0])
        assert set(COLUMNS) - set(rows[0]) <= set(LATER)
        for row in rows:  # every row says what made it
            assert row["commit"] and row["command"].startswith("shycobra bench ")


def test_every_results_table_has_its_summary_and_pairs_beside_it():
    for path in (REPO / "docs" / "results").glob("*.csv"):
        if path.name.count(".") == 1:
            for kind in ("summary", "paired"):
                assert path.with_name(f"{path.stem}.{kind}.csv").is_file(), (path.name, kind)

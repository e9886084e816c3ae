"""Where a bench row comes from: the commit of the code that ran it and the command that
asked for it, so a table in docs/results/ says what regenerates it."""

from __future__ import annotations

import shlex
import subprocess
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]


def source_commit() -> str:
    """The git commit (short) of the package's source tree — ``+dirty`` when it has
    uncommitted changes to tracked files — or of the working directory's repository when
    the package is installed from a clone; ``shycobra X.Y.Z`` when neither is a git
    checkout (an installed wheel)."""
    for where in (_PACKAGE.parent, Path.cwd()):
        commit = _git(where, "rev-parse", "--short=7", "HEAD")
        if commit:
            dirty = _git(where, "status", "--porcelain", "--untracked-files=no")
            return commit + ("+dirty" if dirty else "")
    try:
        return f"shycobra {version('shycobra')}"
    except PackageNotFoundError:
        return "unknown"


def command_line(argv: list[str] | None = None) -> str:
    """The command as a shell would take it back: ``shycobra bench …``."""
    args = sys.argv[1:] if argv is None else argv
    return shlex.join(["shycobra", *args])


def _git(where: Path, *args: str) -> str:
    try:
        proc = subprocess.run(
            ["git", "-C", str(where), *args],
            capture_output=True,
            text=True,
            check=False,
            timeout=10,
        )
    except (OSError, subprocess.TimeoutExpired):
        return ""
    return proc.stdout.strip() if proc.returncode == 0 else ""

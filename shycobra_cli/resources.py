"""Where the packaged domains and problems live, in a plain install and in a source checkout."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def data_root() -> Path:
    """The folder holding ``domains/`` and ``problems/``.

    A wheel carries them as ``shycobra_cli/_data``; a source checkout (or an editable install)
    has them beside the package at the top of the repository.
    """
    installed = _PACKAGE / "_data"
    if (installed / "domains").is_dir():
        return installed
    return _PACKAGE.parent


def domain_file(name: str) -> Path:
    return data_root() / "domains" / name / "domain.pddl"


def problem_file(domain: str, name: str) -> Path:
    return data_root() / "problems" / domain / f"{name}.pddl"

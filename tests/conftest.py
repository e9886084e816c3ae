"""Shared fixtures: the real PDDL corpus in ../shared/pddl-corpus and the packaged files."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from shycobra_cli.resources import data_root

REPO = Path(__file__).resolve().parent.parent


def corpus_root() -> Path | None:
    env = os.environ.get("SHYCOBRA_CORPUS")
    candidates = [Path(env)] if env else []
    candidates += [REPO.parent / "shared" / "pddl-corpus", REPO / "shared" / "pddl-corpus"]
    return next((c for c in candidates if (c / "MANIFEST.txt").is_file()), None)


CORPUS = corpus_root()
needs_corpus = pytest.mark.skipif(CORPUS is None, reason="../shared/pddl-corpus not found")


def corpus_files() -> list[Path]:
    return sorted(CORPUS.rglob("*.pddl")) if CORPUS else []


def domain_for(problem: Path) -> Path:
    return problem.parent / "domain.pddl"


@pytest.fixture
def planar_domain() -> Path:
    return data_root() / "domains" / "planar" / "domain.pddl"


@pytest.fixture
def planar_problems() -> Path:
    return data_root() / "problems" / "planar"

"""The Lark tree → ``syntax`` dataclasses, by concern: ``base`` (locations, names, typed
lists), ``formulas`` (terms, goals, effects), ``domain``, ``problem``, ``belief`` (beliefs and
the world section). ``Builder`` is all of them; the reader runs it."""

from __future__ import annotations

from lark import v_args

from .belief import BELIEF_KINDS, BeliefBuilder, floats, keyword_args
from .domain import DomainBuilder
from .problem import ProblemBuilder

__all__ = ["BELIEF_KINDS", "Builder", "floats", "keyword_args"]


@v_args(meta=True)
class Builder(DomainBuilder, ProblemBuilder, BeliefBuilder):
    """Builds a ``Domain`` or a ``Problem`` from the tree of one file."""

    def start(self, meta, children):
        return children[0]

"""What Fast Downward cannot plan, reported before it is called, at the offending line."""

from __future__ import annotations

from ..errors import InputError
from ..language.syntax import And, Domain, Forall, OneOf, When


def _find_oneof(effect) -> OneOf | None:
    if isinstance(effect, OneOf):
        return effect
    if isinstance(effect, And):
        for part in effect.parts:
            found = _find_oneof(part)
            if found:
                return found
    if isinstance(effect, Forall):
        return _find_oneof(effect.body)
    if isinstance(effect, When):
        return _find_oneof(effect.effect)
    return None


def require_classical(domain: Domain) -> None:
    """Raise ``InputError`` if ``domain`` has non-deterministic (FOND) effects."""
    for action in domain.actions:
        found = _find_oneof(action.effect)
        if found:
            raise InputError(
                f"action '{action.name}' has a non-deterministic (oneof …) effect; "
                "Fast Downward plans only deterministic domains",
                found.loc,
            )

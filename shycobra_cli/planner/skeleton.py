"""The plan skeleton: the symbolic plan mapped back onto the extended actions."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import PlannerFailure
from ..language.syntax import Action, Domain, TypedName


@dataclass(frozen=True)
class SkeletonStep:
    """One step: the extended action, its symbolic arguments, and the continuous parameters
    (still free) that the constraint network must bind."""

    action: Action
    args: tuple[str, ...]
    symbolic: dict[str, str]  # parameter name -> object
    continuous: tuple[TypedName, ...]

    @property
    def name(self) -> str:
        return self.action.name

    def __str__(self) -> str:
        return "(" + " ".join((self.action.name, *self.args)) + ")"


@dataclass(frozen=True)
class Skeleton:
    steps: tuple[SkeletonStep, ...]
    cost: float

    def __len__(self) -> int:
        return len(self.steps)


def skeleton_from_plan(
    domain: Domain, plan: list[tuple[str, tuple[str, ...]]], cost: float
) -> Skeleton:
    """Map the planner's ground steps back to the extended domain's actions."""
    steps = []
    for name, args in plan:
        action = domain.action(name)
        symbolic = domain.symbolic_parameters(action) if action else ()
        if action is None or len(symbolic) != len(args):
            raise PlannerFailure(
                f"planner returned step ({name} {' '.join(args)}) unknown to the domain"
            )
        steps.append(
            SkeletonStep(
                action,
                tuple(args),
                {p.name: a for p, a in zip(symbolic, args)},
                domain.continuous_parameters(action),
            )
        )
    return Skeleton(tuple(steps), cost)

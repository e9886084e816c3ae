"""The planner: projection to plain PDDL, Fast Downward, and the plan skeleton."""

from .fast_downward import PlannerConfig, PlannerResult, find_driver, run_fast_downward
from .projection import Projection, project
from .skeleton import Skeleton, SkeletonStep, skeleton_from_plan

__all__ = [
    "PlannerConfig",
    "PlannerResult",
    "Projection",
    "Skeleton",
    "SkeletonStep",
    "find_driver",
    "project",
    "run_fast_downward",
    "skeleton_from_plan",
]

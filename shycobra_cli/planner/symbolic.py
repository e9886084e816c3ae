"""Symbolic planning of a task: projection, Fast Downward, skeleton."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..deadline import Deadline
from ..language.writer import write_domain, write_problem
from ..task import Task
from .fast_downward import PlannerConfig, run_fast_downward
from .projection import Projection, project
from .skeleton import Skeleton, skeleton_from_plan
from .support import require_classical


@dataclass
class SymbolicPlan:
    status: str  # solved | unsolvable
    skeleton: Skeleton | None
    projection: Projection
    configuration: str
    timing: dict[str, float] = field(default_factory=dict)


def plan_skeleton(
    task: Task, config: PlannerConfig | None = None, deadline: Deadline | None = None
) -> SymbolicPlan:
    """Project ``task`` to plain PDDL and let Fast Downward find a plan skeleton (within
    ``config.time_limit`` and what remains of ``deadline``)."""
    config = config or PlannerConfig()
    require_classical(task.domain)
    t0 = time.perf_counter()
    projection = project(task.domain, task.problem)
    domain_text = write_domain(projection.domain)
    problem_text = write_problem(projection.problem)
    t1 = time.perf_counter()
    result = run_fast_downward(domain_text, problem_text, config, deadline)
    t2 = time.perf_counter()
    timing = {"projection": t1 - t0, "fast_downward": t2 - t1}
    if result.status != "solved":
        return SymbolicPlan(result.status, None, projection, result.configuration, timing)
    skeleton = skeleton_from_plan(task.domain, result.steps, result.cost)
    return SymbolicPlan("solved", skeleton, projection, result.configuration, timing)

"""Showing a bound plan (``shycobra plan --gui``): its steps executed in a world of their own,
with a window and without noise, from the problem's initial state — the plan as it was
bound, not a run that observes and replans (that is ``simulate``)."""

from __future__ import annotations

import numpy as np

from ..binding import BoundPlan, make_world
from ..errors import InputError
from ..plugins import REGISTRY, Registry
from ..task import Task
from ..worlds.contract import Executable
from .noise import NoiseModel
from .report import SimulationReport, StepRecord
from .watching import Viewing


def require_replayable(task: Task, registry: Registry = REGISTRY) -> None:
    """Refuse, before any planning, a problem whose world cannot execute plans."""
    spec = task.problem.world
    factory = registry.find_world(spec.name) if spec is not None else None
    if factory is None or not issubclass(factory, Executable):
        name = spec.name if spec is not None else "none"
        raise InputError(f"--gui shows a plan executing: world '{name}' cannot execute plans")


def replay(
    task: Task, plan: BoundPlan, viewing: Viewing, registry: Registry = REGISTRY
) -> SimulationReport:
    """Execute ``plan``'s steps in a new window of the problem's world, paced and framed as
    ``simulate --gui`` does, stopping at the first step whose effect does not happen; what
    each step did. The window is held open at the end as ``viewing`` says."""
    require_replayable(task, registry)
    if plan.network is None or plan.inference is None:
        raise InputError("--gui shows a bound plan: the skeleton has no continuous parameters")
    world = make_world(task, registry, gui=True)
    executor = world.executor(task, NoiseModel(0.0, 0.0), np.random.default_rng(0))
    watchers = executor.watch(viewing, None)
    report = SimulationReport()
    net, values = plan.network, plan.inference.assignment
    completed = False
    try:
        for step, binding in zip(plan.symbolic.skeleton.steps, net.step_bindings):
            step_values = {p: values[net.variables[v].name] for p, v in binding.items()}
            outcome = executor.execute(step, step_values)
            kind = "error" if not outcome.ok else ("ok" if outcome.expected else "unexpected")
            record = StepRecord(
                len(report.steps) + 1, step.name, step.args, kind, outcome.detail,
                outcome.error_kind, outcome.missed,
            )  # fmt: skip
            report.steps.append(record)
            report.errors += not outcome.ok
            for watcher in watchers:
                watcher.event("step", record)
            if not outcome.ok:
                break
        report.success = report.errors == 0
        report.reason = "the plan ran to its end" if report.success else "a step failed"
        completed = True
    finally:
        executor.restore()
        for watcher in watchers:
            watcher.finish(report if completed else None)
    return report

"""The execute-observe-replan loop (paper Algorithm 1).

Plan from the believed state (Fast Downward for the skeleton, PMPNBP for its parameters),
execute the steps one by one in the world's physics, observe, update the belief by Bayes'
rule; when a step's effect did not happen (an error) or an observation contradicts the
expected effect, replan from the believed state — a step that failed not bound the way it
failed again (execution/failures.py). Ends in success (the goal holds in the
believed state after the last step), or failure with the reason (step budget, replan budget,
time budget, no plan). The time budget bounds the run, every plan included: each plan is made
against the deadline of what remains of it (an inference cut short there ends the run, its
plan recorded with status ``timeout``), and it is checked again before every step.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .. import progress
from ..binding import BoundPlan, make_world
from ..deadline import CountedDeadline, Deadline
from ..errors import InputError, PlannerFailure
from ..language.syntax import Atom
from ..network.carry import keyed_values
from ..plugins import REGISTRY, Registry
from ..task import Task
from ..worlds.contract import Executable, World, missing_member
from .belief import Belief, ParticleSet
from .config import SimulationConfig
from .failures import FailureMemory, kept_out, rule_text
from .observing import follow_location_changes, observe, put_down
from .outcome import Executor, StepOutcome
from .replanning import plan_bound
from .report import ReplanRecord, SimulationReport, StepRecord
from .state import BelievedState, holds
from .step_check import StepViolation, step_violations
from .watching import Watcher

# ("plan", ReplanRecord) and ("step", StepRecord) as the run goes, ("end", SimulationReport)
# when it is over (before a window held open at the end is closed)
Event = Callable[[str, object], None]


@dataclass
class _Run:
    """What one simulated run carries from step to step."""

    config: SimulationConfig
    executor: Executor  # the world's executor (the true state, physics)
    state: BelievedState
    belief: Belief
    report: SimulationReport
    on_event: Event | None
    assumed: dict[int, object]  # categorical -> the fact the last plan assumed
    # (step, values, slack, involving) -> violated constraints (those over a parameter in
    # ``involving`` only, unless it is None), or None: no check
    recheck: Callable | None
    watchers: list[Watcher] = field(default_factory=list)
    watched_s: float = 0.0  # wall time the watchers took hearing the run's events
    t_start: float = field(default_factory=time.perf_counter)  # the time budget's start
    # objects the world found lying where no action of the domain can act on them (tipped
    # over: the domain's poses describe upright objects), and why the run ended on one
    tipped: set[str] = field(default_factory=set)
    stuck: str | None = None
    # the run's deadline when the budget is counted in checks (``deadline_looks``), else None
    counted: CountedDeadline | None = None
    # the last step not executed for a known violation, as (steps executed then, the step):
    # refused again with nothing executed between, the belief is what it was and every
    # binding of it failed (each plan binds ``rebind_attempts`` + 1 times): the run ends
    # (serve-meal, a pear 6 mm from the drawer's wall: 6 such replans, 65 s each)
    refused: tuple[int, str] | None = None
    # what failed steps were bound with, for the next plans to bind them otherwise
    failures: FailureMemory = field(default_factory=FailureMemory)
    # object -> the name of its last pose belief (its last ``(at obj ?p)``): what the robot
    # knew of where it stood when a step took it, for where a later step puts it down
    stood: dict[str, str] = field(default_factory=dict)

    def notify(self, kind: str, record) -> None:
        if self.on_event is not None:
            self.on_event(kind, record)
        t0 = time.perf_counter()
        for watcher in self.watchers:
            watcher.event(kind, record)
        self.watched_s += time.perf_counter() - t0

    def watching_s(self) -> float:
        """Wall time the watchers took (a window's pacing, a video's frames): not the run's."""
        return self.watched_s + self.executor.watching_s

    def deadline(self) -> Deadline | CountedDeadline:
        """The end of the run's time budget, as of now (the watchers' time is not the run's)."""
        if self.counted is not None:
            return self.counted
        spent = time.perf_counter() - self.t_start - self.watching_s()
        return Deadline.after(self.config.time_budget_s - spent)

    def out_of_time(self, where: str = "") -> None:
        """The run ends: its time budget is spent."""
        self.report.timed_out = True
        self.report.reason = f"time budget of {self.config.time_budget_s:g} s spent{where}"


def simulate(
    task: Task,
    config: SimulationConfig | None = None,
    seed: int = 0,
    on_event: Event | None = None,
    registry: Registry = REGISTRY,
    world_out: list | None = None,
) -> SimulationReport:
    """Run the task in the world's simulation from its true initial state; see the module
    docstring. Every random choice comes from ``numpy.random.default_rng(seed)``. The world
    is appended to ``world_out`` when given (for a snapshot of the end). With ``config.gui``
    the world's window shows the run (``config.viewing``); with ``config.recording`` a video
    of it is written when it ends (execution/watching.py) — neither changes its outcome."""
    config = config or SimulationConfig()
    rng = np.random.default_rng(seed)
    world = make_world(task, registry, gui=config.gui)
    if world_out is not None:
        world_out.append(world)
    name = task.problem.world.name
    if not isinstance(world, Executable):
        raise InputError(f"world '{name}' cannot execute plans (no executor)")
    executor = world.executor(task, config.noise, np.random.default_rng(rng.integers(2**32)))
    missing = missing_member(executor, Executor)
    if missing is not None:
        raise InputError(
            f"world '{name}': its executor ({type(executor).__name__}) has no '{missing}' "
            "of the Executor protocol (shycobra_cli/execution/outcome.py)"
        )
    executor.faults = list(config.faults)
    watchers = _watchers(executor, config)
    belief = Belief.from_problem(task.problem, rng)
    state = BelievedState.from_problem(task.problem)
    report = SimulationReport(seed=seed)
    assumed: dict[int, object] = {}
    run = _Run(
        config,
        executor,
        state,
        belief,
        report,
        on_event,
        assumed,
        _recheck(world, task, config, registry),
        watchers,
        counted=None if config.deadline_looks is None else CountedDeadline(config.deadline_looks),
    )
    completed = False
    try:
        _act(run, task, world, rng, registry)
        completed = True
    finally:
        report.execution_time_s = executor.seconds
        executor.restore()
        try:
            if completed:
                run.notify("end", report)
        finally:  # a video is written, a window closed, however the run ended
            for watcher in watchers:
                watcher.finish(report if completed else None)
    return report


def _act(run: _Run, task: Task, world: World, rng, registry: Registry) -> None:
    """Plan, execute, observe and replan until the run ends; its outcome in the report."""
    config, executor, state, belief, report = (
        run.config,
        run.executor,
        run.state,
        run.belief,
        run.report,
    )
    continuous = {t.name for t in task.domain.continuous_types}
    reason = "initial plan"
    earlier = None  # the last plan's binding by step, for the next plan to start from
    while True:
        if holds(task.problem.goal, state.facts):
            report.success, report.reason = True, "goal reached"
            break
        if len(report.plans) > config.max_replans:
            report.reason = f"replan budget of {config.max_replans} spent"
            break
        deadline = run.deadline()
        if deadline.expired():
            run.out_of_time()
            break
        follow_location_changes(world, belief, state, run.assumed)
        progress.stage("plan", f"plan {len(report.plans) + 1}")
        problem = state.to_problem(task.problem, belief, continuous)
        exclusions = run.failures.exclusions(world.exclusion_radius)
        try:
            plan, attempts = plan_bound(
                Task(task.domain, problem), world, config, rng, registry, deadline, earlier,
                exclusions,
            )  # fmt: skip
        except PlannerFailure:
            if not deadline.expired():
                raise
            executor.restore()
            run.out_of_time(" in Fast Downward")  # it had what remained of the budget
            break
        executor.restore()
        record = ReplanRecord(
            len(report.steps),
            reason,
            len(plan.symbolic.skeleton) if plan.symbolic.skeleton else 0,
            sum(plan.timing.values()),
            plan.status,
            tuple(f.label for f in plan.inference.violated) if plan.inference else (),
            attempts,
            plan.inference.kept if plan.inference else 0,
            _rule(plan, run.failures),
        )
        for k, v in plan.timing.items():
            report.timing[k] = report.timing.get(k, 0.0) + v
        report.plans.append(record)
        run.notify("plan", record)
        if plan.status == "timeout":
            run.out_of_time(" while planning")
            break
        if plan.status == "unsolvable":
            report.reason = "infeasible: no plan reaches the goal from the believed state"
            break
        reason, stopped = _execute(run, plan, len(report.plans), world)
        if run.stuck is not None:
            report.reason = run.stuck
            break
        earlier = None
        if config.reuse_bindings and plan.inference is not None and reason is not None:
            # the steps from the one that failed (or would have) on: the next plan's start
            earlier = keyed_values(
                plan.network, plan.symbolic.skeleton, plan.inference.assignment, stopped, True
            )
        if reason is None:  # the plan ran to its end; the goal test decides
            reason = "the plan ended before the goal held"
            continue
        if len(report.steps) >= config.max_steps:
            report.reason = f"step budget of {config.max_steps} spent"
            break


def _rule(plan: BoundPlan, failures: FailureMemory) -> str:
    """How the failed steps' exclusions changed the plan's binding, for its record."""
    if not plan.excluded or plan.inference is None:
        return ""
    value = plan.inference.assignment
    applied = [(e, kept_out(e, value[name])) for e, name in plan.excluded if name in value]
    return rule_text(applied, failures.running)


def _watchers(executor: Executor, config: SimulationConfig) -> list[Watcher]:
    """The window (when ``gui``) and the video (when ``recording``) watching the run."""
    viewing = config.viewing if config.gui else None
    if viewing is None and config.recording is None:
        return []
    return list(executor.watch(viewing, config.recording))


def _recheck(world, task: Task, config: SimulationConfig, registry: Registry):
    """(step, values) -> the step's constraints violated at those values (or None)."""
    if config.recheck_margin is None:
        return None
    name = task.problem.world.name

    def check(step, values, slack: float, involving=None) -> list[StepViolation]:
        def select(atom, types) -> bool:
            return involving is None or any(a in involving for a in atom.args)

        return step_violations(step, values, world, name, registry, select=select, slack=slack)

    return check


def _execute(run: _Run, plan: BoundPlan, plan_no: int, world: World) -> tuple[str | None, int]:
    """Run the plan's steps; the reason to replan (None when every step went as expected)
    and the (0-based) step it stopped at: the one that failed, or was not executed."""
    config, executor, state, belief, report = (
        run.config,
        run.executor,
        run.state,
        run.belief,
        run.report,
    )
    net, values = plan.network, plan.inference.assignment
    observed: set[str] = set()  # belief entries observations have changed since the plan
    # the (1-based) steps whose binding the inference left with a constraint violated
    flagged = {f.step for f in plan.inference.violated}
    for k, (step, binding) in enumerate(zip(plan.symbolic.skeleton.steps, net.step_bindings), 1):
        if len(report.steps) >= config.max_steps:
            return "step budget", k - 1
        if run.deadline().expired():
            return "time budget", k - 1
        needs = sorted(run.tipped & set(step.args))
        if needs:  # no binding can make it work: retrying it only adds errors
            run.stuck = (
                f"stuck: {step} needs {needs[0]}, which has tipped over (no action of the "
                "domain acts on a tipped object)"
            )
            return run.stuck, k - 1
        names = {p: _adopt(net.variables[v].name, state, plan_no) for p, v in binding.items()}
        step_values = {p: values[net.variables[v].name] for p, v in binding.items()}
        moved = {p: belief.continuous[n].mean for p, n in names.items() if n in observed}
        if run.recheck is not None and (moved or k in flagged):
            believed = {**step_values, **moved}
            stale = run.recheck(step, believed, config.belief_margin, moved) if moved else []
            known = run.recheck(step, step_values, config.recheck_margin) if k in flagged else []
            executor.restore()  # constraint functions move things around in the simulation
            if stale:
                return f"the belief moved before {step}: {stale[0]}", k - 1
            if known:  # a known violation is not executed (it would be no noise's error)
                if run.refused == (len(report.steps), str(step)):
                    run.stuck = (
                        f"infeasible: no binding of {step} holds from the believed state "
                        f"(refused twice, nothing executed between: {known[0]})"
                    )
                    return run.stuck, k - 1
                run.refused = (len(report.steps), str(step))
                return f"{step} is bound with {known[0]}: not executed", k - 1
        fresh = []
        for p, v in binding.items():
            var = net.variables[v]
            state.objects.setdefault(names[p], (var.type,))
            if names[p] not in belief.continuous:
                belief.continuous[names[p]] = ParticleSet(step_values[p][None].copy(), np.ones(1))
                fresh.append(names[p])
        run.stood.update((f.args[0], f.args[1]) for f in state.facts if f.predicate == "at")
        progress.step(len(report.steps) + 1, str(step))
        outcome: StepOutcome = executor.execute(step, step_values)
        env = {**step.symbolic, **names}
        identity = (step.name, tuple(step.args))
        if outcome.ok:
            run.failures.success(identity)
        else:  # the values the step chose itself, bound the way that failed
            chosen = {
                p: (net.variables[v].type, step_values[p])
                for p, v in binding.items()
                if net.variables[v].step == k
            }
            run.failures.failure(identity, chosen)
        if outcome.ok and outcome.expected:
            state.apply(step.action.effect, env)
        elif outcome.ok:
            state.apply(step.action.effect, env, only=outcome.kept)
        else:
            report.errors += 1
            state.apply(step.action.effect, env, only=outcome.kept)
            # where the world found a let-go object resting, among the problem's objects
            state.facts.update(a for a in outcome.found if set(a.args) <= state.objects.keys())
            for atom in outcome.ended:
                state.facts -= {f for f in state.facts if f.predicate == atom.predicate}
                state.facts.add(Atom(atom.predicate, tuple(env.get(a, a) for a in atom.args)))
        run.tipped |= set(outcome.tipped)
        put_down(fresh, state, belief, run.stood, executor.rng, world)
        observed |= observe(outcome, state, belief, config.noise, world, executor.rng, run.assumed)
        kind = (
            "ok" if outcome.ok and outcome.expected else ("unexpected" if outcome.ok else "error")
        )
        rec = StepRecord(
            len(report.steps) + 1, step.name, step.args, kind, outcome.detail,
            outcome.error_kind, outcome.missed,
        )  # fmt: skip
        report.steps.append(rec)
        run.notify("step", rec)
        if kind != "ok":
            return f"step {rec.index} {kind}: {outcome.detail}", k - 1
    return None, len(net.step_bindings)


def _adopt(name: str, state: BelievedState, plan_no: int) -> str:
    """The state's name for a plan variable: objects keep theirs, fresh variables get one
    that later plans' fresh variables cannot clash with."""
    return name if name in state.objects else f"{name}-r{plan_no}"

"""Binding a skeleton's continuous parameters: world, plugin checks, network, PMPNBP.

This is the library API the CLI's ``plan`` uses::

    task = load_task("domains/planar/domain.pddl", "problems/planar/two-discs.pddl")
    plan = plan_task(task, PMPNBPConfig(samples=100, iterations=10), seed=0)
    plan.inference.solved, plan.step_values()
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import baseline, progress
from .deadline import Deadline
from .errors import InputError
from .inference import InferenceResult, PMPNBPConfig, infer
from .inference.memory import MemoryBudget, estimate_memory, require_within
from .inference.specs import factor_specs
from .language.syntax import ConditionalConstraint
from .network import ConstraintNetwork, compile_network
from .network.carry import carried_over
from .network.exclusion import excluding
from .planner import PlannerConfig
from .planner.symbolic import SymbolicPlan, plan_skeleton
from .plugins import REGISTRY, Registry
from .repair import refusal_factors, with_factors, with_refusals
from .task import Task
from .worlds.contract import Validating, ValidationReport, World

# how many times a plan the physics replay refused is rebound with what it found, at most
# (``plan_task``'s ``max_repairs``); within the deadline, whichever ends first
MAX_REPAIRS = 8

# How the continuous parameters of a skeleton are bound: SHY-COBRA's PMPNBP, or the SS-Replan*
# baseline's sample-test-commit (baseline/ss_replan.py). Same signature, same result type.
ALGORITHMS = {"shycobra": infer, "ss-replan": baseline.bind}


def constraint_atoms(domain):
    """(action, constraint atom) for every constraint of the domain, conditional ones included."""
    for action in domain.actions:
        for item in action.constraints:
            yield action, item.constraint if isinstance(item, ConditionalConstraint) else item


def check_constraints(domain, world_name: str | None, registry: Registry = REGISTRY) -> None:
    """Every constraint atom names a registered function of the right arity (for the world)."""
    for _action, atom in constraint_atoms(domain):
        if world_name is None:
            specs = [s for s in registry.all_constraints() if s.name.lower() == atom.name]
            known = registry.names()
        else:
            spec = registry.find_constraint(atom.name, world_name)
            specs = [spec] if spec else []
            known = registry.names(world_name)
        where = f" in world '{world_name}'" if world_name else ""
        if not specs:
            raise InputError(
                f"unknown constraint '{atom.name}'{where}; registered: {', '.join(known) or 'none'}",
                atom.loc,
            )
        if all(len(s.arg_types) != len(atom.args) for s in specs):
            raise InputError(
                f"constraint {specs[0].signature} takes {len(specs[0].arg_types)} argument(s), "
                f"given {len(atom.args)}",
                atom.loc,
            )


def make_world(task: Task, registry: Registry = REGISTRY, gui: bool = False) -> World:
    """The world object the problem's ``(:world NAME …)`` names, built by its plugin (with a
    window when ``gui`` and the world has one)."""
    spec = task.problem.world
    if spec is None:
        raise InputError(
            f"{task.problem.file}: the domain has constraints but the problem names no (:world …)"
        )
    factory = registry.find_world(spec.name)
    if factory is None:
        raise InputError(
            f"unknown world '{spec.name}'; registered: {', '.join(sorted(registry.worlds)) or 'none'}",
            spec.loc,
        )
    if gui:
        return factory.from_spec(spec, task.problem, gui=True)
    return factory.from_spec(spec, task.problem)


@dataclass
class BoundPlan:
    symbolic: SymbolicPlan
    network: ConstraintNetwork | None = None
    inference: InferenceResult | None = None
    timing: dict[str, float] = field(default_factory=dict)
    world: World | None = None
    validation: ValidationReport | None = None  # the world's replay, where it can validate
    # the deadline passed after binding, before the bound plan could be validated
    unvalidated_at_deadline: bool = False
    excluded: list = field(default_factory=list)  # (exclusion, its variable's name) applied
    # how many times the physics replay refused the binding and it was bound again with the
    # refusal (``repair.Refusal``) as factors; the refusals, in order
    repairs: int = 0
    refusals: list = field(default_factory=list)

    @property
    def timed_out(self) -> bool:
        """The deadline cut planning short: the binding is the best found by then."""
        return self.unvalidated_at_deadline or (
            self.inference is not None and self.inference.timed_out
        )

    @property
    def status(self) -> str:
        if self.symbolic.status != "solved":
            return self.symbolic.status
        if self.timed_out:
            return "timeout"
        if self.inference is not None and not self.inference.solved:
            return "violated"
        if self.validation is not None and not self.validation.ok:
            return "invalid"
        return "solved"

    def step_values(self) -> list[dict[str, tuple[str, np.ndarray]]]:
        """Per step: continuous parameter -> (variable name, value)."""
        if self.network is None or self.inference is None:
            return [{} for _ in (self.symbolic.skeleton.steps if self.symbolic.skeleton else ())]
        out = []
        for binding in self.network.step_bindings:
            row = {}
            for param, var in binding.items():
                name = self.network.variables[var].name
                row[param] = (name, self.inference.assignment[name])
            out.append(row)
        return out


def execution_noise(task: Task, overrides: dict[str, float] | None = None) -> dict[str, np.ndarray]:
    dims = {t.name: t.dimension for t in task.domain.continuous_types}
    noise = {
        t: np.broadcast_to(np.asarray(n.std, float), (dims[t],)).copy()
        for t, n in task.problem.execution_noise().items()
    }
    for t, std in (overrides or {}).items():
        if t not in dims:
            known = ", ".join(dims) or "none"
            raise InputError(
                f"noise for unknown continuous type '{t}' (the domain's continuous types: "
                f"{known}; a world names the one joint noise moves by configuration_type)"
            )
        noise[t] = np.full(dims[t], float(std))
    return {t: v for t, v in noise.items() if np.any(v > 0)}


def plan_task(
    task: Task,
    config: PMPNBPConfig | None = None,
    seed: int = 0,
    planner: PlannerConfig | None = None,
    noise: dict[str, float] | None = None,
    registry: Registry = REGISTRY,
    bind: bool = True,
    validate: bool = True,
    world=None,
    algorithm: str = "shycobra",
    deadline: Deadline | None = None,
    earlier: dict | None = None,
    memory: MemoryBudget | None = None,
    exclusions: list | None = None,
    max_repairs: int = MAX_REPAIRS,
) -> BoundPlan:
    """Skeleton from Fast Downward, then (for a domain with continuous parameters) the network
    and PMPNBP (or ``algorithm="ss-replan"``: the sampling baseline) with
    ``numpy.random.default_rng(seed)``; worlds that can replay a plan (the kitchen) then
    validate it. ``world``: an existing world to plan in (else one is built).

    ``deadline`` bounds it all: Fast Downward has what remains of it (or ``planner``'s own
    limit, if less), the inference stops at it with the best binding so far (status
    ``timeout``), and a plan bound too late to be validated in time is not validated (status
    ``timeout`` too). Past the deadline in Fast Downward: ``PlannerFailure``. ``earlier``: an
    earlier binding by step (``network.carry.keyed_values``) PMPNBP starts the steps both
    plans share from (a replan); the sampling baseline draws afresh. ``memory``: the bound
    the binding's estimated memory must stay within (``MemoryBudgetError``, exit 2, before
    anything is allocated; None: unbounded). ``exclusions``: values failed steps must not be
    bound to again (execution/failures.py), for either algorithm: ``Unlike`` factors on their
    steps' variables (network/exclusion.py). A plan the replay
    refuses is repaired (``repair``): bound again with what physics refused, at most
    ``max_repairs`` times, within the deadline."""
    if algorithm not in ALGORITHMS:
        raise InputError(f"unknown algorithm '{algorithm}'; known: {', '.join(ALGORITHMS)}")
    world_name = task.problem.world.name if task.problem.world else None
    if bind and task.has_continuous:
        check_constraints(task.domain, world_name, registry)
    progress.stage("fast_downward")
    symbolic = plan_skeleton(task, planner, deadline)
    timing = dict(symbolic.timing)
    plan = BoundPlan(symbolic, timing=timing)
    if symbolic.status != "solved" or not bind or not task.has_continuous:
        return plan
    progress.stage("compile")
    t0 = time.perf_counter()
    world = world if world is not None else make_world(task, registry)
    plan.network = compile_network(task.domain, task.problem, symbolic.skeleton)
    if exclusions:
        plan.excluded = excluding(plan.network, symbolic.skeleton, exclusions, world)
    timing["compile"] = time.perf_counter() - t0
    plan.world = world
    start = carried_over(plan.network, symbolic.skeleton, earlier) if earlier else None
    infer(plan, task, config, seed, noise, registry, algorithm, deadline, start, memory)
    if validate and plan.status == "solved" and isinstance(world, Validating):
        if deadline is not None and deadline.expired():
            plan.unvalidated_at_deadline = True
            return plan
        progress.stage("validation")
        plan.validation = world.validate(task, plan)
        timing["validation"] = plan.validation.seconds
        repair(plan, task, config, seed, noise, registry, algorithm, deadline, max_repairs)
    return plan


def repair(
    plan: BoundPlan,
    task: Task,
    config: PMPNBPConfig | None,
    seed: int,
    noise: dict[str, float] | None,
    registry: Registry,
    algorithm: str,
    deadline: Deadline | None,
    max_repairs: int = MAX_REPAIRS,
) -> None:
    """While the physics replay refuses the plan's binding, bind it again with every refusal
    so far as a factor (``repair.Refusal``: the refused states excluded) and validate again —
    at most ``max_repairs`` times, within ``deadline``. The k-th rebinding draws from
    ``numpy.random.default_rng((seed, k))``; PMPNBP starts it from the last binding but for
    the steps refused (the sampling baseline draws afresh). A rebinding the deadline cuts
    short, or one left beyond tolerance, is no plan to keep: the last binding validated
    stays, refused (status ``invalid``) — unless it was the deadline, past which the loop
    ends."""
    deadline = deadline or Deadline()
    base = plan.network
    world_name = task.problem.world.name if task.problem.world else None
    added = None  # the validation whose refusals are in ``plan.refusals``
    while (
        plan.validation is not None
        and not plan.validation.ok
        and plan.repairs < max_repairs
        and not deadline.expired()
    ):
        if plan.validation is not added:
            found = list(plan.validation.refusals)
            if not found:
                return  # nothing the world can say of it as values to avoid
            plan.refusals.extend(found)
            added = plan.validation
        plan.repairs += 1
        kept = (plan.network, plan.inference, plan.validation)
        refused_steps = {r.step for r in plan.refusals}
        start = {
            i: np.asarray(plan.inference.assignment[v.name], float)
            for i, v in enumerate(base.variables)
            if v.step not in refused_steps and v.name in plan.inference.assignment
        }
        plan.network = with_factors(base, refusal_factors(base, plan.refusals))
        rebinding = with_refusals(registry, world_name, plan.refusals)
        progress.stage("repair")
        rng_seed = np.random.SeedSequence([seed, plan.repairs])
        infer(plan, task, config, rng_seed, noise, rebinding, algorithm, deadline, start)
        if plan.inference.timed_out or not plan.inference.solved or deadline.expired():
            plan.network, plan.inference, plan.validation = kept
            continue
        plan.validation = world_validate(plan, task)


def world_validate(plan: BoundPlan, task: Task):
    """The plan's world's physics replay of it, its seconds added to the plan's timing."""
    report = plan.world.validate(task, plan)
    plan.timing["validation"] = plan.timing.get("validation", 0.0) + report.seconds
    return report


def infer(
    plan: BoundPlan,
    task: Task,
    config: PMPNBPConfig | None = None,
    seed: int | np.random.SeedSequence = 0,
    noise: dict[str, float] | None = None,
    registry: Registry = REGISTRY,
    algorithm: str = "shycobra",
    deadline: Deadline | None = None,
    start: dict[int, np.ndarray] | None = None,
    memory: MemoryBudget | None = None,
) -> BoundPlan:
    """(Re)bind a compiled plan's network with ``numpy.random.default_rng(seed)``, stopping
    at ``deadline`` with the best binding so far: the inference's result replaces the plan's
    and its stage times add to the plan's timing (a second attempt costs what it costs).
    Refused before it allocates when its estimated memory exceeds ``memory``."""
    world_name = task.problem.world.name if task.problem.world else None
    noise_std = execution_noise(task, noise)
    if memory is not None:
        expensive = [s.expensive for s in factor_specs(plan.network, registry, world_name)]
        needs = estimate_memory(plan.network, expensive, config, noise_std, algorithm)
        require_within(needs, memory)
    progress.stage("generators" if algorithm == "shycobra" else "binding")
    result = ALGORITHMS[algorithm](
        plan.network,
        registry,
        plan.world,
        world_name,
        np.random.default_rng(seed),
        config,
        noise_std,
        deadline=deadline,
        **({"start": start} if start and algorithm == "shycobra" else {}),
    )
    for stage, seconds in result.seconds.items():
        plan.timing[stage] = plan.timing.get(stage, 0.0) + seconds
    plan.inference = result
    return plan

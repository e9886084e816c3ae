"""One plan of a run: the skeleton and its binding from the believed problem by a deadline,
bound again while the binding leaves constraints violated, the least violated kept."""

from __future__ import annotations

from ..binding import infer, plan_task
from ..deadline import Deadline
from ..plugins import Registry
from ..task import Task
from .config import SimulationConfig


def plan_bound(
    task: Task,
    world,
    config: SimulationConfig,
    rng,
    registry: Registry,
    deadline: Deadline | None = None,
    earlier: dict | None = None,
    exclusions: list | None = None,
):
    """Plan from the believed problem by ``deadline``, starting the steps it shares with the
    last plan from ``earlier`` (its binding by step), failed steps' values ``exclusions``
    excluded (execution/failures.py); a binding that leaves constraints violated is bound
    again (``rebind_attempts``, while time remains), keeping the least
    violated. The plan and how many bindings it took."""
    deadline = deadline or Deadline()
    joint = world.configuration_type()  # the type the joint noise moves
    noise = {joint: config.noise.joint_std} if config.noise.joint_std > 0 else None
    plan = plan_task(
        task,
        config.inference,
        seed=int(rng.integers(2**31)),
        planner=config.planner,
        noise=noise,
        registry=registry,
        validate=False,
        world=world,
        algorithm=config.algorithm,
        deadline=deadline,
        earlier=earlier,
        memory=config.memory,
        exclusions=exclusions,
    )
    attempts = 1
    while (
        plan.status == "violated" and attempts <= config.rebind_attempts and not deadline.expired()
    ):
        attempts += 1
        best = plan.inference
        infer(
            plan,
            task,
            config.inference,
            int(rng.integers(2**31)),
            noise,
            registry,
            config.algorithm,
            deadline,
            memory=config.memory,
        )
        if excess(plan.inference) > excess(best):
            plan.inference = best
    return plan, attempts


def excess(result) -> float:
    """How far a binding's violated constraints are beyond their tolerances, summed."""
    return sum(f.violation - f.tolerance for f in result.violated)


__all__ = ["excess", "plan_bound"]

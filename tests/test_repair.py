"""A plan the physics replay refuses is bound again with what it refused (binding.repair):
the real pipeline — Fast Downward, PMPNBP or SS-Replan*, the kitchen's PyBullet replay — on
retrieve, with the replay made to refuse a step's motion as physics refuses one (its states,
each with a ball no rebinding may come back into)."""

from __future__ import annotations

import numpy as np
import pytest
from test_deadline import Switch

from shycobra_cli.binding import plan_task
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.repair import Refusal, with_refusals
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task
from shycobra_cli.worlds.kitchen.validation import Issue, _fine_states
from shycobra_cli.worlds.kitchen.validation import validate as replay

RETRIEVE = (domain_file("kitchen"), problem_file("kitchen", "retrieve"))
PICK = 3  # retrieve's (pick-from-drawer pear drawer2): its motion is the one refused


def _motion(plan, step: int) -> tuple[np.ndarray, ...]:
    """The bound (?q0, ?t, ?q) of a step, as (1, d) arrays."""
    binding = plan.network.step_bindings[step - 1]
    values = plan.inference.assignment
    return tuple(
        np.asarray(values[plan.network.variables[binding[p]].name], float)[None]
        for p in ("?q0", "?t", "?q")
    )


class Refusing:
    """Makes a kitchen world's replay refuse step ``step``'s motion on its first ``times``
    validations, as physics refuses one: the states of its second half (the first is near
    its fixed start), each within ``radius`` in the joint-reach metric, on top of what the
    real replay finds. ``switch``, if given, is turned on at the first refusal (the time
    limit runs out there)."""

    def __init__(self, world, task, step=PICK, times=1, radius=0.02, switch=None, half=True):
        self.world, self.task, self.step, self.times = world, task, step, times
        self.radius, self.switch, self.half = radius, switch, half
        self.refused: list[Refusal] = []
        world.validate = self.validate

    def validate(self, task, plan):
        report = replay(self.world, task, plan)
        if len(self.refused) < self.times:
            states = _fine_states(*_motion(plan, self.step))[0]
            if self.half:
                states = states[len(states) // 2 :]
            refusal = Refusal(
                step=self.step,
                params=("?q0", "?t", "?q"),
                arg_types=("conf", "traj", "conf"),
                states=states,
                radius=np.full(len(states), self.radius),
                weights=self.world.arm.joint_reach(),
                trace=_fine_states,
                scale=0.003,
                reason="forced by the test",
            )
            self.refused.append(refusal)
            report.issues.append(Issue(self.step, "forced", "forced by the test", refusal))
            if self.switch is not None:
                self.switch.on = True
        return report


def _plan(algorithm="shycobra", **refusing):
    from shycobra_cli.binding import make_world

    task = load_task(*RETRIEVE)
    world = make_world(task)
    switch = refusing.pop("switch", None)
    max_repairs = refusing.pop("max_repairs", 8)
    forcing = Refusing(world, task, switch=switch, **refusing)
    plan = plan_task(
        task, seed=0, world=world, algorithm=algorithm, deadline=switch, max_repairs=max_repairs
    )
    return plan, forcing


def test_a_refusal_is_violated_exactly_inside_its_balls():
    refusal = Refusal(
        step=1,
        params=("?q",),
        arg_types=("conf",),
        states=np.array([[0.0, 0.0], [1.0, 1.0]]),
        radius=np.array([0.5, 0.1]),
        weights=np.array([1.0, 2.0]),
        trace=lambda q: q[:, None],
        scale=0.003,
        reason="test",
    )
    q = np.array([[0.0, 0.0], [0.2, 0.1], [0.3, 0.2], [1.0, 1.04], [5.0, 5.0]])
    # weighted L1 distances: 0, 0.4, 0.7 (outside 0.5), 0.08 from the second, far
    assert np.allclose(refusal.violation(q), [0.5, 0.1, 0.0, 0.02, 0.0])


@pytest.mark.parametrize("algorithm", ["shycobra", "ss-replan"])
def test_a_refused_motion_is_bound_again_out_of_the_refused_states(algorithm):
    plan, forcing = _plan(algorithm)
    refused = forcing.refused[0]
    assert plan.repairs >= 1
    assert plan.refusals[0] is refused
    assert plan.status == "solved", [str(i) for i in plan.validation.issues]
    # the binding kept passes through no state within a refused state's ball
    assert refused.violation(*_motion(plan, PICK))[0] == 0.0
    factor = next(f for f in plan.inference.factors if f.constraint == "Refused-1")
    assert factor.satisfied and factor.step == PICK
    # the refusal's constraint lives in the rebinding's registry only
    assert REGISTRY.find_constraint("Refused-1", "kitchen") is None


def test_with_no_repairs_allowed_a_refused_plan_is_invalid():
    plan, forcing = _plan(max_repairs=0)
    assert plan.repairs == 0 and len(forcing.refused) == 1
    assert plan.status == "invalid"


def test_a_refusal_at_the_time_limit_leaves_the_plan_invalid_unrepaired():
    plan, _ = _plan(switch=Switch())
    assert plan.repairs == 0
    assert plan.status == "invalid"


def test_a_refusal_no_binding_can_avoid_is_invalid_after_the_repairs_allowed():
    # the replay refuses the motion at every validation, whatever the binding
    plan, forcing = _plan(times=99, half=False, max_repairs=2)
    assert plan.repairs == 2 and len(forcing.refused) == 3
    assert plan.status == "invalid"
    # the plan reported is one the replay saw: its own refusal is in its validation
    assert any(i.refusal is not None for i in plan.validation.issues)


def test_the_rebinding_registry_adds_the_refusals_and_leaves_the_registry_alone():
    refusal = Refusal(1, ("?q",), ("conf",), np.zeros((1, 7)), np.ones(1), np.ones(7),
                      lambda q: q[:, None], 0.003, "test")  # fmt: skip
    before = dict(REGISTRY.constraints)
    rebinding = with_refusals(REGISTRY, "kitchen", [refusal])
    spec = rebinding.find_constraint("Refused-1", "kitchen")
    assert spec is not None and spec.arg_types == ("conf",) and spec.tolerance == 0.0
    assert rebinding.find_constraint("CFree", "kitchen") is not None
    assert REGISTRY.constraints == before


def test_plan_json_says_how_many_repairs_and_what_physics_refused():
    import json

    from click.testing import CliRunner

    from shycobra_cli.cli import main

    result = CliRunner().invoke(main, ["plan", *map(str, RETRIEVE), "--json"])
    out = json.loads(result.output)
    assert isinstance(out["repairs"], int) and out["repairs"] >= 0
    assert (out["repairs"] == 0) == (out["refused"] == [])  # a refusal each repair started
    # solved means the binding kept is one the replay accepted
    assert (out["status"] == "solved") == (result.exit_code == 0)
    if out["status"] == "solved":
        assert out["validation"]["ok"]


def test_a_negative_repair_count_is_a_usage_error():
    from click.testing import CliRunner

    from shycobra_cli.cli import main

    result = CliRunner().invoke(main, ["plan", *map(str, RETRIEVE), "--max-repairs", "-1"])
    assert result.exit_code == 2
    assert "--max-repairs" in result.output

"""A replan starts from what still holds: the steps two plans share are keyed alike, their
values carried into the new network, and PMPNBP starts from them."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from shycobra_cli.binding import plan_task
from shycobra_cli.inference import PMPNBPConfig
from shycobra_cli.inference.pmpnbp import _Inference
from shycobra_cli.network.carry import carried_over, keyed_values, variable_keys
from shycobra_cli.plugins import REGISTRY
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task

# the discs' believed poses inferred with the rest (robust_beliefs off): held at their most
# likely values the problem is solved from the first iteration, with or without a start
CONFIG = PMPNBPConfig(samples=60, iterations=6, robust_beliefs=False)


def _plan(problem: str, seed: int = 0, **kwargs):
    root = data_root()
    task = load_task(root / "domains/planar/domain.pddl", root / f"problems/planar/{problem}")
    return task, plan_task(task, CONFIG, seed=seed, **kwargs)


def _first_pick_broken():
    """A two-disc plan (seed 1), its values carried into its own network, and the
    configuration the first pick is bound with moved 0.3 rad off: its pick no longer holds
    (it and its neighbours are re-inferred). The plan, the carried values, that variable."""
    _, first = _plan("two-discs.pddl", seed=1)
    net = first.network
    start = carried_over(
        net,
        first.symbolic.skeleton,
        keyed_values(net, first.symbolic.skeleton, first.inference.assignment),
    )
    conf = next(i for i, v in enumerate(net.variables) if v.type == "conf" and v.belief is None)
    start[conf] = start[conf] + 0.3
    return first, start, conf


def test_every_step_parameter_is_keyed_by_action_objects_and_occurrence():
    _, plan = _plan("two-discs.pddl")
    keys = variable_keys(plan.network, plan.symbolic.skeleton)
    assert len(set(keys.values())) == len(keys)  # one key a variable
    actions = {k[0] for k in keys.values()}
    assert actions <= {s.action.name for s in plan.symbolic.skeleton.steps}
    # a parameter shared by two steps (a motion's end is the next one's start) is keyed once
    bound = sum(len(b) for b in plan.network.step_bindings)
    assert len(keys) < bound


def test_the_same_plan_carries_every_value_over_and_another_only_what_it_shares():
    _, plan = _plan("two-discs.pddl")
    earlier = keyed_values(plan.network, plan.symbolic.skeleton, plan.inference.assignment)
    again = carried_over(plan.network, plan.symbolic.skeleton, earlier)
    assert set(again) == set(variable_keys(plan.network, plan.symbolic.skeleton))
    for var, value in again.items():
        assert np.array_equal(value, plan.inference.assignment[plan.network.variables[var].name])
    _, other = _plan("pick-place.pddl")
    shared = carried_over(other.network, other.symbolic.skeleton, earlier)
    other_keys = variable_keys(other.network, other.symbolic.skeleton)
    assert len(shared) < len(other_keys)
    assert all(other_keys[v] in earlier for v in shared)


def test_pmpnbp_starts_from_an_earlier_binding():
    """Started from its own solved binding (the plan's values, keep_holding off so that every
    value is inferred again), a replan of the same problem (another seed) holds from its
    first iteration at least the joint weight of that binding: it is the elite sample, or
    the forward pass's particle is heavier still."""
    task, first = _plan("two-discs.pddl", seed=1)
    assert first.status == "solved"
    earlier = keyed_values(first.network, first.symbolic.skeleton, first.inference.assignment)
    config = replace(CONFIG, keep_holding=False)
    reused = plan_task(task, config, seed=2, earlier=earlier)
    assert reused.status == "solved"
    net, world = reused.network, reused.world
    engine = _Inference(net, REGISTRY, world, "planar", np.random.default_rng(0), config, {})
    then = [np.asarray(first.inference.assignment[v.name], float) for v in net.variables]
    assert reused.inference.history[0] >= sum(engine.joint_parts(then)) - 1e-6


def test_a_replan_keeps_every_value_that_still_holds():
    """Replanned from its own solved binding, nothing changed: every chosen value is kept as
    it was, and nothing is re-inferred."""
    _, first = _plan("two-discs.pddl", seed=1)
    earlier = keyed_values(first.network, first.symbolic.skeleton, first.inference.assignment)
    _, again = _plan("two-discs.pddl", seed=2, earlier=earlier)
    chosen = [v for v in again.network.variables if v.belief is None]
    assert again.status == "solved"
    assert again.inference.kept == len(chosen)
    for v in chosen:
        assert np.array_equal(
            again.inference.assignment[v.name], first.inference.assignment[v.name]
        )


def test_a_value_the_change_broke_is_re_inferred_with_its_neighbours_and_the_rest_kept():
    from shycobra_cli.inference.reuse import kept_values
    from shycobra_cli.plugins import REGISTRY

    first, start, conf = _first_pick_broken()
    net = first.network
    kept = kept_values(net, REGISTRY, first.world, "planar", start)
    broken = {
        a
        for f in net.factors
        if conf in f.variables
        for a in f.variables
        if net.variables[a].belief is None
    }
    assert conf not in kept and not broken & kept.keys()
    assert kept  # the second disc's steps still hold
    for i, x in kept.items():
        assert np.array_equal(x, start[i])
    earlier = keyed_values(net, first.symbolic.skeleton, first.inference.assignment)
    key = variable_keys(net, first.symbolic.skeleton)[conf]
    _, replan = _plan("two-discs.pddl", seed=2, earlier={**earlier, key: start[conf]})
    assert replan.status == "solved"
    assert 0 < replan.inference.kept < len([v for v in net.variables if v.belief is None])


def test_a_replan_starts_from_the_step_that_failed_without_that_steps_values():
    _, plan = _plan("two-discs.pddl")
    net, skeleton = plan.network, plan.symbolic.skeleton
    values = plan.inference.assignment
    whole = keyed_values(net, skeleton, values)
    later = keyed_values(net, skeleton, values, first=2, failed=True)
    failed_own = {net.variables[v].name for v in net.step_bindings[2].values()}
    # the steps from the one that failed on, counted from there, its own values left out
    assert later and len(later) < len(whole)
    assert all(k[2] == 0 or k in whole for k in later)
    kept_names = {
        net.variables[v].name for v, k in variable_keys(net, skeleton, 2).items() if k in later
    }
    assert not kept_names & failed_own
    assert kept_names <= {net.variables[v].name for b in net.step_bindings[2:] for v in b.values()}


def test_a_failed_binding_releases_the_kept_values_next_to_what_it_violated():
    """``released``: the kept values of a violated factor's variables, and of every variable
    sharing a factor with them, go back to inference; the rest stay kept, unchanged."""
    from shycobra_cli.inference.reuse import released

    _, plan = _plan("two-discs.pddl", seed=1)
    net = plan.network
    chosen = [i for i, v in enumerate(net.variables) if v.belief is None]
    kept = {i: np.asarray(plan.inference.assignment[net.variables[i].name]) for i in chosen}
    factor = next(f for f in net.factors if len(set(f.variables) & set(chosen)) >= 2)
    names = tuple(net.variables[a].name for a in factor.variables)
    out = released(net, kept, [names])
    touched = set(factor.variables)
    near = {a for f in net.factors if set(f.variables) & touched for a in f.variables}
    assert out and not (touched | near) & out.keys()
    assert set(out) == set(kept) - touched - near
    for i, x in out.items():
        assert x is kept[i]
    assert released(net, kept, []) == kept


def test_an_attempt_whose_violations_touch_no_kept_value_goes_straight_to_the_whole_network(
    monkeypatch,
):
    # releasing what a kept-values attempt violated frees nothing when no kept value shares
    # a factor with it: the next attempt would be the same one again. Three of a cook run's
    # eight kept-values attempts were, each 0.8-2.1 s
    from shycobra_cli.inference import run as inference_run
    from shycobra_cli.inference.result import FactorReport

    first, start, conf = _first_pick_broken()
    net = first.network
    factor = next(f for f in net.factors if conf in f.variables)
    names = tuple(net.variables[a].name for a in factor.variables)
    calls: list[bool] = []
    real = inference_run._infer_whole

    def attempt(*args, quit_unheld=False, **kwargs):
        calls.append(quit_unheld)
        result = real(*args, quit_unheld=quit_unheld, **kwargs)
        if quit_unheld:  # the kept-values attempt leaves the re-inferred pick violated
            result.factors.append(FactorReport("Kin", "Kin", names, factor.step, 1.0, 0.0, -1.0))
        return result

    monkeypatch.setattr(inference_run, "_infer_whole", attempt)
    result = inference_run.infer(
        net, REGISTRY, first.world, "planar", np.random.default_rng(0), CONFIG, start=start
    )
    assert calls == [True, False]  # one kept-values attempt, then the whole network
    assert result.solved and result.kept == 0

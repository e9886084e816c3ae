"""The compiler's variable unification on hand-written skeletons (paper Fig. 3)."""

from __future__ import annotations

from shycobra_cli.network import compile_network
from shycobra_cli.planner.skeleton import skeleton_from_plan
from shycobra_cli.resources import data_root
from shycobra_cli.task import load_task


def _net(problem: str, plan: list[tuple[str, tuple[str, ...]]]):
    task = load_task(
        data_root() / "domains/planar/domain.pddl", data_root() / f"problems/planar/{problem}.pddl"
    )
    skeleton = skeleton_from_plan(task.domain, plan, len(plan))
    return task, compile_network(task.domain, task.problem, skeleton)


def test_pick_place_shares_pose_grasp_and_configurations():
    _, net = _net("pick-place", [("pick", ("d1",)), ("place", ("d1", "goal"))])
    names = [v.name for v in net.variables]
    # φ0 (q-init), the initial pose o0 (p-d1), g1, φ1, τ01, then o2, φ2, τ12 — no o1
    assert names == ["q-init", "p-d1", "g1", "q1", "t1", "p2", "q2", "t2"]
    pick, place = net.step_bindings
    assert pick == {"?p": 1, "?g": 2, "?q0": 0, "?q": 3, "?t": 4}
    assert place["?g"] == pick["?g"]  # the grasp chosen at pick is the one place uses
    assert place["?q0"] == pick["?q"]  # one motion ends where the next starts
    assert place["?p"] not in pick.values()  # the placement is a fresh pose
    labels = [net.label(f) for f in net.factors]
    assert labels == [
        "motion(q-init, t1, q1)",
        "cfree(q-init, t1, q1)",
        "grasph(d1, g1)",
        "kin(d1, q1, p-d1, g1)",
        "motion(q1, t2, q2)",
        "cfreeh(d1, g1, q1, t2, q2)",
        "kin(d1, q2, p2, g1)",
        "stable(d1, p2, goal)",
    ]
    assert net.variables[1].belief is not None and net.variables[2].belief is None


def test_conditional_constraint_follows_the_replayed_state():
    # d2 is still on the table when d1 is placed (its initial pose); when d2 is placed, d1 is
    # at the pose its own placement chose
    _, net = _net(
        "two-discs",
        [
            ("pick", ("d1",)),
            ("place", ("d1", "shelf")),
            ("pick", ("d2",)),
            ("place", ("d2", "shelf")),
        ],
    )
    overlap = [net.label(f) for f in net.factors if f.constraint == "nooverlap"]
    assert overlap == ["nooverlap(d1, p2, d2, p-d2)", "nooverlap(d2, p4, d1, p2)"]
    # the pose d1 was placed at is the one checked; the picked disc is never its own obstacle
    assert all("d1, p-d1" not in lbl for lbl in overlap)


def test_other_order_unifies_other_variables():
    _, net = _net(
        "two-discs",
        [
            ("pick", ("d2",)),
            ("place", ("d2", "shelf")),
            ("pick", ("d1",)),
            ("place", ("d1", "shelf")),
        ],
    )
    steps = net.step_bindings
    assert net.variables[steps[0]["?p"]].name == "p-d2"
    assert net.variables[steps[2]["?p"]].name == "p-d1"
    assert steps[2]["?q0"] == steps[1]["?q"]
    overlap = [net.label(f) for f in net.factors if f.constraint == "nooverlap"]
    assert overlap == ["nooverlap(d2, p2, d1, p-d1)", "nooverlap(d1, p4, d2, p2)"]


def test_dot_export_has_every_variable_and_edge():
    _, net = _net("pick-place", [("pick", ("d1",)), ("place", ("d1", "goal"))])
    dot = net.to_dot()
    assert dot.startswith("graph constraint_network {")
    assert dot.count("shape=ellipse") == len(net.variables)
    assert dot.count("shape=box") == len(net.factors)
    assert dot.count(" -- ") == sum(len(f.variables) for f in net.factors)


def test_fresh_variable_names_stay_unique_past_step_ten():
    # step 1's ?q2 and step 21's ?q were both "q21" once, and one overwrote the other in every
    # name-keyed result; the kitchen's drawer actions choose ?q and ?q2 at every step
    task = load_task(
        data_root() / "domains/kitchen/domain.pddl",
        data_root() / "problems/kitchen/retrieve.pddl",
    )
    plan = [("open-drawer", ("drawer1",)), ("close-drawer", ("drawer1",))] * 11
    net = compile_network(task.domain, task.problem, skeleton_from_plan(task.domain, plan, 22))
    names = [v.name for v in net.variables]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
    by_step = {(v.step, v.origin.split()[-1]): v.name for v in net.variables if v.step >= 0}
    assert by_step[(1, "?q2")] != by_step[(21, "?q")]

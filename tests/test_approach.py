"""A pick's approach is driven in physics: a hand that lands off the object's axis by more
than the fingers' clearance puts a finger on it, and the pick fails. So are a handle's grip
and a button's press: the fingers must close on the bar, a fingertip must touch the top."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.execution.noise import NoiseModel
from shycobra_cli.execution.outcome import ErrorKind
from shycobra_cli.execution.watching import Watcher
from shycobra_cli.worlds.kitchen.approach import approach_into, approach_start
from shycobra_cli.worlds.kitchen.capture import HandRegion
from shycobra_cli.worlds.kitchen.execution import KitchenExecutor
from shycobra_cli.worlds.kitchen.geometry import axis_angle_matrix, matrix_from_quaternion
from shycobra_cli.worlds.kitchen.validation import pick_miss
from shycobra_cli.worlds.kitchen.world import KitchenWorld
from shycobra_cli.worlds.robots.registry import robot

PEAR = (0.42, -1.72, 0.9, 0.0)  # on the stove's counter
GRASP = np.array([[0.0, 0.065]])


class _Phases(Watcher):
    """The physics phases an executor ran."""

    def __init__(self) -> None:
        self.seen: list[str] = []

    def physics(self, phase: str, index: int, count: int) -> None:
        if index == 0:
            self.seen.append(phase)


def _pick(off: float, phases: Watcher | None = None, before=None):
    """The pick of the pear with the hand's target ``off`` m along the closing axis, from
    the hand backed off 8 cm up its approach axis (``before(executor)`` first, if given);
    the outcome, the world, the target, the executor."""
    world = KitchenWorld.create(poses={"pear": PEAR})
    world.at_station("stove")
    position, rotation = world.arm.tcp_targets("pear", np.array([PEAR]), GRASP)
    target = position + off * rotation[:, :, 1]  # the fingers close along the hand's y
    rng = np.random.default_rng(1)
    q, err = world.arm.inverse(target, rotation, "stove", rng, restarts=8)
    into = approach_into(world.arm, "stove", rng, q[0])
    assert err[0] < 0.004 and into is not None
    back, path = into
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, back.copy(), "stove")
    executor.restore(save=True)
    executor.watchers += [phases] if phases is not None else []
    if before is not None:
        before(executor)
    outcome = executor._grasp("pear", path)
    return outcome, world, target[0], executor


def test_the_nominal_pick_holds_and_the_arm_ends_where_physics_drove_it():
    outcome, world, target, executor = _pick(0.0)
    assert outcome.ok and executor.held[0] == "pear"
    # the fingers closed where the drive got the hand: at the target, within 2 mm
    hand, _ = world.robot.tcp_pose(executor.q)
    assert np.linalg.norm(hand - target) < 0.002


@pytest.mark.parametrize("off", [0.015, -0.015])
def test_a_hand_15_mm_off_along_the_closing_axis_lands_a_finger_on_the_pear(off):
    outcome, world, target, executor = _pick(off)
    assert not outcome.ok and outcome.expected and executor.held is None
    assert "grasp missed pear" in outcome.detail and outcome.error is ErrorKind.GRASP
    # the robot looks at the pear it touched; the reflex stopped the finger on its top, which
    # moves it by under a millimetre, so the look adds to what it believed
    assert [o.disturbed for o in outcome.observations] == [False]
    assert np.linalg.norm(world.object_pose("pear")[:2] - np.array(PEAR[:2])) < 0.002
    # the finger landed on the pear's top and stopped the arm above its target (set there
    # kinematically, the hand had the pear shoved out between its fingers, and held it)
    hand, _ = world.robot.tcp_pose(executor.q)
    assert hand[2] - target[2] > 0.02


@pytest.mark.parametrize("off", [0.005, -0.005])
def test_a_pick_the_reflex_stopped_does_not_close_the_fingers(off):
    """5 mm off, a finger lands on the pear's top edge and the collision reflex stops the
    approach 3 cm short: the pick has missed there, as a real pick's program stops at a
    reflex. Before, the fingers closed on the pear's top; in a saucepan one such pinch
    lifted the pear tilted 91° in the hand and counted as held (simulate seed 0)."""
    phases = _Phases()
    outcome, world, target, executor = _pick(off, phases)
    assert not outcome.ok and executor.held is None
    assert "the approach stopped" in outcome.detail and "short" in outcome.detail
    assert "grasp" not in phases.seen and "lift" not in phases.seen
    assert phases.seen[0] == "approach"
    # pressed from above, the pear did not move: the look adds to the belief
    assert np.linalg.norm(world.object_pose("pear")[:2] - np.array(PEAR[:2])) < 0.002
    assert [o.disturbed for o in outcome.observations] == [False]
    hand, _ = world.robot.tcp_pose(executor.q)
    assert hand[2] - target[2] > 0.02
    nominal = _Phases()  # the nominal pick closes and lifts
    assert _pick(0.0, nominal)[0].ok and {"grasp", "lift"} <= set(nominal.seen)


@pytest.mark.parametrize("axis, holds", [(0, True), (1, False)])
def test_the_replay_measures_a_turned_picks_offset_along_the_hands_own_axes(axis, holds):
    """The hand turned 90° about its approach axis from the grasp (free on a round body) and
    18 mm off along one of its own axes: along its pads (x) physics holds the pear and the
    replay's check agrees; along its closing axis (y) a pad lands on the pear and both say
    it misses. Before, the replay measured along the grasp's axes, and read the held pick
    as 13 mm outside the capture region (serve-meal seed 0)."""
    world = KitchenWorld.create(poses={"pear": PEAR})
    world.at_station("stove")
    position, rotation = world.arm.tcp_targets("pear", np.array([PEAR]), GRASP)
    turned = rotation @ axis_angle_matrix(np.array([0.0, 0.0, 1.0]), np.pi / 2)
    target = position + 0.018 * turned[:, :, axis]
    rng = np.random.default_rng(1)
    q, err = world.arm.inverse(target, turned, "stove", rng, restarts=8)
    into = approach_into(world.arm, "stove", rng, q[0])
    assert err[0] < 0.004 and into is not None
    assert (pick_miss(world, "pear", q[0], GRASP[0]) == "") == holds
    back, path = into
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, back.copy(), "stove")
    executor.restore(save=True)
    assert executor._grasp("pear", path).ok == holds


def test_the_approach_is_the_last_8_cm_of_the_hands_travel():
    hand = np.column_stack([np.zeros(11), np.zeros(11), np.linspace(0.3, 0.0, 11)])  # 3 cm steps
    assert approach_start(hand, 0.08) == 7  # 9 cm from the end; the next state is 6 cm away
    assert approach_start(hand, 0.5) == 0  # a path shorter than the approach: all of it


def _reach(world: KitchenWorld, station: str, target, offset, step):
    """The executor's ``step`` (a method name) run with the hand sent to ``target`` (a fixed
    (position, quaternion)) moved by ``offset`` (m, in the hand's frame), approaching from
    8 cm back along its approach axis; the outcome and the executor."""
    world.at_station(station)
    position, quaternion = target
    rotation = matrix_from_quaternion(quaternion)
    rng = np.random.default_rng(1)
    goal = (position + rotation @ np.asarray(offset))[None]
    q, err = world.arm.inverse(goal, rotation[None], station, rng, restarts=8)
    into = approach_into(world.arm, station, rng, q[0])
    assert err[0] < 0.002 and into is not None
    back, path = into
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.0), rng, back.copy(), station)
    executor.restore(save=True)
    return step(executor, path), executor


def _grip(off):
    world = KitchenWorld.create()
    closed, _ = world.handle_targets("drawer2")
    return _reach(world, "cabinet", closed, off, lambda ex, p: ex._grip_handle("drawer2", p))


def test_a_handle_gripped_where_it_was_sent_takes_with_both_fingers_on_the_bar():
    outcome, executor = _grip((0.0, 0.0, 0.0))
    assert outcome.ok and all(executor._fingers_on_bar("drawer2"))


@pytest.mark.parametrize("off", [(0.0, 0.016, 0.0), (0.0, -0.016, 0.0), (0.0, 0.0, -0.022)])
def test_a_hand_off_the_bar_misses_the_handle(off):
    # 16 mm along the closing axis: the fingers close to a line above (below) the 2 cm bar,
    # which does not move, so one finger only reaches it; 22 mm out along the approach:
    # the fingertips (9.5 mm beyond the grasp point, sent 10 mm into the bar) close in front
    outcome, executor = _grip(off)
    assert not outcome.ok and outcome.expected and "missed the handle of drawer2" in outcome.detail
    assert not all(executor._fingers_on_bar("drawer2"))


def test_a_hand_far_along_the_bar_or_deep_still_grips_it():
    # along the bar the pads hold to its ends (5 cm each way); further in, the palm meets the
    # bar's end and the guarded move stops there with the bar between the fingers
    for off in [(0.04, 0.0, 0.0), (-0.04, 0.0, 0.0), (0.0, 0.0, 0.03)]:
        outcome, _ = _grip(off)
        assert outcome.ok, off


def _press(off):
    world = KitchenWorld.create()
    target = world.button_target("tap")
    return _reach(world, "sink", target, off, lambda ex, p: ex._press("tap", p))


def test_a_press_sent_to_the_buttons_top_touches_it_and_a_high_one_does_not():
    outcome, _ = _press((0.0, 0.0, 0.0))
    assert outcome.ok
    # the hand points down: its z is the world's -z; 14 mm short, the fingertips stop above
    outcome, _ = _press((0.0, 0.0, -0.014))
    assert not outcome.ok and "pressed nothing" in outcome.detail
    # beside the 4 cm button by 4 cm: nothing under the fingertips
    outcome, _ = _press((0.04, 0.0, 0.0))
    assert not outcome.ok


def test_the_fixture_regions_follow_the_bar_and_the_button():
    gripper = robot("panda").gripper
    region = HandRegion.of_handle((0.06, 0.10, 0.02), gripper)
    # the closing axis is the bar's half-thickness, the tightest: the centred margin
    assert region.centred == pytest.approx(0.01)
    m = region.margin(np.array([[0.0, 0.0, 0.0], [0.0, 0.012, 0.0], [0.05, 0.0, 0.0]]))
    assert m[0] == pytest.approx(0.01) and m[1] == pytest.approx(-0.002)
    assert m[2] == pytest.approx(0.0085)  # the pad's edge 8.5 mm from the bar's end
    button = HandRegion.of_button(KitchenWorld.create().scene.buttons["tap"], gripper)
    assert button.margin(np.array([[0.0, 0.0, -0.0095]]))[0] == pytest.approx(0.0)


def test_grip_lets_the_hand_twist_about_its_approach_axis_and_tilt_a_little():
    # physics holds the pear with the hand turned 0.4 rad about its approach axis and tilted
    # 0.1 rad (benchmarks/capture.py): Grip scores the twist nothing, the tilt by its share
    # of 0.1 rad, and a tilt past it as outside the region
    from shycobra_cli.plugins import REGISTRY

    world = KitchenWorld.create(poses={"pear": PEAR})
    world.at_station("stove")
    grip = REGISTRY.find_constraint("Grip", "kitchen")
    position, rotation = world.arm.tcp_targets("pear", np.array([PEAR]), GRASP)
    rng = np.random.default_rng(3)
    values = {}
    for name, turn in [
        ("twist", (2, 0.3)),
        ("tilt", (0, 0.05)),
        ("far", (0, 0.15)),
    ]:
        turned = rotation @ axis_angle_matrix(np.eye(3)[turn[0]], turn[1])
        q, err = world.arm.inverse(position, turned, "stove", rng, restarts=8)
        assert err[0] < 0.001, name
        values[name] = float(grip.function(world, "stove", "pear", q, np.array([PEAR]), GRASP)[0])
    assert values["twist"] < 0.0005
    assert values["tilt"] == pytest.approx(0.002, abs=0.0005)  # half the allowance: 2 of 4 mm
    assert values["far"] > grip.tolerance


def test_the_approach_constraint_sees_the_spout_over_the_basin_where_physics_does():
    """Approach checks the way the executor drives into a pick (pre-grasp 8 cm up the hand's
    axis, then straight in): under the tap's spout the wrist meets it (simulate seed 0: 22 mm)
    though the trajectory to the grasp is clear. Every approach PyBullet finds more than 1 cm
    deep the constraint rejects; some it accepts, some it rejects."""
    from shycobra_cli.plugins import REGISTRY
    from shycobra_cli.worlds.kitchen.geometry import container_floor

    world = KitchenWorld.create()
    world.at_station("sink")
    low, high, z = container_floor(world.scene.containers["basin"])
    rng = np.random.default_rng(0)
    n = 20
    p = np.c_[rng.uniform(low + 0.05, high - 0.05, (n, 2)), np.full(n, z), rng.uniform(-3, 3, n)]
    g = np.c_[rng.uniform(-np.pi, np.pi, n), np.full(n, 0.065)]
    q, err = world.arm.inverse(*world.arm.tcp_targets("pear", p, g), "sink", rng, restarts=4)
    spec = REGISTRY.find_constraint("Approach", "kitchen")
    model = spec.function(world, "sink", q)
    accepted = rejected = 0
    for i in np.flatnonzero(err < 0.004):
        into = approach_into(world.arm, "sink", np.random.default_rng(1), q[i])
        if into is None:
            continue
        physics = max(world.penetration_at(s) for s in into[1])
        if physics > 0.01:
            assert model[i] > spec.tolerance
        accepted += model[i] <= spec.tolerance
        rejected += model[i] > spec.tolerance
    assert accepted and rejected


def test_a_pick_that_holds_the_pear_tilted_puts_it_back_down_and_has_missed():
    """Held beyond the capture region's tilt (PICK_TILT, 0.1 rad) an object is held as no
    grasp has it and no plan sees it: the pick has missed, and the hand lowers it back to
    where it was taken before the fingers open (let go from the lift's 3 cm, a cup held 31°
    tilted fell on its side). The pear is turned 0.35 rad about the closing axis, between
    the pads, once the lift has raised it."""
    from shycobra_cli.worlds.kitchen.geometry import quaternion_from_matrix

    def tilt_in_hand(executor):
        lift = executor._lift

        def tilted(moving):
            hand, lifted, raised = lift(moving)
            w, height = executor.world, executor.world.movable("pear").height
            frame = w.object_frame("pear")
            centre = frame.position + frame.rotation[:, 2] * height / 2
            rotation = axis_angle_matrix(hand.rotation[:, 1], 0.35) @ frame.rotation
            bottom = centre - rotation[:, 2] * height / 2
            w.place_object("pear", bottom, quaternion_from_matrix(rotation))
            return hand, lifted, raised

        executor._lift = tilted

    phases = _Phases()
    outcome, world, _, executor = _pick(0.0, phases, before=tilt_in_hand)
    assert not outcome.ok and executor.held is None and outcome.error is ErrorKind.GRASP
    assert "tilted in the hand" in outcome.detail and outcome.tipped == ()
    assert phases.seen.index("lower") > phases.seen.index("lift")
    # back where it was taken (its bottom within its radius: the turn alone moved it 15 mm),
    # standing on the counter
    pose, radius = world.object_pose("pear"), world.movable("pear").radius
    assert np.linalg.norm(pose[:2] - np.array(PEAR[:2])) < radius
    assert abs(pose[2] - PEAR[2]) < 0.005
    frame = world.object_frame("pear")
    assert np.arccos(np.clip(frame.rotation[2, 2], -1, 1)) < 0.1
    untouched = _pick(0.0)[0]  # the same pick, not turned, holds
    assert untouched.ok


def test_a_miss_that_leaves_the_pear_on_its_side_says_it_tipped_over():
    """Past its tipping angle (atan(2r/h): 38° for the pear) an object rests on its side and
    no action of the domain picks it up: the miss's report says so. One standing still is
    not reported tipped."""
    from shycobra_cli.worlds.kitchen.geometry import axis_angle_matrix, quaternion_from_matrix

    outcome, world, _, executor = _pick(0.015)  # a miss, the pear left standing
    assert not outcome.ok and "tipped" not in outcome.detail and outcome.tipped == ()
    lying = quaternion_from_matrix(axis_angle_matrix(np.array([1.0, 0.0, 0.0]), np.pi / 2))
    world.place_object("pear", (PEAR[0], PEAR[1], PEAR[2] + 0.035), lying)
    assert "pear tipped over (90°)" in executor._tipped("pear")
    again = executor._dropped("pear", "a test", {"pear"})
    # ... and names it: the simulation loop ends the run at the next step that needs it
    assert "pear tipped over" in again.detail and again.tipped == ("pear",)


def test_a_pre_grasp_on_another_ik_branch_is_no_pre_grasp():
    # close-drawer's grip at drawer2, near the joint limits (a cook bench
    # problem): IK for the hand 8 cm back lands on other branches, 3-6 rad away, and the
    # executor's line in from there swung the arm through itself, seven hits in a row
    world = KitchenWorld.create()
    q = np.array([[2.9671, 1.4502, -2.5878, -3.1287, 2.6975, 2.9415, -2.9392]])
    position, rotation = world.arm.tcp(q, "cabinet")
    back = position - 0.08 * rotation[:, :, 2]
    elsewhere = 0
    for seed in range(6):
        pre, found = world.arm.backed_off(q, 0.08, "cabinet", np.random.default_rng(seed))
        turn = np.max(np.abs(pre - q))
        reached = np.linalg.norm(world.arm.tcp(pre, "cabinet")[0] - back) < 0.01
        assert not found[0] or turn <= np.pi / 2
        elsewhere += bool(reached and turn > np.pi / 2)
    assert elsewhere  # the rule is what refuses them


def test_a_pick_or_placement_without_a_pre_grasp_posture_is_rejected():
    """Where the hand cannot be backed 8 cm up its approach axis (no pre-grasp posture on
    q's IK branch), the executor drives the trajectory's own last part in instead: it may
    come at its target sideways, which no collision check sees (the target is no obstacle:
    a placement drove the pear into the tray's rim, a pick swept the fingers into the pear
    on the tray), so ApproachH and Approach reject it (the cap). Where a pre-grasp posture
    exists both measure the same way in."""
    from shycobra_cli.plugins import REGISTRY
    from shycobra_cli.worlds.kitchen.collisions import PENETRATION_CAP

    world = KitchenWorld.create()
    rng = np.random.default_rng(3)
    q = rng.uniform(world.arm.lower, world.arm.upper, (300, 7))
    q = q[world.arm.penetration(q, "stove") == 0.0]
    # as the checks find pre-grasps: the same restarts for every posture
    rng0 = np.random.default_rng(0)
    _, found = world.arm.backed_off(q, 0.08, "stove", rng0, shared_restarts=True)
    assert found.any() and (~found).any()
    g = np.tile([0.0, 0.065], (len(q), 1))
    held = REGISTRY.find_constraint("ApproachH", "kitchen").function(world, "stove", "pear", g, q)
    free = REGISTRY.find_constraint("Approach", "kitchen").function(world, "stove", q)
    assert np.all(held[~found] == PENETRATION_CAP) and np.all(free[~found] == PENETRATION_CAP)
    assert np.any(held[found] < PENETRATION_CAP)


def test_the_approach_is_planned_for_the_commanded_posture_and_moved_by_the_noise():
    """The executor drives a pick in from the pre-grasp posture the plan's Approach check
    found for the posture it commands, and the noise moves the whole motion: at a posture by joint 1's limit, IK finds no pre-grasp posture for most
    noisy copies of it, yet every noisy pick is driven in from the commanded pre-grasp,
    moved by its noise, and ends where the noise put the arm."""
    world = KitchenWorld.create(poses={"pear": PEAR})
    world.at_station("stove")
    q = np.array([2.77, -0.65, -1.33, -1.41, -0.65, 1.3, -1.29])
    rng = np.random.default_rng(7)
    pre, _ = approach_into(world.arm, "stove", np.random.default_rng(0), q, shared_restarts=True)
    executor = KitchenExecutor(world, NoiseModel(0.0, 0.003), rng, pre.copy(), "stove")
    executor.restore(save=True)
    lost = 0
    for _ in range(10):
        end = q + 0.003 * rng.standard_normal(7)
        lost += approach_into(world.arm, "stove", rng, end) is None
        executor.q = pre.copy()
        _, path = executor._move(np.zeros(0), end, driven=True, commanded=q)
        np.testing.assert_allclose(executor.route[-1], pre + (end - q), atol=1e-9)
        np.testing.assert_allclose(path[-1], end, atol=1e-9)
    assert lost >= 5  # the premise: the noisy posture's own pre-grasp is mostly not found

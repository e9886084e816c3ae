"""The batched robot model against PyBullet, the oracle: forward kinematics from the URDF,
the sphere model's coverage, penetration depths at every kitchen station (random
configurations and random paths, with and without a held object), and batched IK."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.worlds.kitchen.agreement import measure
from shycobra_cli.worlds.kitchen.bullet import pb
from shycobra_cli.worlds.kitchen.world import KitchenWorld
from shycobra_cli.worlds.robots.collision import Boxes
from shycobra_cli.worlds.robots.ik import pose_error
from shycobra_cli.worlds.robots.registry import robot

PANDA = robot("panda")
HOME, TCP, ARM, OPEN = PANDA.home, PANDA.tcp_link, PANDA.arm_joints, PANDA.gripper.open
FINGERS = list(PANDA.gripper_joints)


@pytest.fixture(scope="module")
def world():
    return KitchenWorld.create()


def _pybullet_frames(world, q):
    robot = world.robot
    robot.set_arm(q)
    robot.set_fingers(OPEN)
    out = []
    for link in range(pb.getNumJoints(robot.body, physicsClientId=world.client)):
        state = pb.getLinkState(
            robot.body, link, computeForwardKinematics=True, physicsClientId=world.client
        )
        rotation = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        out.append((np.array(state[4]), rotation))
    return out


def test_forward_kinematics_equals_pybullet_link_states(world):
    rng = np.random.default_rng(0)
    q = rng.uniform(world.arm.lower, world.arm.upper, (50, 7))
    world.at_station("start")
    frames = world.arm.chain.forward(q)
    r, t = world.arm.to_root("start")
    worst = 0.0
    for i, qi in enumerate(q):
        for link, (position, rotation) in enumerate(_pybullet_frames(world, qi)):
            ours_p = (frames.position[i, link] - t) @ r
            ours_r = r.T @ frames.rotation[i, link]
            worst = max(worst, np.abs(ours_p - position).max(), np.abs(ours_r - rotation).max())
    assert worst < 1e-6


def test_hand_pose_at_every_station_equals_pybullet(world):
    rng = np.random.default_rng(1)
    q = rng.uniform(world.arm.lower, world.arm.upper, (20, 7))
    for station in world.scene.stations:
        world.at_station(station)
        position, rotation = world.arm.tcp(q, station)
        for i, qi in enumerate(q):
            p, quaternion = world.robot.tcp_pose(qi)
            r = np.array(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
            assert np.allclose(position[i], p, atol=1e-6)
            assert np.allclose(rotation[i], r, atol=1e-6)


def test_limits_are_read_from_the_urdf(world):
    assert np.allclose(world.arm.lower, world.robot.lower)
    assert np.allclose(world.arm.upper, world.robot.upper)
    assert world.arm.chain.description.joints[ARM[3]].upper == 0.0
    assert FINGERS == [9, 10]


def test_spheres_cover_every_collision_mesh_vertex_in_pybullet(world):
    """Each link's collision hull vertices, placed by PyBullet, lie inside the spheres the
    batched model places for that link (a wrong frame or a thin fit fails here)."""
    rng = np.random.default_rng(2)
    arm, robot = world.arm, world.robot
    model = arm.model
    world.at_station("start")
    for qi in rng.uniform(arm.lower, arm.upper, (5, 7)):
        robot.set_arm(qi)
        robot.set_fingers(OPEN)
        centres = model.spheres.place(arm.chain.forward(qi[None]))[0]
        r, t = arm.to_root("start")
        for link in range(-1, 11):
            data = pb.getCollisionShapeData(robot.body, link, physicsClientId=world.client)
            if not data or data[0][2] != pb.GEOM_MESH:
                continue
            vertices = np.array(pb.getMeshData(robot.body, link, physicsClientId=world.client)[1])
            # PyBullet gives the vertices in the link's inertial frame (the base's pose, a
            # link state's first two entries), not in the URDF link frame the model uses
            if link < 0:
                pos, orn = pb.getBasePositionAndOrientation(
                    robot.body, physicsClientId=world.client
                )
            else:
                state = pb.getLinkState(robot.body, link, physicsClientId=world.client)
                pos, orn = state[0], state[1]
            rot = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
            world_v = vertices @ rot.T + pos
            root_v = world_v @ r.T + t
            mine = model.spheres.link == link
            d = np.linalg.norm(root_v[:, None] - centres[mine][None], axis=-1)
            inside = np.any(d <= model.spheres.radius[mine][None] + 1e-4, axis=1)
            assert inside.all(), f"link {link}: {np.sum(~inside)} vertices outside"


@pytest.mark.parametrize("held", [None, "pear", "tray"])
def test_batched_depths_agree_with_pybullet_at_every_station(world, held):
    """≥ 5000 random configurations per station state (every station, the cabinet's drawer
    states): false-free (model clear, PyBullet > 2 mm) ≤ 0.5 %, false-collision ≤ 5 %. The
    held tray is a cloud of points 7 mm apart over 30 cm: a drawer's 1 cm wall through its
    floor can pass between them (0.8 % at the cabinet, where no task carries the tray, when
    its floor was sampled 3 cm apart), so for it 0.5 % must hold over all stations, 1 % at
    each."""
    rng = np.random.default_rng(3)
    configs = 5000 if held is None else 1000
    found = measure(world, rng, configs, held=held)
    for a in found:
        assert a.colliding > 0  # random postures do hit things: the check is not vacuous
        assert a.false_free_rate <= (0.01 if held == "tray" else 0.005), a
        assert a.false_collision_rate <= 0.05, a
    assert sum(a.false_free for a in found) <= 0.005 * sum(a.checked for a in found)


@pytest.mark.parametrize("held", [None, "pear", "cup"])
def test_batched_paths_agree_with_pybullet(world, held):
    rng = np.random.default_rng(4)
    for a in measure(world, rng, 1200, held=held, path_states=12):
        assert a.false_free_rate <= 0.005, a
        assert a.false_collision_rate <= 0.05, a


def test_a_path_is_as_deep_as_its_deepest_state(world):
    rng = np.random.default_rng(5)
    paths = rng.uniform(world.arm.lower, world.arm.upper, (30, 6, 7))
    per_state = world.arm.penetration(paths.reshape(-1, 7), "stove").reshape(30, 6)
    assert np.allclose(world.arm.penetration(paths, "stove"), per_state.max(axis=1))
    capped = world.arm.penetration(paths, "stove", cap=1e-9)  # stops at its first hit
    deep = per_state.max(axis=1) > 0
    assert np.all(capped[deep] > 0) and np.all(capped[~deep] == 0)


@pytest.mark.parametrize("held", [None, "pear"])
def test_a_signed_path_check_is_its_depth_and_its_clearance_bounds_what_moves_can_close(
    world, held
):
    """With a floor the check is signed (minus the clearance, down to the floor) and agrees
    with the plain depth where it is deep; and a path clear by more than the joints' reach
    times their moves (the larger of its two ends', joint by joint) stays clear when its
    ends move by them: the bound the robust weights skip sub-samples by (``Clearance``)."""
    from shycobra_cli.worlds.via_points import dense_path

    rng = np.random.default_rng(8)
    n = 400
    q0 = HOME + rng.normal(0.0, 0.6, (n, 7))
    q1 = HOME + rng.normal(0.0, 0.6, (n, 7))
    t = rng.normal(0.0, 0.1, (n, 14))
    grasps = np.column_stack([rng.uniform(-np.pi, np.pi, n), np.full(n, 0.06)])
    hold = None if held is None else (held, grasps)
    arm, reach = world.arm, world.arm.joint_reach(hold)
    assert np.all(reach > 0) and reach[0] > reach[-1]  # the shoulder moves the most

    def signed(a, b, floor=0.5):
        paths = dense_path(a, t, b, per_segment=6)
        return arm.penetration(paths, "stove", None, hold, floor=floor)

    base = signed(q0, q1)
    plain = arm.penetration(dense_path(q0, t, q1, per_segment=6), "stove", None, hold)
    np.testing.assert_array_equal(np.maximum(base, 0.0), plain)
    assert np.all(base >= -0.5) and 0.2 < np.mean(base < 0) < 0.95
    for std in (0.001, 0.002):  # rad: at 10 no path clears by the bound's 35-72 mm
        d0, d1 = rng.normal(0.0, std, (n, 7)), rng.normal(0.0, std, (n, 7))
        bound = np.maximum(np.abs(d0), np.abs(d1)) @ reach
        clear = base + bound <= 0.0
        moved = signed(q0 + d0, q1 + d1)
        assert clear.sum() > 20
        assert np.all(moved[clear] <= base[clear] + bound[clear] + 1e-12)
        assert np.all(moved[clear] <= 0.0)


def test_self_collision_and_the_base_count(world):
    """The elbow folded onto the base, and the hand folded onto the upper arm, are
    collisions for both the model and PyBullet (both once went unchecked)."""
    rng = np.random.default_rng(6)
    arm = world.arm
    q = rng.uniform(arm.lower, arm.upper, (3000, 7))
    self_only = arm.model.penetration(q, Boxes.empty())
    assert 0.05 < np.mean(self_only > 0.002) < 0.4
    world.at_station("start")
    deep = np.flatnonzero(self_only > 0.01)[:100]
    confirmed = [world.penetration_at(q[i]) > 0.0 for i in deep]
    assert len(deep) == 100 and np.mean(confirmed) >= 0.9
    on_base = world.arm.model.penetration(q, world.arm.boxes("start", None)) > self_only
    assert on_base.any()  # some postures reach into the base (or the floor) and not themselves


def test_batched_ik_reaches_kitchen_targets_and_is_verified(world):
    rng = np.random.default_rng(7)
    arm = world.arm
    # reachable targets: hands of random clear postures at the cabinet
    q = rng.uniform(arm.lower, arm.upper, (400, 7))
    q = q[arm.penetration(q, "cabinet") == 0.0][:100]
    position, rotation = arm.tcp(q, "cabinet")
    solution, error = arm.inverse(position, rotation, "cabinet", rng, restarts=4)
    assert np.all((solution >= arm.lower - 1e-12) & (solution <= arm.upper + 1e-12))
    assert np.mean(error < 0.002) >= 0.95
    reached_p, reached_r = arm.tcp(solution, "cabinet")
    ok = error < 0.002
    assert np.all(np.linalg.norm(reached_p - position, axis=1)[ok] < 0.002)
    assert np.all(pose_error(reached_p, reached_r, position, rotation)[ok] < 0.002)
    world.at_station("cabinet")  # and PyBullet puts the hand where the model says
    for i in np.flatnonzero(ok)[:10]:
        p, _ = world.robot.tcp_pose(solution[i])
        assert np.linalg.norm(p - position[i]) < 0.002


def test_ik_prefers_solutions_clear_of_the_kitchen(world):
    rng = np.random.default_rng(8)
    arm = world.arm
    target = arm.tcp(HOME[None], "cabinet")
    q, err = arm.inverse(*target, "cabinet", rng, restarts=6, clear_of=None)
    assert err[0] < 0.004
    assert arm.penetration(q, "cabinet")[0] < 0.002
    assert TCP == 11


def test_a_stuck_ik_start_stops_where_sixty_iterations_leave_it(world):
    """Starts that sit at a fixed point (out of reach, at a limit) stop early (``stall``):
    the same successes as iterating to the end, the failures' errors all but equal."""
    from shycobra_cli.worlds.robots.ik import solve

    rng = np.random.default_rng(9)
    arm = world.arm
    q = rng.uniform(arm.lower, arm.upper, (60, 7))
    position, rotation = arm.tcp(q, "start")
    position = position + rng.uniform(-0.6, 0.6, position.shape)  # many out of reach
    r, t = arm.to_root("start")
    root_p, root_r = position @ r.T + t, np.einsum("ij,njk->nik", r, rotation)
    starts = rng.uniform(arm.lower, arm.upper, (60, 3, 7))
    full = solve(arm.chain, TCP, root_p, root_r, starts, stall=0.0)
    early = solve(arm.chain, TCP, root_p, root_r, starts)
    assert np.mean(full.error > 0.004) > 0.3  # the out-of-reach targets are there
    assert np.array_equal(full.error < 0.004, early.error < 0.004)
    assert np.max(np.abs(full.error - early.error)) < 1e-5


def test_batched_motion_checks_count_as_ompls_own_validator():
    """``MotionChecks`` answers every motion as OMPL's discrete validator does and counts the
    same state checks (the RRT-Connect budget is in checks): a disc obstacle in 2-D."""
    from ompl import base as ob

    from shycobra_cli.worlds.kitchen.motion import MotionChecks, bisection_order

    assert list(bisection_order(8)) == [4, 2, 6, 1, 3, 5, 7]

    def valid(qs: np.ndarray) -> np.ndarray:
        return np.linalg.norm(np.asarray(qs) - 0.5, axis=1) > 0.2

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    info = ob.SpaceInformation(space)
    ompl_checks = [0]

    def counted(state) -> bool:
        ompl_checks[0] += 1
        return bool(valid(np.array([[state[0], state[1]]]))[0])

    info.setStateValidityChecker(counted)
    info.setStateValidityCheckingResolution(0.01)
    info.setup()
    ours = MotionChecks(valid, 2, space=space)
    rng = np.random.default_rng(3)
    a, b = space.allocState(), space.allocState()
    answers = set()
    for _ in range(200):
        for state, value in ((a, rng.uniform(0, 1, 2)), (b, rng.uniform(0, 1, 2))):
            state[0], state[1] = float(value[0]), float(value[1])
        before_ompl, before_ours = ompl_checks[0], ours.checks
        answer = info.checkMotion(a, b)
        assert ours.motion(a, b) == answer
        assert ours.checks - before_ours == ompl_checks[0] - before_ompl
        answers.add(answer)
    assert answers == {True, False}


def test_a_robot_is_a_data_file(tmp_path):
    """The Panda is data (robots/data/panda.json): a copy elsewhere, with another rest posture,
    loads with its URDF and spheres found the same way, and names the same joints PyBullet
    numbers."""
    import json

    from shycobra_cli.worlds.robots.spec import RobotSpec
    from shycobra_cli.worlds.robots.spheres import DATA

    data = json.loads((DATA / "panda.json").read_text())
    data["home"] = [0.1] * 7
    data["spheres"] = str(DATA / "panda_spheres.json")  # an absolute path works too
    (tmp_path / "other.json").write_text(json.dumps(data))
    other = RobotSpec.load(tmp_path / "other.json")
    assert np.allclose(other.home, 0.1) and other.urdf == PANDA.urdf
    assert list(other.arm_joints) == list(range(7))
    assert other.tcp_link == TCP
    assert other.spheres.is_file()

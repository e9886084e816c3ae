"""Robots are data: the registry finds every robot file, a file naming what its URDF lacks is
a one-line error, ``--robot`` picks one (an unknown one exits 2 listing the known), and a
second robot — the Panda's own URDF with its last joint held fixed, a 6-DOF arm whose tool
point is an offset from its hand — runs through the batched model and the PyBullet arm alike:
DOF, tool offsets and gripper joints come from the file, not from code."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shycobra_cli.cli import main
from shycobra_cli.errors import InputError
from shycobra_cli.resources import domain_file, problem_file
from shycobra_cli.task import load_task
from shycobra_cli.worlds.kitchen.bullet import pb
from shycobra_cli.worlds.kitchen.generators import near_home
from shycobra_cli.worlds.kitchen.world import KitchenWorld
from shycobra_cli.worlds.robot_choice import with_robot
from shycobra_cli.worlds.robots.reach import reach
from shycobra_cli.worlds.robots.registry import DEFAULT, robot, robot_files, robots
from shycobra_cli.worlds.robots.spec import RobotSpec
from shycobra_cli.worlds.robots.spheres import DATA

PANDA_FILE = DATA / "panda.json"
HAND_TO_GRASPTARGET = 0.105  # m along panda_hand's z (panda.urdf: panda_grasptarget_hand)


def _panda_data() -> dict:
    data = json.loads(PANDA_FILE.read_text())
    data["spheres"] = str(DATA / "panda_spheres.json")
    return data


def _write(tmp_path: Path, data: dict, name: str = "robot.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def test_the_registry_lists_every_robot_file_and_not_the_sphere_models():
    registered = robots()
    assert DEFAULT in registered and registered["panda"].dof == 7
    names = [p.name for p in robot_files()]
    assert "panda.json" in names and not any(n.endswith("_spheres.json") for n in names)
    for name, spec in registered.items():
        assert spec.name == name and spec.path.stem == name
        assert spec.home.shape == (spec.dof,) and spec.gripper.opening > 0
    with pytest.raises(InputError) as err:
        robot("ur5")
    assert "unknown robot 'ur5'" in str(err.value) and "panda" in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "change, fragment",
    [
        (lambda d: d["arm"].__setitem__(3, "panda_joint99"), "arm joint 'panda_joint99'"),
        (lambda d: d["gripper"]["joints"].update(nothing=1.0), "gripper joint 'nothing'"),
        (lambda d: d["tcp"].update(link="panda_tool"), "tcp link 'panda_tool'"),
        (lambda d: d["hand"].append("panda_palm"), "hand link 'panda_palm'"),
        (lambda d: d["ignored_pairs"].append(["panda_link7", "x"]), "ignored_pairs link 'x'"),
        (lambda d: d.update(home=[0.0] * 6), "home has 6 values, arm 7 joints"),
        (lambda d: d["arm"].pop(), "joint 'panda_joint7' is neither an arm nor a gripper joint"),
        (lambda d: d["gripper"].pop("opening"), "malformed robot file"),
    ],
)
def test_a_robot_file_naming_what_its_urdf_lacks_is_a_one_line_error(tmp_path, change, fragment):
    data = _panda_data()
    change(data)
    if len(data["arm"]) == 6 and "home" in data and len(data["home"]) == 7:
        data["home"] = data["home"][:6]
    path = _write(tmp_path, data)
    with pytest.raises(InputError) as err:
        RobotSpec.load(path)
    message = str(err.value)
    assert message.startswith(f"{path}:") and fragment in message and "\n" not in message


@pytest.mark.parametrize("command", ["plan", "simulate"])
def test_an_unknown_robot_exits_2_with_one_line_listing_the_known(command):
    args = [command, str(domain_file("kitchen")), str(problem_file("kitchen", "retrieve"))]
    result = CliRunner().invoke(main, [*args, "--robot", "ur5"])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "unknown robot 'ur5' (known: " in lines[0]
    assert all(name in lines[0] for name in robots())
    assert "Traceback" not in result.output


def test_bench_refuses_an_unknown_robot_before_any_run(tmp_path):
    out = tmp_path / "bench.csv"
    args = ["bench", "--tasks", "retrieve", "--problems", "1", "--out", str(out)]
    result = CliRunner().invoke(main, [*args, "--robot", "ur5"])
    assert result.exit_code == 2 and "unknown robot 'ur5'" in result.stderr
    assert not out.exists()


def test_shycobra_robots_lists_name_dof_reach_and_opening():
    result = CliRunner().invoke(main, ["robots", "--json"])
    assert result.exit_code == 0, result.output
    listed = {r["name"]: r for r in json.loads(result.output)["robots"]}
    assert set(listed) == set(robots())
    panda = listed["panda"]
    assert panda["dof"] == 7 and panda["gripper_opening_m"] == pytest.approx(0.08)
    # the Panda's tool point is 0.333 m above joint 2 and 0.316 + 0.384 + 0.088 + 0.107 +
    # 0.105 m of links beyond it, stretched: within that, and beyond the flange's 0.855
    assert 0.855 < panda["reach_m"] < 0.316 + 0.384 + 0.0825 * 2 + 0.088 + 0.107 + 0.105


def test_a_problem_names_its_robot_and_the_option_overrides_it(tmp_path):
    text = problem_file("kitchen", "retrieve").read_text()
    assert "(robot " not in text
    named = text.replace("(:world kitchen", "(:world kitchen (robot nowhere)", 1)
    path = tmp_path / "retrieve.pddl"
    path.write_text(named)
    task = load_task(domain_file("kitchen"), path)
    with pytest.raises(InputError) as err:
        KitchenWorld.from_spec(task.problem.world, task.problem)
    assert "unknown robot 'nowhere'" in str(err.value) and err.value.loc is not None
    chosen = with_robot(task, "panda")
    entries = [e for e in chosen.problem.world.entries if e[0] == "robot"]
    assert entries == [["robot", "panda"]]


# ------------------------------------------------------------ a second robot, 6 DOF
@pytest.fixture(scope="module")
def six_dof(tmp_path_factory) -> RobotSpec:
    """The Panda's URDF with panda_joint7 fixed at 0 (its meshes by absolute path), described
    as a 6-DOF arm whose tool point is the grasp target's place given as an offset from
    panda_hand, not by the panda_grasptarget link."""
    import pybullet_data

    folder = tmp_path_factory.mktemp("six")
    source = Path(pybullet_data.getDataPath()) / "franka_panda"
    urdf = (source / "panda.urdf").read_text()
    urdf = urdf.replace("package://meshes/", f"{source}/meshes/")
    fixed = urdf.replace(
        '<joint name="panda_joint7" type="revolute">', '<joint name="panda_joint7" type="fixed">'
    )
    assert fixed != urdf
    (folder / "panda6.urdf").write_text(fixed)
    data = _panda_data()
    data.update(
        name="panda6",
        urdf="panda6.urdf",
        arm=data["arm"][:6],
        home=data["home"][:6],
        tcp={"link": "panda_hand", "xyz": [0.0, 0.0, HAND_TO_GRASPTARGET]},
    )
    return RobotSpec.load(_write(folder, data, "panda6.json"))


@pytest.fixture(scope="module")
def six_world(six_dof):
    return KitchenWorld.create(robot=six_dof)


def test_the_six_dof_arm_is_six_joints_throughout(six_world):
    arm = six_world.arm
    assert arm.dof == 6 and arm.lower.shape == (6,) and six_world.robot.lower.shape == (6,)
    assert six_world.bounds("traj")[0].shape == (12,)  # 2 via points x 6 joints
    samples = near_home(six_world, np.random.default_rng(0), 5, None)
    assert samples.shape == (5, 6)


def test_the_batched_tool_point_agrees_with_pybullet_offset_and_all(six_world):
    """At random postures the batched tool point — panda_hand's frame moved 0.105 m along its
    z — is where PyBullet's arm puts it, and both are the grasp target link's place."""
    world, arm = six_world, six_world.arm
    world.at_station("start")
    q = np.random.default_rng(3).uniform(arm.lower, arm.upper, (20, 6))
    position, rotation = arm.tcp(q, "start")
    target_link = world.robot.spec.description.index("panda_grasptarget")
    for i, qi in enumerate(q):
        p, quaternion = world.robot.tcp_pose(qi)
        r = np.array(pb.getMatrixFromQuaternion(quaternion)).reshape(3, 3)
        assert np.linalg.norm(position[i] - p) < 1e-6
        assert np.abs(rotation[i] - r).max() < 1e-6
        state = pb.getLinkState(
            world.robot.body, target_link, computeForwardKinematics=True,
            physicsClientId=world.client,
        )  # fmt: skip
        assert np.linalg.norm(np.array(state[4]) - p) < 1e-6
    # the offset is honoured, not ignored: the hand link's own origin is 0.105 m away
    hand = world.robot.spec.hand_link
    state = pb.getLinkState(world.robot.body, hand, physicsClientId=world.client)
    assert np.linalg.norm(np.array(state[4]) - p) == pytest.approx(HAND_TO_GRASPTARGET, abs=1e-6)


def test_both_inverse_kinematics_move_the_tool_point_to_the_target(six_world):
    world, arm = six_world, six_world.arm
    world.at_station("start")
    rng = np.random.default_rng(4)
    q = np.clip(arm.home + 0.2 * rng.standard_normal((4, 6)), arm.lower, arm.upper)
    target_p, target_r = arm.tcp(q, "start")
    solved, error = arm.inverse(target_p, target_r, "start", rng)
    assert np.all(error < 0.004)
    reached, _ = arm.tcp(solved, "start")
    assert np.abs(reached - target_p).max() < 0.004
    # PyBullet's IK is less exact on six joints (3.8 mm after 20 restarts, whether it aims
    # the grasp-target link or the hand's offset point): a tool offset it ignored would
    # miss by the offset's 105 mm
    for p, r in zip(target_p, target_r):
        quaternion = np.array(_quaternion(r))
        qi, err = world.robot.inverse(p, quaternion, rng, restarts=20)
        assert err < 0.01 and qi.shape == (6,)
        assert np.linalg.norm(world.robot.tcp_pose(qi)[0] - p) < 0.01


def _quaternion(r: np.ndarray):
    from shycobra_cli.worlds.kitchen.geometry import quaternion_from_matrix

    return quaternion_from_matrix(r)


def test_the_gripper_joints_follow_their_multipliers(six_world):
    arm = six_world.robot
    arm.set_fingers(0.02)
    assert np.allclose(arm.fingers(), 0.02) and arm.drive() == pytest.approx(0.02)
    arm.set_fingers(arm.spec.gripper.open)
    assert np.allclose(arm.fingers(), arm.spec.gripper.open)
    # joint 7 turns the hand about its own axis, on which the tool point lies: fixing it
    # takes nothing from the reach
    assert reach(arm.spec) == pytest.approx(reach(robot("panda")), abs=0.01)


def test_the_kitchen_task_takes_the_robots_dimensions(six_dof):
    """The domain declares (conf 7) (traj 14) for the Panda: for the 6-DOF arm a
    configuration is 6 numbers, a trajectory 12, and the problem's start posture — the
    Panda's home — is the arm's home; a start posture of another length is refused there."""
    task = load_task(domain_file("kitchen"), problem_file("kitchen", "retrieve"))
    assert KitchenWorld.for_robot(task, robot("panda")) is task
    six = KitchenWorld.for_robot(task, six_dof)
    dims = {t.name: t.dimension for t in six.domain.continuous_types}
    assert dims == {"conf": 6, "pose": 4, "grasp": 2, "traj": 12}
    start = six.problem.continuous_belief()["q-start"]
    assert np.allclose(start.value, six_dof.home)
    odd = replace(task.problem.continuous_belief()["q-start"], value=(0.1,) * 7)
    beliefs = tuple(
        odd if getattr(b, "target", None) == "q-start" else b for b in task.problem.belief
    )
    other = replace(task, problem=replace(task.problem, belief=beliefs))
    with pytest.raises(InputError) as err:
        KitchenWorld.for_robot(other, six_dof)
    assert "q-start's value has 7 numbers; the panda6 has 6 joints" in str(err.value)


def test_the_problems_own_robot_entry_is_read_and_checked_at_its_place(tmp_path):
    from shycobra_cli.plugins import REGISTRY

    text = problem_file("kitchen", "retrieve").read_text()
    path = tmp_path / "retrieve.pddl"
    path.write_text(text.replace("(:world kitchen", "(:world kitchen (robot panda)", 1))
    task = load_task(domain_file("kitchen"), path)
    assert with_robot(task, None, REGISTRY).problem.world.entries[-1] == ["robot", "panda"]
    path.write_text(text.replace("(:world kitchen", "(:world kitchen (robot nowhere)", 1))
    task = load_task(domain_file("kitchen"), path)
    assert with_robot(task, None, REGISTRY) == task  # the world refuses it at its place
    result = CliRunner().invoke(main, ["plan", str(domain_file("kitchen")), str(path)])
    assert result.exit_code == 2
    assert f"{path}:" in result.stderr and "unknown robot 'nowhere' (known: " in result.stderr


def test_a_start_posture_of_another_robot_is_refused_where_it_is_written(six_dof):
    task = load_task(domain_file("kitchen"), problem_file("kitchen", "retrieve"))
    with pytest.raises(InputError) as err:
        KitchenWorld.from_spec(task.problem.world, task.problem, robot=six_dof)
    assert "q-start's value has 7 numbers; the panda6 has 6 joints" in str(err.value)
    assert err.value.loc is not None and err.value.loc.line > 0


# ------------------------------------------------------------ the xArm6's linkage gripper
@pytest.fixture(scope="module")
def xarm_world():
    return KitchenWorld.create(robot=robot("xarm6"))


def test_a_coupled_gripper_drives_its_followers_after_their_driver(xarm_world):
    """PyBullet does not enforce the xArm's <mimic> joints: driven alone, the drive joint
    closes and the linkage's other joints stay where they were; with the coupling each
    follower tracks its driver, step by step."""
    arm = xarm_world.robot
    spec, gripper = arm.spec, arm.spec.gripper
    drive = spec.joint("drive_joint")
    followers = [spec.joint(j) for j in gripper.joints if j != "drive_joint"]

    def close(follow: bool) -> np.ndarray:
        arm.set_fingers(gripper.open)
        arm.hold_fingers(gripper.closed, gripper.force, "objects")
        for _ in range(120):
            if follow:
                arm.follow()
            pb.stepSimulation(physicsClientId=xarm_world.client)
        states = pb.getJointStates(arm.body, [drive, *followers], physicsClientId=arm.client)
        return np.array([s[0] for s in states])

    coupled = close(follow=True)
    assert coupled[0] > 0.5  # the drive closed most of its 0.85 rad
    assert np.abs(coupled[1:] - coupled[0]).max() < 0.05  # multipliers 1: the drive's angle
    # without the coupling's steps nothing moves the followers but their joint motors' hold
    alone = close(follow=False)
    assert np.abs(alone[1:] - alone[0]).max() > 0.2
    arm.set_fingers(gripper.open)
    arm.following = {}


def test_ik_takes_the_turn_nearest_its_start_on_joints_of_more_than_a_turn(xarm_world):
    from shycobra_cli.worlds.robots.ik import nearest_turns

    arm = xarm_world.arm
    wide = arm.upper - arm.lower > 2 * np.pi
    assert wide.tolist() == [True, False, False, True, False, True]  # joints 1, 4, 6: ±2π
    q = np.clip(arm.home + 0.1, arm.lower, arm.upper)[None].copy()
    q[0, 0] += 2 * np.pi - 0.2  # the same pose, a turn of joint 1 away
    wrapped = nearest_turns(q, arm.home, arm.chain)
    assert wrapped[0, 0] == pytest.approx(q[0, 0] - 2 * np.pi)
    assert np.allclose(wrapped[0, 1:], q[0, 1:])
    assert np.allclose(arm.tcp(wrapped, "start")[0], arm.tcp(q, "start")[0], atol=1e-9)
    panda = KitchenWorld.create().arm  # no Panda joint spans a turn: nothing moves
    q7 = np.random.default_rng(0).uniform(panda.lower, panda.upper, (10, 7))
    assert np.array_equal(nearest_turns(q7, panda.home, panda.chain), q7)


def test_a_coupling_naming_a_joint_outside_the_gripper_is_a_one_line_error(tmp_path):
    data = json.loads((DATA / "xarm6.json").read_text())
    data["spheres"] = str(DATA / "xarm6_spheres.json")
    data["gripper"]["coupling"]["followers"]["sides"]["joint3"] = "drive_joint"
    path = _write(tmp_path, data)
    with pytest.raises(InputError) as err:
        RobotSpec.load(path)
    assert str(err.value) == f"{path}: coupling sides: 'joint3' is not a gripper joint"

"""The registry: decorator, entry-point discovery, a third-party plugin, clear errors."""

from __future__ import annotations

import re
import sys
import textwrap

import numpy as np
import pytest
from click.testing import CliRunner

from shycobra_cli.cli import main
from shycobra_cli.plugins import REGISTRY, Registry


def test_decorator_registers_with_signature_and_doc():
    reg = Registry(loaded=True)

    @reg.constraint("Reach", world="toy", args=("conf",), scale=0.1, tolerance=0.01)
    def reach(world, q):
        """The arm reaches. More text."""
        return np.linalg.norm(q, axis=-1)

    spec = reg.find_constraint("reach", "toy")
    assert spec.name == "Reach" and spec.signature == "(Reach conf)"
    assert spec.summary == "The arm reaches. More text."
    assert reg.find_constraint("Reach", "other") is None
    np.testing.assert_allclose(spec.log_weight(np.array([0.0, 0.1])), [0.0, -0.5])
    with pytest.raises(ValueError):
        reg.constraint("Bad", world="toy", args=(), scale=0.0)


def test_planar_plugins_come_from_entry_points():
    import importlib.metadata

    groups = {ep.name for ep in importlib.metadata.entry_points(group="shycobra.constraints")}
    assert "planar" in groups
    assert REGISTRY.find_constraint("Kin", "planar").arg_types == ("disc", "conf", "pose", "grasp")
    assert REGISTRY.find_world("planar").__name__ == "PlanarWorld"
    assert REGISTRY.find_generator("conf", "planar", "Kin") is not None


def test_a_third_party_package_adds_a_constraint_without_editing_shycobra(tmp_path, monkeypatch):
    (tmp_path / "mylab_plugin.py").write_text(
        textwrap.dedent('''
        import numpy as np
        from shycobra_cli.plugins import constraint

        @constraint("Upright", world="mylab", args=("pose",), scale=0.1)
        def upright(world, p):
            """The object stands upright."""
            return np.abs(p[:, -1])
    ''')
    )
    dist = tmp_path / "mylab_plugin-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: mylab-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[shycobra.constraints]\nmylab = mylab_plugin\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(REGISTRY, "loaded", False)
    try:
        spec = REGISTRY.find_constraint("upright", "mylab")
        assert spec is not None and spec.summary == "The object stands upright."
        result = CliRunner().invoke(main, ["constraints", "--world", "mylab"])
        assert "(Upright pose)" in result.stdout
    finally:
        REGISTRY.constraints.pop(("mylab", "upright"), None)
        sys.modules.pop("mylab_plugin", None)


def test_unknown_constraint_names_file_line_and_registered_names(
    tmp_path, planar_domain, planar_problems
):
    text = planar_domain.read_text().replace("(GraspH ?d ?g)", "(GraspHold ?d ?g)")
    dom = tmp_path / "domain.pddl"
    dom.write_text(text)
    line = next(i for i, ln in enumerate(text.splitlines(), 1) if "GraspHold" in ln)
    result = CliRunner().invoke(main, ["plan", str(dom), str(planar_problems / "pick-place.pddl")])
    assert result.exit_code == 2
    err = result.stderr.strip()
    assert err.startswith(f"shycobra plan: error: {dom}:{line}:")
    assert "unknown constraint 'grasphold' in world 'planar'" in err
    assert "CFree, CFreeH, GraspH, Kin, Motion, NoOverlap, Stable" in err


def test_wrong_constraint_arity_is_reported(tmp_path, planar_domain):
    dom = tmp_path / "domain.pddl"
    dom.write_text(planar_domain.read_text().replace("(GraspH ?d ?g)", "(GraspH ?d ?g ?g)"))
    result = CliRunner().invoke(main, ["check", str(dom)])
    assert result.exit_code == 2
    assert re.search(r"\(GraspH \w+ grasp\) takes 2 argument\(s\), given 3", result.stderr)


def _world_without(member: str) -> type:
    """A class with every method of the World protocol but ``member`` (not a WorldBase)."""
    from shycobra_cli.worlds.contract import World, WorldBase, protocol_members
    from shycobra_cli.worlds.planar.world import PlanarWorld

    methods = {
        name: getattr(WorldBase, name, None)
        for name in protocol_members(World)
        if name not in ("from_spec", member)
    }
    if member != "from_spec":
        methods["from_spec"] = classmethod(
            lambda cls, spec, problem: PlanarWorld.from_spec(spec, problem)
        )
    return type(f"No_{member}", (), methods)


@pytest.mark.parametrize(
    "member",
    [
        "from_spec",
        "bounds",
        "refine",
        "perceived_as",
        "located_as",
        "resting_axes",
        "location_offset",
        "exclusion_radius",
        "exclude",
    ],
)
def test_a_world_class_missing_a_protocol_method_is_refused_naming_it(member):
    from shycobra_cli.errors import InputError
    from shycobra_cli.worlds.contract import World, protocol_members

    assert member in protocol_members(World)
    reg = Registry(loaded=True)
    reg.world("mylab")(_world_without(member))
    with pytest.raises(InputError) as err:
        reg.find_world("mylab")
    assert "world 'mylab'" in str(err.value) and f"no method '{member}'" in str(err.value)
    assert "\n" not in str(err.value)


def test_both_packaged_worlds_are_worlds_by_the_protocol():
    from shycobra_cli.worlds.contract import Executable, Snapshotting, Validating, World

    planar, kitchen = REGISTRY.find_world("planar"), REGISTRY.find_world("kitchen")
    assert issubclass(planar, World) and issubclass(kitchen, World)
    # the planar world has no physics: it says so through its type
    assert not any(issubclass(planar, c) for c in (Executable, Validating, Snapshotting))
    assert all(issubclass(kitchen, c) for c in (Executable, Validating, Snapshotting))


def test_planning_in_an_incomplete_world_exits_2_with_one_line_naming_the_method(
    planar_domain, planar_problems, monkeypatch
):
    monkeypatch.setitem(REGISTRY.worlds, "planar", _world_without("refine"))
    monkeypatch.setattr(REGISTRY, "checked_worlds", set())
    problem = planar_problems / "pick-place.pddl"
    result = CliRunner().invoke(main, ["plan", str(planar_domain), str(problem)])
    assert result.exit_code == 2
    (line,) = result.stderr.strip().splitlines()
    assert "world 'planar'" in line and "no method 'refine'" in line
    assert "Traceback" not in result.output


def test_an_executor_missing_a_protocol_member_is_refused_naming_it(planar_domain, planar_problems):
    from shycobra_cli.errors import InputError
    from shycobra_cli.execution import simulate
    from shycobra_cli.task import load_task
    from shycobra_cli.worlds.planar.world import PlanarWorld

    class HalfExecutor:  # executes, but neither watches nor keeps time
        def execute(self, step, values):
            raise AssertionError("never called")

        def restore(self, save=False):
            pass

    class Acting(PlanarWorld):
        def executor(self, task, noise, rng):
            return HalfExecutor()

    reg = Registry(loaded=True)
    reg.world("planar")(Acting)
    task = load_task(planar_domain, planar_problems / "pick-place.pddl")
    with pytest.raises(InputError, match="has no 'watch' of the Executor protocol"):
        simulate(task, registry=reg)


def test_the_joint_noise_moves_the_type_the_world_names_as_its_configurations(monkeypatch):
    """``World.configuration_type``: a run's plans take the joint noise on that type (the
    noise handed to the planner, captured), and a domain without the type is one line
    listing the domain's continuous types."""
    import dataclasses

    from shycobra_cli.binding import execution_noise
    from shycobra_cli.errors import InputError
    from shycobra_cli.execution import replanning
    from shycobra_cli.execution.config import SimulationConfig
    from shycobra_cli.execution.noise import NoiseModel
    from shycobra_cli.resources import data_root
    from shycobra_cli.task import load_task

    root = data_root()
    task = load_task(root / "domains/planar/domain.pddl", root / "problems/planar/pick-place.pddl")
    handed: list = []

    class Joints:
        def configuration_type(self) -> str:
            return "joints"

    def capture(task, config, seed, planner, noise, **kwargs):
        handed.append(noise)
        raise InputError("captured")

    monkeypatch.setattr(replanning, "plan_task", capture)
    config = dataclasses.replace(SimulationConfig(), noise=NoiseModel(0.0, 0.01))
    with pytest.raises(InputError, match="captured"):
        replanning.plan_bound(task, Joints(), config, np.random.default_rng(0), REGISTRY)
    assert handed == [{"joints": 0.01}]
    with pytest.raises(
        InputError,
        match=r"unknown continuous type 'joints' \(the domain's continuous types: .*conf",
    ):
        execution_noise(task, {"joints": 0.01})

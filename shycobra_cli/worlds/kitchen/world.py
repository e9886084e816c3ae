"""The kitchen world (``World``, ``Validating``, ``Executable``, ``Snapshotting``;
worlds/contract.py): a thin facade over the PyBullet session (``session.py``) that reads the
problem's ``(:world kitchen …)`` section and composes the executor (``execution.py``), the
physics replay (``validation.py``) and the snapshot (``snapshot.py``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import InputError
from ...execution.noise import NoiseModel
from ...language.syntax import Atom, Gaussian, Known, Problem, Uniform, WeightedSamples, WorldSpec
from ...task import Task
from ..contract import Bounds, BoundSteps, WorldBase
from ..robots.registry import DEFAULT
from ..robots.registry import robot as registered
from ..robots.spec import RobotSpec
from .arm import DISTINCT_POSTURE, SAME_BRANCH
from .execution import KitchenExecutor
from .geometry import carried_pose
from .robot_task import for_robot
from .scene import default_scene
from .session import VIA_POINTS, KitchenSession
from .snapshot import render, write_png
from .spec_check import check_kitchen_spec
from .validation import ValidationReport
from .validation import validate as validate_plan


def belief_mean(b) -> tuple[float, ...]:
    if isinstance(b, Known):
        return b.value
    if isinstance(b, Gaussian):
        return b.mean
    if isinstance(b, Uniform):
        return tuple((np.array(b.low) + np.array(b.high)) / 2)
    if isinstance(b, WeightedSamples):
        w = np.array(b.weights) / np.sum(b.weights)
        return tuple(w @ np.array(b.values))
    raise TypeError(b)


def _check_postures(problem: Problem, robot: RobotSpec) -> None:
    """A configuration the problem knows has the robot's DOF numbers, else one line at it
    (a task written for another robot is fitted by ``for_robot``: ``--robot``)."""
    confs = {o.name for o in problem.objects if "conf" in o.type}
    for b in problem.belief:
        if isinstance(b, Known) and b.target in confs and len(b.value) != robot.dof:
            raise InputError(
                f"{b.target}'s value has {len(b.value)} numbers; the {robot.name} has "
                f"{robot.dof} joints (--robot {robot.name} fits the task to it)",
                b.loc,
            )


def _carried(obj: str, facts) -> tuple[str, str] | None:
    """For a load carried since it was loaded — ``(loaded obj carrier ?pc)`` with the
    carrier now at another pose — that pose and ?pc; otherwise None."""
    for fact in facts:
        if fact.predicate == "loaded" and fact.args[0] == obj:
            carrier, loaded_at = fact.args[1], fact.args[2]
            now = next(
                (f.args[1] for f in facts if f.predicate == "at" and f.args[0] == carrier),
                loaded_at,
            )
            return (now, loaded_at) if now != loaded_at else None
    return None


class KitchenWorld(KitchenSession, WorldBase):
    """The kitchen as a world: the session (``KitchenSession``: the scene, the arm model,
    the PyBullet client) and what the core asks of a world, each by delegating to the part
    that does it."""

    # ------------------------------------------------------------ failed values
    def exclude(self, name: str, values: np.ndarray, radius: float) -> str:
        """Hold ``values`` (K, d) under ``name`` for the ``Unlike`` constraint; the name."""
        self.excluded[name] = (np.atleast_2d(np.asarray(values, float)), float(radius))
        return name

    def exclusion_radius(self, type_name: str, structural: bool) -> float | None:
        """How near a failed value a value of the type is the same one (execution/
        failures.py): postures within DISTINCT_POSTURE on every joint (the IK cache's test
        of two solutions being one), or, ``structural``, within SAME_BRANCH (another IK
        branch: a quarter turn of some joint away). Other types are not excluded: a grasp
        or a trajectory moves the posture it ends at, and a pose is the belief's."""
        if type_name != "conf":
            return None
        return SAME_BRANCH if structural else DISTINCT_POSTURE

    # ------------------------------------------------------------ construction
    @classmethod
    def for_robot(cls, task: Task, spec: RobotSpec) -> Task:
        """The task as ``spec`` has it (``robot_task.for_robot``: its configurations' and
        trajectories' dimensions, the start posture at its home)."""
        return for_robot(task, spec, registered(DEFAULT))

    @classmethod
    def from_spec(
        cls, spec: WorldSpec, problem: Problem, gui: bool = False, robot: RobotSpec | None = None
    ) -> KitchenWorld:
        """The kitchen with the problem's objects where its ``(at OBJECT POSE)`` facts'
        beliefs have them on average, or where ``(object NAME :at (x y z yaw))`` entries put
        them; with ``robot`` if given, else the ``(robot NAME)`` entry's (default: the
        registry's DEFAULT); in a window when ``gui``."""
        check_kitchen_spec(spec, problem)  # impossible values: one line at the value
        scene = default_scene()
        poses = dict(scene.start_poses)
        beliefs = problem.continuous_belief()
        for atom in problem.init:  # (at OBJECT POSE) with a belief: the object starts at its mean
            pair = atom.predicate == "at" and len(atom.args) == 2
            if pair and atom.args[1] in beliefs and atom.args[0] in scene.movables:
                poses[atom.args[0]] = tuple(belief_mean(beliefs[atom.args[1]]))
        name = DEFAULT
        for entry in spec.entries:
            if isinstance(entry, list) and len(entry) == 2 and entry[0] == "robot":
                name = entry[1]
                continue
            if not (
                isinstance(entry, list)
                and len(entry) >= 4
                and entry[0] == "object"
                and entry[2] == ":at"
            ):
                raise InputError(
                    f"kitchen world: cannot read entry {entry!r}; "
                    "expected (object NAME :at (x y z yaw))",
                    spec.loc,
                )
            poses[entry[1]] = tuple(float(v) for v in entry[3])
        spec_robot = robot or registered(name)
        _check_postures(problem, spec_robot)
        world = cls.create(scene, poses, gui, spec_robot)
        # the movables the problem gives no pose (the plates; the tray where no task moves
        # it) stay where the scene has them: obstacles of every motion, as in physics
        placed = {a.args[0] for a in problem.init if a.predicate == "at" and len(a.args) == 2}
        world.resting = {
            name: np.r_[np.asarray(poses[name], dtype=float), 0.0][:4]  # yaw 0 if not given
            for name in scene.movables
            if name not in placed and name in poses
        }
        return world

    def refine(self, fine: bool) -> bool:
        """Inference calls this around decoding and reporting: check trajectories as finely as
        the validation does there, coarsely in the messages (and for the noisy copies of a
        binding: ``RobustWeights._coarsely``). Returns whether it checked finely before."""
        before = self.path_states == 12
        self.path_states = 12 if fine else 3
        return before

    def bounds(self, type_name: str) -> Bounds | None:
        """Configurations within the joint limits; a trajectory's via-point offsets within a
        quarter of each joint's range (a (VIA_POINTS × DOF,) box); other types unbounded."""
        if type_name == "conf":
            return self.arm.lower, self.arm.upper
        if type_name == "traj":
            span = self.arm.upper - self.arm.lower
            return np.tile(-span / 4, VIA_POINTS), np.tile(span / 4, VIA_POINTS)
        return None

    def executor(self, task: Task, noise: NoiseModel, rng: np.random.Generator) -> KitchenExecutor:
        """What executes plans in this world's physics (``shycobra simulate``)."""
        return KitchenExecutor.start(self, task, noise, rng)

    def location_offset(self, before: Atom, after: Atom) -> np.ndarray | None:
        """How far an object's pose moves when it is believed in another drawer: (in-drawer
        o d1) -> (in-drawer o d2) is the offset between the drawers (None otherwise)."""
        if before.predicate != "in-drawer" or after.predicate != "in-drawer":
            return None
        a, b = self.scene.drawers[before.args[1]], self.scene.drawers[after.args[1]]
        return np.r_[np.subtract(b.floor, a.floor), 0.0]

    def perceived_as(self, obj: str, seen: np.ndarray, facts, believed) -> np.ndarray:
        """What a perception ``seen`` of the object's pose says about the pose its
        ``(at obj ?p)`` names: that pose itself — except for a load, ``(loaded obj carrier
        ?pc)``, whose ?p is where it stood when loaded with the carrier at ?pc: the
        perception is carried back from where the carrier is now. ``believed(name)``: the
        believed mean of a pose."""
        carried = _carried(obj, facts)
        if carried is None:
            return np.asarray(seen, float)
        now, loaded_at = carried
        return carried_pose(
            np.asarray(seen, float)[None], believed(now)[None], believed(loaded_at)[None]
        )[0]

    def located_as(self, obj: str, named: np.ndarray, facts, believed) -> np.ndarray:
        """Where poses ``named`` of the object's ``(at obj ?p)`` put it now: a load's are
        carried on to where its carrier is (``perceived_as``'s inverse)."""
        named = np.asarray(named, float)
        carried = _carried(obj, facts)
        if carried is None:
            return named
        now, loaded_at = carried
        return carried_pose(named, believed(loaded_at)[None], believed(now)[None])

    def resting_axes(self, obj: str) -> tuple[int, ...]:
        """A placed object stands on the surface it was put on: its height (z) is the
        placement's, whatever the hand's error."""
        return (2,)

    def validate(self, task: Task, plan: BoundSteps) -> ValidationReport:
        """The physics replay of the bound plan (``validation.py``)."""
        return validate_plan(self, task, plan)

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480) -> None:
        """A headless picture of the scene written as PNG (``snapshot.py``)."""
        write_png(path, render(self.client, width, height))


__all__ = ["VIA_POINTS", "KitchenWorld", "belief_mean"]

"""The kitchen task as the robot on the base has it: a configuration (``conf``) is the
robot's DOF numbers and a trajectory (``traj``) VIA_POINTS × DOF, whatever the domain file
declares (it is written for the default robot, the Panda: ``(conf 7) (traj 14)``); a
configuration the problem knows exactly at the default robot's home posture — where the
packaged problems start the arm — is the robot's home. Any other value of a configuration
whose length is not the robot's DOF is a one-line ``InputError`` at the value."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ...errors import InputError
from ...language.syntax import Known
from ...task import Task
from ..robots.spec import RobotSpec
from .session import VIA_POINTS

CONF, TRAJ = "conf", "traj"


def for_robot(task: Task, robot: RobotSpec, default: RobotSpec) -> Task:
    """``task`` with its configurations and trajectories ``robot``'s (module doc)."""
    dims = {CONF: robot.dof, TRAJ: VIA_POINTS * robot.dof}
    types = task.domain.continuous_types
    if all(t.dimension == dims.get(t.name, t.dimension) for t in types):
        return task
    domain = replace(
        task.domain,
        continuous_types=tuple(replace(t, dimension=dims.get(t.name, t.dimension)) for t in types),
    )
    confs = {o.name for o in task.problem.objects if CONF in o.type}
    beliefs = []
    for b in task.problem.belief:
        if getattr(b, "target", None) in confs:
            b = _robot_conf(b, robot, default)
        beliefs.append(b)
    problem = replace(task.problem, belief=tuple(beliefs))
    return replace(task, domain=domain, problem=problem)


def _robot_conf(belief, robot: RobotSpec, default: RobotSpec):
    """A belief over a configuration, as ``robot`` has it."""
    if isinstance(belief, Known):
        value = np.asarray(belief.value, float)
        if value.shape == (robot.dof,):
            return belief
        if value.shape == default.home.shape and np.allclose(value, default.home):
            return replace(belief, value=tuple(float(v) for v in robot.home))
        raise InputError(
            f"{belief.target}'s value has {value.size} numbers; the {robot.name} has "
            f"{robot.dof} joints",
            belief.loc,
        )
    raise InputError(
        f"{belief.target}: a belief over a configuration is not carried over to the "
        f"{robot.name} ({robot.dof} joints); give it as known, or the {default.name}'s home",
        getattr(belief, "loc", None),
    )


__all__ = ["for_robot"]

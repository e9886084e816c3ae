"""Robots as data: a URDF read into a kinematic chain, its links covered by fitted spheres,
and the array operations on whole batches of configurations that inference runs on —
forward kinematics, sphere placement, damped-least-squares IK. Engine-free: numpy (and numba
for the collision kernel); PyBullet is what these are tested against, never what they call."""

from .kinematics import Chain, LinkFrames
from .spheres import SphereModel
from .urdf import Joint, RobotDescription, read_urdf

__all__ = ["Chain", "Joint", "LinkFrames", "RobotDescription", "SphereModel", "read_urdf"]

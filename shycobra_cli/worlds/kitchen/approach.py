"""The last part of a pick's or a placement's motion, driven in physics (docs/noise.md): the
pre-grasp posture APPROACH back along the hand's approach axis, the straight Cartesian line in
from there, the fraction of a path by length the motors are driven along, the contact force
that stops a guarded move, and the fixed constraint that holds an object in the hand on a
placement's descent."""

from __future__ import annotations

import numpy as np

from .arm import KitchenArm
from .bullet import pb
from .geometry import Frame, matrix_from_quaternion

APPROACH = 0.08  # m of hand travel into a pick or a placement driven in physics (the
# generators back the hand this far along its approach axis into the final configuration:
# generators.RETREAT); the rest of the trajectory is followed kinematically
APPROACH_STATES = 64  # configurations along the straight line in (IK at each)
APPROACH_SPEED = 0.1  # m/s of the hand along the driven approach
APPROACH_HOLD = 60  # physics steps held at the approach's end (0.25 s) before the fingers act
FINGER_HOLD = 70.0  # N a finger holding the fingers open along a pick's approach (the Panda
# hand's continuous force)
PLACE_HOLD = 200.0  # N of the fixed constraint that holds an object in the hand along a
# placement's descent
GUARD = 20.0  # N of contact force that stops an approach: a collision reflex (libfranka's
# examples set the Panda's Cartesian collision threshold to 20 N). Unguarded, the arm's
# 500 N·m motors pressed a finger that landed on the pear's top 11 mm into it (the finger's
# contact is soft, 30 kN/m in the URDF) until Bullet resolved the overlap sideways and shoved
# the pear between the fingers: picks 15 mm off held
TIMESTEP = 1 / 240  # s: PyBullet's default physics step


def approach_into(
    arm: KitchenArm,
    station: str,
    rng: np.random.Generator,
    end: np.ndarray,
    shared_restarts: bool = False,
) -> tuple[np.ndarray, np.ndarray] | None:
    """The pre-grasp posture for ``end`` — IK for the hand APPROACH back along its approach
    axis — and the configurations (APPROACH_STATES, dof) taking the hand from there to its pose
    at ``end`` along the straight line, its orientation that at ``end`` (the joint-space line
    between the two bows the hand 2-4 mm off it over 8 cm, as much as a finger's clearance on
    the pear; where IK misses a point of the line by more than a millimetre, that joint-space
    line). None where no pre-grasp posture is found. ``shared_restarts`` with a fresh
    ``default_rng(0)``: the pre-grasp posture the Approach constraints check
    (``collisions._approach_penetration``)."""
    pre, found = arm.backed_off(end[None], APPROACH, station, rng, shared_restarts=shared_restarts)
    if not found[0]:
        return None
    pre, k = pre[0], APPROACH_STATES
    line = np.linspace(pre, end, k)
    positions, rotations = arm.tcp(np.stack([pre, end]), station)
    targets = np.linspace(positions[0], positions[1], k)
    rotation = np.repeat(rotations[1:], k, axis=0)
    q, error = arm.inverse(targets, rotation, station, rng, near=line, restarts=1, tolerance=0.001)
    if np.max(error) > 0.001:
        return pre, line
    q[0], q[-1] = pre, end
    return pre, q


def approach_start(hand: np.ndarray, distance: float) -> int:
    """The index of the last of the hand's positions (S, 3) along a path from which the hand
    still travels at least ``distance`` to the path's end (0 if it never does)."""
    travel = np.linalg.norm(np.diff(hand, axis=0), axis=1)
    to_end = np.r_[np.cumsum(travel[::-1])[::-1], 0.0]
    return int(np.flatnonzero(to_end >= distance)[-1]) if to_end[0] >= distance else 0


def along(path: np.ndarray, f: float) -> np.ndarray:
    """The configuration the fraction ``f`` of the way along the path (S, d), by length."""
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))]
    if s[-1] <= 0.0:
        return path[-1]
    return np.array([np.interp(f * s[-1], s, path[:, j]) for j in range(path.shape[1])])


def pushing(client: int, bodies: set[int]) -> float:
    """The total normal force (N) of the contacts between ``bodies`` and the rest of the
    world, as the last physics step left them."""
    return sum(
        c[9]
        for b in sorted(bodies)
        for c in pb.getContactPoints(bodyA=b, physicsClientId=client)
        if c[2] not in bodies
    )


def fixed_to_hand(world, obj: str) -> int:
    """A fixed constraint holding the object where it is relative to the hand's grasp
    point (PyBullet's constraint frames are the links' inertial frames)."""
    robot, body = world.robot.body, world.bodies.movables[obj]
    tcp = world.robot.spec.tcp_link
    link = pb.getLinkState(robot, tcp, computeForwardKinematics=True, physicsClientId=world.client)
    hand = Frame(np.array(link[0]), matrix_from_quaternion(np.array(link[1])))
    # a base's position and orientation in PyBullet are its inertial frame's already
    position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=world.client)
    rel = hand.inverse() * Frame.of(np.array(position), np.array(orientation))
    cid = pb.createConstraint(
        robot,
        tcp,
        body,
        -1,
        pb.JOINT_FIXED,
        [0.0, 0.0, 0.0],
        rel.position.tolist(),
        [0.0, 0.0, 0.0],
        rel.quaternion.tolist(),
        [0.0, 0.0, 0.0, 1.0],
        physicsClientId=world.client,
    )
    pb.changeConstraint(cid, maxForce=PLACE_HOLD, physicsClientId=world.client)
    return cid


__all__ = [
    "APPROACH",
    "GUARD",
    "along",
    "approach_into",
    "approach_start",
    "fixed_to_hand",
    "pushing",
]

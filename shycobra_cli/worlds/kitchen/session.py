"""The kitchen's PyBullet session: the scene built in a private DIRECT (or GUI) client, the
robot in it, and the geometric queries and placements every part of the kitchen world runs
on — the lower room the executor's steps, the validation and the constraint functions read
(``KitchenSession``); it imports none of them."""

from __future__ import annotations

import contextlib
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from typing import Self

import numpy as np

from ...errors import InputError
from ..robots.registry import DEFAULT
from ..robots.registry import robot as registered_robot
from ..robots.spec import RobotSpec
from .arm import DOWN, KitchenArm, grasp_frames
from .builder import Bodies, build, new_workdir
from .bullet import connect, pb
from .geometry import Frame, matrix_from_quaternion, quaternion_from_matrix, yaw_matrix
from .handle_sweep import HANDLE_GRASP
from .obstacles import handle_boxes
from .robot import BulletArm
from .scene import (
    HANDLE_DEPTH,
    HANDLE_STANDOFF,
    RELEASE_HEIGHT,
    Scene,
    Station,
    default_scene,
    press_height,
)

# a kitchen trajectory: 2 via points x the arm's joints, offsets from the straight line
VIA_POINTS = 2
# m beyond a handle bar's faces where the hand's contacts with it do not count (PyBullet
# reports a contact's point on the surface, to within its few-millimetre contact margin)
HANDLE_ZONE = 0.005


@dataclass
class KitchenSession:
    """The kitchen's state and its queries: the scene, the batched robot model inference
    evaluates on (``arm``) and the PyBullet session that executes, validates and renders
    (``client``, ``bodies``, ``robot``). Its owner: it connects the client, builds the bodies
    in a temporary directory and shuts both down with it (``create``). What executes,
    validates and perceives reads it and moves things in it; the ``KitchenWorld`` facade on
    top (``world.py``) composes them, and nothing here imports them back."""

    scene: Scene
    arm: KitchenArm
    client: int
    bodies: Bodies
    robot: BulletArm
    _workdir: object = field(repr=False, default=None)
    # IK solutions for fixed targets (handles, buttons)
    ik_cache: dict = field(default_factory=dict)
    path_states: int = 3  # states per trajectory segment in collision checks (refine: 12)
    open_drawer: str | None = None
    grip_cache: dict = field(default_factory=dict)  # (object, grasp bytes) -> hand-to-centre
    # values failed steps must not be bound to again: name -> (values (K, d), radius)
    excluded: dict = field(default_factory=dict)
    # the movables that take part in collision detection now (see ``solid``); all at first
    solid_now: frozenset[str] = frozenset()
    # movables no plan moves, where they stand (x, y, z, yaw): obstacles of the arm's motions
    # in the collision constraints (the others are obstacles by the domain's Clear factors)
    resting: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.solid_now = frozenset(self.bodies.movables)

    # ------------------------------------------------------------ construction
    @classmethod
    def create(
        cls,
        scene: Scene | None = None,
        poses=None,
        gui: bool = False,
        robot: RobotSpec | None = None,
    ) -> Self:
        """The kitchen with ``robot`` (default: the registry's DEFAULT) on its base."""
        scene = scene or default_scene()
        spec = robot or registered_robot(DEFAULT)
        workdir = new_workdir()
        client = connect(gui)
        bodies = build(client, scene, poses or dict(scene.start_poses), Path(workdir.name))
        arm = BulletArm.load(client, spec)
        arm.set_station(scene.stations["start"])
        world = cls(scene, KitchenArm.load(scene, spec), client, bodies, arm, workdir)
        weakref.finalize(world, _shutdown, client, workdir)
        return world

    # ------------------------------------------------------------ state
    def set_open_drawer(self, drawer: str | None) -> None:
        """Pull out ``drawer`` (None: close all; "*": open all) — the cabinet state a check is
        made in."""
        self.open_drawer = drawer
        for name, j in self.bodies.drawer_joints.items():
            travel = self.scene.drawer_travel if drawer in (name, "*") else 0.0
            pb.resetJointState(self.bodies.cabinet, j, travel, physicsClientId=self.client)

    def handle_zones(self) -> np.ndarray:
        """Where the hand may touch the cabinet: around each handle bar (as the drawers are
        now), HANDLE_ZONE beyond its faces — (K, 2, 3) low and high corners, world."""
        bars = handle_boxes(self.scene, self.open_drawer)
        half = bars.half + HANDLE_ZONE
        return np.stack([bars.centre - half, bars.centre + half], axis=1)

    @contextlib.contextmanager
    def drawers(self, drawer: str | None):
        """The cabinet as ``set_open_drawer(drawer)`` for the block, then as it was."""
        before = self.open_drawer
        self.set_open_drawer(drawer)
        try:
            yield
        finally:
            self.set_open_drawer(before)

    def drawer(self, name: str):
        if name not in self.scene.drawers:
            raise InputError(
                f"kitchen world: unknown drawer '{name}' ({', '.join(self.scene.drawers)})"
            )
        return self.scene.drawers[name]

    def at_station(self, station: str) -> None:
        self.arm.to_root(station)  # a known station, else the one-line error
        if self.robot.station is not self.scene.stations[station]:
            self.robot.set_station(self.scene.stations[station])

    def nearest_station(self, point) -> Station:
        """The station whose base stands nearest the (x, y) of ``point``."""
        return min(
            self.scene.stations.values(),
            key=lambda st: np.hypot(st.x - point[0], st.y - point[1]),
        )

    def place_object(self, obj: str, pose, orientation=None) -> int:
        """Put the object with its bottom centre at ``pose`` (x, y, z[, yaw]), upright — or
        turned by the ``orientation`` quaternion — at rest; its body."""
        body = self.bodies.movables[obj]
        if orientation is None:
            yaw = float(pose[3]) if len(pose) > 3 else 0.0
            rotation = yaw_matrix(yaw)
        else:
            rotation = matrix_from_quaternion(orientation)
        centre = np.asarray(pose[:3], dtype=float) + rotation[:, 2] * self.movable(obj).height / 2
        pb.resetBasePositionAndOrientation(
            body,
            centre.tolist(),
            quaternion_from_matrix(rotation).tolist(),
            physicsClientId=self.client,
        )
        pb.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        return body

    def object_frame(self, obj: str) -> Frame:
        """The object's frame in the world: origin at its bottom centre, z along its axis."""
        pos, orn = pb.getBasePositionAndOrientation(
            self.bodies.movables[obj], physicsClientId=self.client
        )
        frame = Frame.of(pos, orn)
        return Frame(
            frame.position - frame.rotation[:, 2] * self.movable(obj).height / 2, frame.rotation
        )

    def object_pose(self, obj: str) -> np.ndarray:
        """(x, y, z, yaw) of the object's bottom centre as it is now."""
        frame = self.object_frame(obj)
        yaw = np.arctan2(frame.rotation[1, 0], frame.rotation[0, 0])
        return np.r_[frame.position, yaw]

    def object_bottom(self, obj: str) -> np.ndarray:
        return self.object_frame(obj).position

    @contextlib.contextmanager
    def keeping_pose(self, obj: str):
        """Restore the object's pose afterwards (checks that carry it around move it)."""
        body = self.bodies.movables[obj]
        saved = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
        try:
            yield
        finally:
            pb.resetBasePositionAndOrientation(body, *saved, physicsClientId=self.client)

    def frame_on(self, carrier: str, obj: str) -> Frame:
        """The object's frame relative to the carrier's (what it keeps while it rides)."""
        return self.object_frame(carrier).inverse() * self.object_frame(obj)

    def release_frame(self, obj: str, held: Frame) -> Frame:
        """Where the object held at ``held`` starts falling when the fingers open: its
        lowest point RELEASE_HEIGHT above where the hand has it (a tilted object's bottom
        edge is lower than its bottom centre by radius × sin(tilt))."""
        tilt = np.sqrt(max(0.0, 1.0 - held.rotation[2, 2] ** 2))
        rise = RELEASE_HEIGHT + self.movable(obj).radius * tilt
        return Frame(held.position + np.array([0.0, 0.0, rise]), held.rotation)

    def stands_in(self, obj: str, carrier: str, slack: float = 0.005) -> bool:
        """The object stands on the carrier's floor, inside its rim and clear of its handle
        (within ``slack`` m): anywhere a load can be, the load area or not."""
        c, m = self.movable(carrier), self.movable(obj)
        if not c.rim:
            return False
        frame = self.object_frame(carrier)
        x, y, z = frame.rotation.T @ (self.object_bottom(obj) - frame.position)
        inside = np.hypot(x, y) + m.radius <= c.radius - c.rim + slack
        on_floor = abs(z - c.floor) <= slack
        clear = c.handle is None or (
            abs(x) + slack >= c.handle[0] / 2 + m.radius
            or abs(y) + slack >= c.handle[1] / 2 + m.radius
        )
        return bool(inside and on_floor and clear)

    def place_load(self, carrier: str, load) -> None:
        """Put each (object, frame on the carrier) of ``load`` where the carrier now has it."""
        frame = self.object_frame(carrier)
        for obj, on_it in load:
            at = frame * on_it
            self.place_object(obj, at.position, at.quaternion)

    def held_frame(self, obj: str, q, g) -> Frame:
        """Where the object held with grasp g is when the arm is at q."""
        return Frame.of(*self.robot.tcp_pose(q)) * self.grasp_frame(obj, g).inverse()

    def hand_to_centre(self, obj: str, g) -> tuple[list[float], list[float]]:
        """Position and quaternion of the held object's body (its centre) in the grasp
        point's frame for grasp g — fixed while it is held, so cached per grasp."""
        g = np.asarray(g, dtype=float)
        key = (obj, g.tobytes())
        cached = self.grip_cache.get(key)
        if cached is None:
            if len(self.grip_cache) > 4096:
                self.grip_cache.clear()
            half = Frame(np.array([0.0, 0.0, self.movable(obj).height / 2]), np.eye(3))
            frame = self.grasp_frame(obj, g).inverse() * half
            cached = self.grip_cache[key] = (frame.position.tolist(), frame.quaternion.tolist())
        return cached

    def place_held(self, obj: str, q, g, arm_set: bool = False) -> int:
        """Put the held object where grasp g holds it when the arm is at q (already there if
        ``arm_set``); return its body. Composed in PyBullet: this runs for every state of
        every path checked while holding."""
        if not arm_set:
            self.robot.set_arm(q)
        position, orientation = self.robot.tcp_link()
        offset = self.hand_to_centre(obj, g)
        centre, turn = pb.multiplyTransforms(position, orientation, *offset)
        body = self.bodies.movables[obj]
        pb.resetBasePositionAndOrientation(body, centre, turn, physicsClientId=self.client)
        return body

    def solid(self, names=None) -> None:
        """Let exactly the movables ``names`` (None: all of them) take part in collision
        detection; the others pass through everything. Physics needs them all; a collision
        check, whose movables are not obstacles, only the one it measures — each resting
        movable's contacts cost a check time for nothing (61 µs a check with all, 12 with
        none, the rimmed tray alone 9)."""
        names = frozenset(self.bodies.movables if names is None else names)
        # in the scene's order, not a set's: the order of these calls shapes Bullet's pair
        # cache, and so the physics (a set's order changes with PYTHONHASHSEED per process)
        for name in (n for n in self.bodies.movables if (n in names) != (n in self.solid_now)):
            on = name in names
            pb.setCollisionFilterGroupMask(
                self.bodies.movables[name],
                -1,
                int(on),
                -1 if on else 0,
                physicsClientId=self.client,
            )
        self.solid_now = names

    def penetration_at(
        self, q, held: tuple[str, np.ndarray] | None = None, obstacles=(), riders=()
    ) -> float:
        """Deepest penetration (m) of the arm at q — and of the object ``held`` = (name, grasp)
        — into the kitchen in its current state and into the movables ``obstacles`` (the
        others are not obstacles); the ``riders`` on the held carrier are obstacles of the
        arm, not of the carrier they stand on. The fingers may touch the drawers' handles."""
        arm_hits = {self.bodies.movables[o] for o in (*obstacles, *riders)}
        ignore = set(self.bodies.movables.values()) - arm_hits
        self.solid((*obstacles, *riders, *(() if held is None else (held[0],))))
        self.robot.set_arm(q)
        body = self.place_held(held[0], q, held[1], arm_set=True) if held is not None else None
        depth = self.robot.penetration(ignore, self.bodies.cabinet, self.handle_zones())
        if body is not None:
            rode = {self.bodies.movables[o] for o in riders}
            depth = max(depth, self.robot.body_penetration(body, ignore | rode | {body}))
        return depth

    def body_penetration(self, obj: str, obstacles=()) -> float:
        """Deepest penetration (m) of the movable object into the kitchen's fixed parts and
        into the movables ``obstacles`` (other movables and the hand do not count), in the
        current state."""
        self.solid((obj, *obstacles))
        pb.performCollisionDetection(physicsClientId=self.client)
        hit = {self.bodies.movables[o] for o in obstacles}
        ignore = set(self.bodies.movables.values()) - hit
        return self.robot.body_penetration(self.bodies.movables[obj], ignore)

    def movable(self, name: str):
        return self.arm.movable(name)

    # ------------------------------------------------------------ grasps
    def grasp_frame(self, obj: str, g) -> Frame:
        """The grasp point and hand orientation in the object's frame for grasp g = (yaw,
        height): the hand comes from direction yaw (about the object's axis) and closes at
        the height; the family (top, side) is the object's (see ``Movable``)."""
        position, rotation = grasp_frames(self.movable(obj), np.asarray(g, float)[None])
        return Frame(position[0], rotation[0])

    def tcp_target(self, obj: str, p: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grasp point and hand quaternion (world) holding the object at pose p = (x, y, z,
        yaw) with grasp g."""
        frame = Frame(np.asarray(p[:3], dtype=float), yaw_matrix(float(p[3]))) * self.grasp_frame(
            obj, g
        )
        return frame.position_and_quaternion()

    def handle_targets(self, drawer: str):
        """TCP poses grasping the drawer's handle closed and pulled open: the hand's z axis
        towards the cabinet (+x), the fingers closing vertically around the bar."""
        d = self.drawer(drawer)
        x = d.floor[0] - d.inner[0] / 2 - d.wall - HANDLE_STANDOFF + HANDLE_DEPTH
        pos = np.array([x, d.floor[1], d.floor[2] + d.inner[2] / 2])
        orn = HANDLE_GRASP.copy()
        return (pos, orn), (pos - np.array([self.scene.drawer_travel, 0, 0]), orn)

    def button_target(self, button: str):
        if button not in self.scene.buttons:
            raise InputError(
                f"kitchen world: unknown button '{button}' ({', '.join(self.scene.buttons)})"
            )
        b = self.scene.buttons[button]
        height = press_height(self.arm.robot.gripper.pressing_fingertip)
        return np.array([b.center[0], b.center[1], b.top + height]), DOWN.copy()

    def camera_at(self, station: str, camera) -> np.ndarray:
        """World position of a camera at ``camera`` (x forward, y left, z up from the floor)
        in the frame of the robot's base standing at the station."""
        st = self.scene.stations[station]
        c, s = np.cos(st.yaw), np.sin(st.yaw)
        x, y, z = camera
        return np.array([st.x + c * x - s * y, st.y + s * x + c * y, z])


def _shutdown(client: int, workdir) -> None:
    with contextlib.suppress(Exception):  # already gone at interpreter exit
        pb.disconnect(physicsClientId=client)
    workdir.cleanup()

"""The robot on its mobile base as arrays: what inference asks of the robot, for whole batches
of samples and without PyBullet — the hand's pose (batched forward kinematics from the URDF
the physics loads), the deepest penetration of the arm and of what it holds into the kitchen
and into itself (the sphere model against the scene's boxes), IK (damped least squares from
several starts at once, preferring solutions clear of the kitchen).

Configurations are the robot's arm joints (its DOF, ``RobotSpec.arm``); the gripper is open
(``Gripper.open``) in every check, as the physics validation has it. Poses are world frame;
the arm's root frame is the station's, moved by the robot's mount (``obstacles.root_frame``);
the hand's pose is the tool point's (``RobotSpec.tool``)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ...errors import InputError
from ..robots.collision import Boxes, CollisionModel, Held
from ..robots.ik import nearest_turns, pose_error, solve
from ..robots.kernels import chain_arrays, link_frame
from ..robots.kinematics import Chain
from ..robots.spec import RobotSpec
from ..robots.spheres import SphereModel
from .arm_obstacles import REACH, ArmObstacles
from .geometry import yaw_matrices
from .handle_sweep import straddles, turned_from_grip
from .obstacles import BASE, HANDLE, base_box, drawer_boxes, fixed_boxes, handle_boxes, root_frame
from .scene import Movable, Scene
from .shapes import carrier_part_boxes, cloud, convex_cylinders, load_envelope

# Hand pointing down (z of the gripper towards -z of the world), fingers along world y.
DOWN = np.array([1.0, 0.0, 0.0, 0.0])  # quaternion (x, y, z, w)
DOWN_MATRIX = np.diag([1.0, -1.0, -1.0])
# link groups: the root stands on the base; the hand and fingers may touch the handle bars
ARM_LINKS, HAND_LINKS, ROOT_LINK = 0, 1, 2
IK_ITERATIONS = 60  # damped least-squares steps (benchmarks/geometry.py: ik_ms, ik_success)
RETRY_ROUNDS = 2
# rad a joint may turn between a posture and its pre-grasp 8 cm back and still be the same
# motion: the pre-grasps of the steps that worked turned joints 0.1-0.77 rad; another IK
# branch is π or more away (a half turn of a joint)
SAME_BRANCH = np.pi / 2
# rad within which, on every joint, two postures are one (IK solutions to one target closer
# than this are the same solution: generators._ik_fixed)
DISTINCT_POSTURE = 0.1


def _allowed() -> np.ndarray:
    allowed = np.zeros((3, 4), dtype=bool)
    allowed[HAND_LINKS, HANDLE] = True  # the hand grasps handles; drawers' walls are walls
    allowed[ROOT_LINK, BASE] = True
    return allowed


def grasp_frames(m: Movable, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Grasp points (N, 3) and hand rotations (N, 3, 3) in the object's frame for grasps g
    (N, 2) = (yaw, height): the batched ``KitchenSession.grasp_frame``."""
    a, h = g[:, 0], g[:, 1]
    n = len(g)
    position = np.column_stack([np.zeros(n), np.zeros(n), h])
    c, s = np.cos(a), np.sin(a)
    if m.grasp == "top":  # over the axis, pointing down, turned by the yaw
        return position, yaw_matrices(a) @ DOWN_MATRIX
    # side: horizontal, approaching the axis, the fingers closing across the body
    approach = np.column_stack([-c, -s, np.zeros(n)])
    fingers = np.column_stack([s, -c, np.zeros(n)])
    return position, np.stack([np.cross(fingers, approach), fingers, approach], axis=2)


@dataclass
class KitchenArm(ArmObstacles):
    scene: Scene
    chain: Chain
    model: CollisionModel
    robot: RobotSpec
    _boxes: dict = field(default_factory=dict, repr=False)  # (station, drawer) -> Boxes
    _points: dict = field(default_factory=dict, repr=False)  # object -> points, chunks
    _obstacles: dict = field(default_factory=dict, repr=False)  # object -> Obstacle

    @cached_property
    def _arrays(self) -> tuple[np.ndarray, ...]:
        """The chain as the kernels' arrays (``link_frame``)."""
        return chain_arrays(self.chain)

    @classmethod
    def load(cls, scene: Scene, robot: RobotSpec, never_colliding: bool = True) -> KitchenArm:
        """The robot's model for the scene; ``never_colliding``: skip the link pairs the
        sphere data says never touch (False: check every pair, as the script that finds them
        must)."""
        description = robot.description
        chain = Chain.of(description, robot.arm_joints, robot.gripper_values(robot.gripper.open))
        spheres = SphereModel.load(description, robot.spheres)
        groups = {-1: ROOT_LINK, **{k: HAND_LINKS for k in robot.hand_links}}
        ignored = robot.ignored_link_pairs | (spheres.never if never_colliding else frozenset())
        model = CollisionModel.build(
            chain,
            spheres,
            groups,
            _allowed(),
            set(ignored),
            set(robot.holding_links),
            robot.self_inset,
        )
        return cls(scene, chain, model, robot)

    @property
    def dof(self) -> int:
        return len(self.chain.active)

    @property
    def home(self) -> np.ndarray:
        return self.robot.home

    @property
    def lower(self) -> np.ndarray:
        return self.chain.lower

    @property
    def upper(self) -> np.ndarray:
        return self.chain.upper

    # ------------------------------------------------------------ frames
    def to_root(self, station: str) -> tuple[np.ndarray, np.ndarray]:
        """(rotation, translation) from the world into the arm's root frame at the station."""
        if station not in self.scene.stations:
            raise InputError(
                f"kitchen world: unknown station '{station}' ({', '.join(self.scene.stations)})"
            )
        return root_frame(self.scene.stations[station], self.robot.mount)

    def movable(self, name: str) -> Movable:
        if name not in self.scene.movables:
            raise InputError(
                f"kitchen world: unknown object '{name}' ({', '.join(self.scene.movables)})"
            )
        return self.scene.movables[name]

    def tool_frame(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rotations (N, 3, 3) and positions (N, 3) of the tool point at each q (N, dof),
        root frame: its link's frame moved by the tool's offset."""
        tool = self.robot.tool
        rotation, position = link_frame(self._arrays, self.robot.tcp_link, q)
        if tool.xyz.any():
            position = position + rotation @ tool.xyz
        return rotation, position

    def tcp(self, q: np.ndarray, station: str) -> tuple[np.ndarray, np.ndarray]:
        """World positions (N, 3) and rotations (N, 3, 3) of the grasp point at each q."""
        rotation, position = self.tool_frame(q)
        r, t = self.to_root(station)
        return (position - t) @ r, np.einsum("ji,njk->nik", r, rotation)

    def tcp_targets(self, obj: str, p: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grasp points and hand rotations (world) holding the object at poses p (N, 4) with
        grasps g (N, 2)."""
        return self.hand_targets(obj, p[:, :3], yaw_matrices(p[:, 3]), g)

    def hand_targets(
        self, obj: str, positions: np.ndarray, rotations: np.ndarray, g: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Grasp points and hand rotations (world) holding the object, its frames at
        ``positions`` (N, 3) / ``rotations`` (N, 3, 3), with grasps g (N, 2)."""
        gp, gr = grasp_frames(self.movable(obj), g)
        return positions + np.einsum("nij,nj->ni", rotations, gp), rotations @ gr

    def held_frames(self, obj: str, q: np.ndarray, g: np.ndarray, station: str):
        """World frames (positions, rotations) of the object held with grasps g at q."""
        hp, hr = self.tcp(q, station)
        gp, gr = grasp_frames(self.movable(obj), g)
        rot = hr @ np.swapaxes(gr, 1, 2)
        return hp - np.einsum("nij,nj->ni", rot, gp), rot

    # ------------------------------------------------------------ collisions
    def boxes(self, station: str, drawer: str | None) -> Boxes:
        """The kitchen's fixed parts within reach of the station, in the arm's root frame,
        with the cabinet's drawers as ``drawer`` says, and the mobile base."""
        key = (station, drawer)
        if key not in self._boxes:
            r, t = self.to_root(station)
            world = Boxes.concat([fixed_boxes(self.scene), drawer_boxes(self.scene, drawer)])
            near = world.transformed(r, t).near(np.zeros(3), REACH)
            self._boxes[key] = Boxes.concat([near, base_box(self.robot.mount)])
        return self._boxes[key]

    def bars(self, station: str, drawer: str | None) -> list[Boxes]:
        """The drawers' handle bars within reach of the station (root frame, one Boxes a
        bar), the drawers as ``drawer`` says."""
        key = ("bars", station, drawer)
        if key not in self._boxes:
            r, t = self.to_root(station)
            bars = handle_boxes(self.scene, drawer).transformed(r, t).near(np.zeros(3), REACH)
            fields = (bars.centre, bars.rotation, bars.half, bars.group)
            self._boxes[key] = [
                Boxes(*(x[b : b + 1] for x in fields)) for b in range(len(bars.centre))
            ]
        return self._boxes[key]

    @cached_property
    def _hand_model(self) -> CollisionModel:
        """The hand alone against the handle bars: every other pair allowed, no self-pairs."""
        allowed = np.ones_like(self.model.allowed)
        allowed[HAND_LINKS, HANDLE] = False
        return replace(self.model, allowed=allowed, self_pairs=np.zeros((0, 2), dtype=np.int64))

    def bar_sweep(
        self, paths: np.ndarray, station: str, drawer: str | None, cap: float, floor: float
    ) -> np.ndarray | None:
        """Deepest penetration (m) of the hand into the handle bars along each path (N, S,
        dof) at the states where it does not straddle the bar (``straddles``: handle_sweep.py),
        signed down to -floor as ``penetration``; None where no bar is within reach. Only
        the states whose grasp point is within the hand's reach of a bar are checked."""
        bars = self.bars(station, drawer)
        if not bars:
            return None
        n, s = paths.shape[:2]
        flat = paths.reshape(-1, self.dof)
        rotation, position = self.tool_frame(flat)  # the root frame
        centre = np.concatenate([b.centre for b in bars])
        axes = np.concatenate([b.rotation for b in bars])
        half = np.concatenate([b.half for b in bars])
        local = np.einsum("nbk,bkj->nbj", position[:, None] - centre[None], axes)  # bar axes
        near = np.linalg.norm(local, axis=2) < self._hand_reach + np.linalg.norm(half, axis=1)
        rows = np.flatnonzero(near.any(axis=1))
        out = np.full(n * s, -floor)
        if not len(rows):
            return out.reshape(n, s).max(axis=1)
        r, _ = self.to_root(station)
        turned = turned_from_grip(np.einsum("ji,njk->nik", r, rotation[rows]))
        for b, bar in enumerate(bars):
            pad = self.robot.gripper.pad_half_width
            astride = straddles(local[rows, b], half[b], turned, pad)
            counted = rows[near[rows, b] & ~astride]
            if len(counted):
                depth = self._hand_model.penetration(flat[counted], bar, None, cap, floor)
                out[counted] = np.maximum(out[counted], depth)
        return out.reshape(n, s).max(axis=1)

    @cached_property
    def _hand_reach(self) -> float:
        """How far (m) from the grasp point any sphere of the hand reaches, at any q."""
        q = np.zeros((1, self.dof))
        _, tcp_p = self.tool_frame(q)
        far = 0.0
        for link in np.flatnonzero(self._hand_model.link_group == HAND_LINKS):
            r, p = link_frame(self._arrays, link - 1, q)
            spheres = self.model.spheres
            mine = spheres.link == link - 1
            centres = np.einsum("ij,nj->ni", r[0], spheres.centre[mine]) + p[0]
            reach = np.linalg.norm(centres - tcp_p[0], axis=1) + spheres.radius[mine]
            far = max(far, float(reach.max(initial=0.0)))
        return far

    def held_points(self, obj: str, g: np.ndarray) -> Held:
        """The object's surface points (its frame, chunked once an object) — a carrier's with
        its load's (``load_envelope``) — and, per grasp, the object's frame in the grasp
        point's: the inverse of the grasp frame."""
        if obj not in self._points:
            points, depth = cloud(self.movable(obj))
            envelope = load_envelope(self.scene, obj)
            if envelope is not None:
                points = np.concatenate([points, envelope[0]])
                depth = np.concatenate([depth, envelope[1]])
            self._points[obj] = (points, *Held.chunks(points), depth)
        points, centre, radius, depth = self._points[obj]
        gp, gr = grasp_frames(self.movable(obj), np.atleast_2d(g))
        rotation = np.swapaxes(gr, 1, 2)
        # in the tool link's frame: the tool point's offset in it, then the grasp's
        offset = self.robot.tool.xyz - np.einsum("nij,nj->ni", rotation, gp)
        m = self.movable(obj)
        boxes = None
        if m.rim:
            centre_b, rotation_b, half_b = carrier_part_boxes(m)
            boxes = Boxes(centre_b, rotation_b, half_b, np.zeros(len(half_b), dtype=np.int64))
        cylinders = convex_cylinders(self.scene, obj)
        link = self.robot.tcp_link
        return Held(points, centre, radius, rotation, offset, link, depth, cylinders, boxes)

    def penetration(
        self,
        paths: np.ndarray,
        station: str,
        drawer: str | None = None,
        held: tuple[str, np.ndarray] | Held | None = None,
        cap: float = np.inf,
        floor: float = 0.0,
    ) -> np.ndarray:
        """Deepest penetration (m) of the arm — and of ``held`` = (object, grasps (N, 2), one
        a path; or their ``held_points``) — into the kitchen and into itself along each path
        (N, S, dof), or at each configuration (N, dof); movables are not obstacles, the hand may
        touch the drawers' handle bars where it is turned as a grip (``bar_sweep``). With ``floor``, signed down to -floor (a clear path:
        minus its clearance)."""
        points = held if held is None or isinstance(held, Held) else self.held_points(*held)
        paths = np.asarray(paths, dtype=float)
        depth = self.model.penetration(paths, self.boxes(station, drawer), points, cap, floor)
        swept = self.bar_sweep(
            paths if paths.ndim == 3 else paths[:, None], station, drawer, cap, floor
        )
        return depth if swept is None else np.maximum(depth, swept)

    def joint_reach(self, held: tuple[str, np.ndarray] | Held | None = None) -> np.ndarray:
        """(dof,) per joint, how far from its axis anything it moves may be (m): the arm's
        spheres and the held object's points (``CollisionModel.joint_reach``)."""
        points = held if held is None or isinstance(held, Held) else self.held_points(*held)
        return self.model.joint_reach(points)

    # ------------------------------------------------------------ inverse kinematics
    def inverse(
        self,
        target_p: np.ndarray,
        target_r: np.ndarray,
        station: str,
        rng: np.random.Generator,
        near: np.ndarray | None = None,
        restarts: int = 4,
        tolerance: float = 0.004,
        clear_of: str | bool | None = False,
        clearance: float = 0.002,
        shared_restarts: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """IK for targets (N, 3) / (N, 3, 3) (world): from ``near`` (N, dof) or (dof,) (else the
        home posture) first; the targets that start missed from ``restarts`` − 1 random
        postures; those still missed from ``restarts`` more, up to RETRY_ROUNDS times
        (PyBullet's IK, before, restarted until it succeeded). A solution counts when within
        ``tolerance`` (pose error, m + 0.05 m/rad) and clear of the kitchen with its drawers
        as ``clear_of`` says (unless that is False); one that is not clear counts as
        ``tolerance`` worse. Returns each target's first solution that counts, else its least
        wrong one, and that error (N,). ``shared_restarts``: every missed target restarts
        from the same random postures (one target's draws), so each target's solution is a
        function of that target alone, not of the batch it comes in — as a constraint's
        value must be (an approach found for a candidate among ten and not for it alone
        left SS-Replan*'s binding of serve-meal seed 7 violated)."""
        target_p, target_r = np.atleast_2d(target_p), np.asarray(target_r).reshape(-1, 3, 3)
        n = len(target_p)
        r, t = self.to_root(station)
        root_p, root_r = target_p @ r.T + t, np.einsum("ij,njk->nik", r, target_r)
        first = np.broadcast_to(self.home if near is None else near, (n, self.dof))[:, None]
        q, score = self._solve(root_p, root_r, first, station, tolerance, clear_of, clearance)
        # the targets the first start missed: the other starts, then RETRY_ROUNDS more rounds
        for attempt in range(1 + RETRY_ROUNDS):
            missed = np.flatnonzero(score >= tolerance)
            if not len(missed) or restarts < 2:
                break
            count = restarts - 1 if attempt == 0 else restarts
            draws = 1 if shared_restarts else len(missed)
            again = rng.uniform(self.lower, self.upper, (draws, count, self.dof))
            again = np.broadcast_to(again, (len(missed), count, self.dof))
            q2, s2 = self._solve(
                root_p[missed], root_r[missed], again, station, tolerance, clear_of, clearance
            )
            better = s2 < score[missed]
            q[missed[better]], score[missed[better]] = q2[better], s2[better]
        return nearest_turns(q, first[:, 0], self.chain), score

    def _solve(self, root_p, root_r, starts, station, tolerance, clear_of, clearance):
        """Each target's first solution (in the order of its starts) within tolerance and
        clear, else its least wrong (not clear counting as ``tolerance`` worse)."""
        tcp, tool = self.robot.tcp_link, self.robot.tool.xyz
        result = solve(self.chain, tcp, root_p, root_r, starts, IK_ITERATIONS, tool=tool)
        score = result.error.copy()
        if clear_of is not False:
            flat = result.q.reshape(-1, self.dof)
            ok = result.error.reshape(-1) < tolerance
            depth = np.zeros(len(flat))
            depth[ok] = self.penetration(flat[ok], station, clear_of, cap=clearance)
            score += tolerance * (depth >= clearance).reshape(score.shape)
        good = score < tolerance
        pick = np.where(good.any(axis=1), np.argmax(good, axis=1), np.argmin(score, axis=1))
        rows = np.arange(len(root_p))
        return result.q[rows, pick], score[rows, pick]

    def pose_errors(
        self, q: np.ndarray, station: str, target_p: np.ndarray, target_r: np.ndarray
    ) -> np.ndarray:
        """Pose error (m + 0.05 m/rad) of the hand at each q from its target."""
        position, rotation = self.tcp(q, station)
        return pose_error(position, rotation, target_p, target_r)

    def backed_off(
        self,
        q: np.ndarray,
        distance: float,
        station: str,
        rng: np.random.Generator,
        shared_restarts: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Configurations near each q (N, dof) with the hand ``distance`` back along its
        approach axis (the gripper's z), same orientation — pre-grasp and retreat postures —
        and whether each was found: within 1 cm, and on q's IK branch (no joint more than
        SAME_BRANCH from q's). A restart lands on another branch at grips near the joint
        limits (a joint wrapped by 2π: 5.5 rad away), and the line in from there swung the
        arm through itself (link 1 against links 5-6, 36-77 mm deep, seen on close-drawer's grip
        at drawer2: seven hits in a row)."""
        position, rotation = self.tcp(q, station)
        back = position - distance * rotation[:, :, 2]
        out, err = self.inverse(
            back, rotation, station, rng, near=q, restarts=2, shared_restarts=shared_restarts
        )
        same = np.max(np.abs(out - np.atleast_2d(q)), axis=1) <= SAME_BRANCH
        return out, (err < 0.01) & same


__all__ = ["DOWN", "KitchenArm", "grasp_frames", "yaw_matrices"]

"""Deepest penetration of a sphere-covered robot — and of an object it holds — into a scene of
boxes and into itself, for whole batches of paths in one call.

One numba kernel does a configuration's work in a loop: forward kinematics along the chain,
then for each link a bounding-sphere test against each box before its spheres are tested,
self-collision between the link pairs that may touch, and the held object's surface points
against the boxes and the arm. A path (S states) stops at its first state as deep as ``cap``:
a path that deep is rejected whatever the rest of it does. Link index -1 (the root) is
stored at position 0 of the kernel's link arrays, link i at i + 1 (the kernel:
``collision_kernel``).

Penetration of a sphere into a box is the sphere's radius minus the signed distance of its
centre to the box (negative inside): exact for a sphere, and the spheres cover the links'
collision hulls (``scripts/fit_spheres.py``), so the arm's depth is never under-estimated by
more than numerical noise. The held object is a cloud of points on its surface (radius 0):
its depth is the deepest of those points, which misses a box corner poking in between them by
at most the points' spacing."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .collision_kernel import box_rows, deepest
from .kernels import FIXED, PRISMATIC, REVOLUTE, kernel_array
from .kinematics import Chain
from .obstacle_kernel import obstacle_deepest
from .spheres import SphereModel

# Two links' spheres overlap by the sum of their overshoots (each 9-15 mm on the Panda's arm)
# before their hulls touch. On 3000 random postures at the start station (PyBullet: 16 % in
# self-contact) the share of each link's mean overshoot the self-test insets its spheres by
# gives: 0 → false-collision 23 %; 0.6 → 4.5 %, 0.8 → 2.5 %, 1.0 → 1.2 %, false-free 0 % up
# to 0.8 and 0.1 % at 1.0. Inference steers to the edge of what the model allows: at 1.0 it
# bound serve-meal with the wrist 4 mm into the hand; at 0.6 the folded postures the pulled
# middle drawer needs were refused. 0.8 it is (tests/test_geometry.py; docs/kitchen.md)
SELF_INSET = 0.8


@dataclass(frozen=True)
class Boxes:
    """Oriented boxes in the robot's root frame: ``centre`` (B, 3), ``rotation`` (B, 3, 3)
    (box axes as columns), ``half`` (B, 3) half extents, ``group`` (B,) an integer each (which
    parts of the robot may touch it: ``CollisionModel.allowed``)."""

    centre: np.ndarray
    rotation: np.ndarray
    half: np.ndarray
    group: np.ndarray

    @cached_property
    def rows(self) -> np.ndarray:
        """The kernel's (15, B) array (``collision_kernel.box_rows``), made once a Boxes."""
        return box_rows(self.centre, self.rotation, self.half)

    @cached_property
    def kernel_group(self) -> np.ndarray:
        return kernel_array(self.group, np.int64)

    @classmethod
    def empty(cls) -> Boxes:
        return cls(np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros(0, np.int64))

    @classmethod
    def concat(cls, parts: list[Boxes]) -> Boxes:
        parts = [p for p in parts if len(p.centre)] or [cls.empty()]
        return cls(*(np.concatenate([getattr(p, f) for p in parts]) for f in
                     ("centre", "rotation", "half", "group")))  # fmt: skip

    def transformed(self, rotation: np.ndarray, translation: np.ndarray) -> Boxes:
        """The boxes expressed in another frame: x' = rotation · x + translation."""
        return Boxes(
            self.centre @ rotation.T + translation,
            np.einsum("ij,bjk->bik", rotation, self.rotation),
            self.half,
            self.group,
        )

    def near(self, point: np.ndarray, reach: float) -> Boxes:
        """The boxes some part of which lies within ``reach`` of ``point``."""
        d = np.abs(np.einsum("bji,bj->bi", self.rotation, point - self.centre)) - self.half
        far = np.linalg.norm(np.maximum(d, 0.0), axis=1) > reach
        keep = ~far
        return Boxes(self.centre[keep], self.rotation[keep], self.half[keep], self.group[keep])


CHUNK = 16  # consecutive points of a held cloud share a bounding sphere
# m: how much deeper than its deepest point a held object may be in a box its points reach
# — the worst under-estimate measured on the states of planned motions before the correction
# (benchmarks/geometry.py, every packaged kitchen plan, seeds 0-9, both algorithms: 4.84 mm,
# the held pear's bottom edge over the saucepan's 8 mm wall), rounded up to the millimetre
EDGE_PAD = 0.005


@dataclass(frozen=True)
class Held:
    """An object the robot holds: surface points (H, 3) in the object's own frame, in chunks of
    CHUNK consecutive points with bounding spheres (centres (C, 3), radii (C,)) — neighbours on
    the surface should be neighbours in the cloud, or the chunks' spheres cull nothing — and,
    per row of a batch (each row's grasp), the object's frame in the frame of ``link``:
    ``rotation`` (R, 3, 3), ``offset`` (R, 3)."""

    points: np.ndarray
    chunk_centre: np.ndarray
    chunk_radius: np.ndarray
    rotation: np.ndarray
    offset: np.ndarray
    link: int
    # (H,) each point's depth below the object's surface (0 on it): a box or sphere that
    # reaches a point penetrates the object at least that deep
    depth: np.ndarray | None = None
    # the convex parts the object is made of, its frame: solid cylinders along its z axis
    # (C, 5: radius, height, bottom centre) and boxes: a box its points reach is corrected
    # for the edges and thin walls the points read short, up to EDGE_PAD (edge_kernel)
    cylinders: np.ndarray | None = None
    part_boxes: Boxes | None = None

    @staticmethod
    def chunks(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bounding spheres (centres, radii) of each CHUNK consecutive points."""
        out_c, out_r = [], []
        for start in range(0, len(points), CHUNK):
            part = points[start : start + CHUNK]
            centre = (part.max(axis=0) + part.min(axis=0)) / 2
            out_c.append(centre)
            out_r.append(float(np.max(np.linalg.norm(part - centre, axis=1))) + 1e-9)
        return np.array(out_c).reshape(-1, 3), np.array(out_r)


@dataclass(frozen=True)
class Obstacle:
    """A movable object as an obstacle, in its own frame (origin at its bottom centre, z up):
    a solid upright cylinder standing on the origin (``cylinder`` = (radius, height)) and
    boxes (``boxes``), either or both; ``reach``: how far from the origin any of it is."""

    cylinder: tuple[float, float] | None = None
    boxes: Boxes | None = None

    @cached_property
    def reach(self) -> float:
        far = 0.0
        if self.cylinder is not None:
            far = float(np.hypot(*self.cylinder))
        if self.boxes is not None and len(self.boxes.centre):
            corners = np.abs(self.boxes.centre) + np.einsum(
                "bij,bj->bi", np.abs(self.boxes.rotation), self.boxes.half
            )
            far = max(far, float(np.max(np.linalg.norm(corners, axis=1))))
        return far

    @cached_property
    def kernel_shape(self) -> tuple[np.ndarray, np.ndarray]:
        cylinder = np.zeros(2) if self.cylinder is None else np.asarray(self.cylinder, float)
        boxes = np.zeros((15, 0)) if self.boxes is None else self.boxes.rows
        return cylinder, boxes


@dataclass(frozen=True)
class CollisionModel:
    """A robot's chain and spheres as the kernel's arrays, with the collision rules: which
    link groups may touch which box groups, which link pairs are checked for self-collision."""

    chain: Chain
    spheres: SphereModel
    link_group: np.ndarray  # (L + 1,) group of each link (position 0: the root)
    allowed: np.ndarray  # (link groups, box groups) bool: True = contact allowed, not counted
    self_pairs: np.ndarray  # (P, 2) link indices (kernel positions) checked against each other
    held_against: np.ndarray  # (L + 1,) bool: links a held object is checked against
    # kernel arrays
    origin_r: np.ndarray
    origin_t: np.ndarray
    axis: np.ndarray
    kind: np.ndarray
    parent: np.ndarray
    column: np.ndarray
    value: np.ndarray
    first: np.ndarray  # (L + 2,) spheres of link k (position) are first[k]:first[k + 1]
    centre: np.ndarray
    radius: np.ndarray
    # (S,) the radii the self-collision test uses: each sphere less SELF_INSET of its link's
    # mean overshoot (the boxes get the full radii)
    self_radius: np.ndarray
    bound_centre: np.ndarray  # (L + 1, 3) each link's bounding sphere, link frame
    bound_radius: np.ndarray

    @cached_property
    def local(self) -> np.ndarray:
        """(3, S) the spheres' centres, link frames, a row a coordinate (the kernel's)."""
        return kernel_array(self.centre.T)

    @classmethod
    def build(
        cls,
        chain: Chain,
        spheres: SphereModel,
        link_group: dict[int, int],
        allowed: np.ndarray,
        ignored_pairs: set[tuple[int, int]],
        held_ignores: set[int],
        self_inset: float | None = None,
    ) -> CollisionModel:
        """``link_group``: link index (-1 root) -> group, 0 where absent; ``ignored_pairs``:
        link pairs never checked for self-collision besides parent-child ones;
        ``held_ignores``: links a held object may touch (the hand that holds it);
        ``self_inset``: the self-test's inset (None: SELF_INSET)."""
        inset = SELF_INSET if self_inset is None else self_inset
        joints = chain.description.joints
        n = len(joints) + 1
        order = np.argsort(spheres.link + 1, kind="stable")
        s = spheres.subset(order)
        first = np.searchsorted(s.link + 1, np.arange(n + 1))
        bound_c, bound_r = np.zeros((n, 3)), np.zeros(n)
        for k in range(n):
            c, r = s.centre[first[k] : first[k + 1]], s.radius[first[k] : first[k + 1]]
            if len(c):
                mid = (c.max(0) + c.min(0)) / 2
                bound_c[k] = mid
                bound_r[k] = np.max(np.linalg.norm(c - mid, axis=1) + r)
        parents = np.array(chain.parents)
        pairs = []
        has = [first[k + 1] > first[k] for k in range(n)]
        for a in range(-1, n - 1):
            for b in range(a + 1, n - 1):
                adjacent = parents[b] == a or (a >= 0 and parents[a] == b)
                if has[a + 1] and has[b + 1] and not adjacent and (a, b) not in ignored_pairs:
                    pairs.append((a + 1, b + 1))
        column = {j: k for k, j in enumerate(chain.active)}
        kinds = {"fixed": FIXED, "prismatic": PRISMATIC}
        return cls(
            chain=chain,
            spheres=s,
            link_group=np.array([link_group.get(k - 1, 0) for k in range(n)], dtype=np.int64),
            allowed=np.ascontiguousarray(allowed, dtype=np.bool_),
            self_pairs=np.array(pairs, dtype=np.int64).reshape(-1, 2),
            held_against=np.array([(k - 1) not in held_ignores for k in range(n)]),
            origin_r=np.array([j.origin[:3, :3] for j in joints]),
            origin_t=np.array([j.origin[:3, 3] for j in joints]),
            axis=np.array([j.axis for j in joints]),
            kind=np.array([kinds.get(j.kind, REVOLUTE) for j in joints], dtype=np.int64),
            parent=parents.astype(np.int64),
            column=np.array([column.get(i, -1) for i in range(len(joints))], dtype=np.int64),
            value=np.array([chain.held.get(i, 0.0) for i in range(len(joints))]),
            first=first.astype(np.int64),
            centre=np.ascontiguousarray(s.centre),
            radius=np.ascontiguousarray(s.radius),
            self_radius=np.maximum(s.radius - inset * s.overshoot, 0.0),
            bound_centre=bound_c,
            bound_radius=bound_r,
        )

    @cached_property
    def _chain_reach(self) -> tuple[np.ndarray, np.ndarray]:
        """(joints, L + 1) how far along the chain each link's origin (kernel positions) is
        from each joint's (-inf where the link is not downstream of it), and (L + 1,) each
        link's farthest sphere centre from its origin."""
        n_joints = len(self.parent)
        step = np.linalg.norm(self.origin_t, axis=1) + np.where(
            self.kind == PRISMATIC, np.abs(self.value), 0.0
        )
        way = np.full((n_joints, n_joints + 1), -np.inf)
        for j in range(n_joints):  # a parent precedes its children
            if self.parent[j] >= j:
                raise ValueError("the chain's joints are not in parent-first order")
            if self.parent[j] >= 0:  # from each joint above: as far as to the parent's link
                way[:, j + 1] = way[:, self.parent[j] + 1] + step[j]
            way[j, j + 1] = 0.0
        extent = np.zeros(n_joints + 1)
        for k in range(n_joints + 1):
            c = self.centre[self.first[k] : self.first[k + 1]]
            extent[k] = np.max(np.linalg.norm(c, axis=1)) if len(c) else 0.0
        return way, extent

    def joint_reach(self, held: Held | None = None) -> np.ndarray:
        """(dof,) per active joint, a bound on the distance from its axis of every sphere
        centre (and held point) it moves: the chain's offsets from it summed up to each
        link, plus that link's farthest sphere centre (a rotation keeps lengths). Turning
        the joints by Δ moves any of them, and any clear pair's gap, by at most Σ reach |Δ|
        (each joint in turn moves a point by at most its distance from the axis × |Δ|)."""
        way, extent = self._chain_reach
        if held is not None:
            extent = extent.copy()
            far = np.max(np.linalg.norm(held.offset, axis=-1)) + np.max(
                np.linalg.norm(held.points, axis=1)
            )
            extent[held.link + 1] = max(extent[held.link + 1], far)
        reach = np.max(way + extent[None], axis=1)
        out = np.zeros(len(self.chain.active))
        active = self.column >= 0
        out[self.column[active]] = reach[active]
        return out

    def obstacle_penetration(
        self,
        paths: np.ndarray,
        rotation: np.ndarray,
        position: np.ndarray,
        obstacle: Obstacle,
        held: Held | None = None,
        exempt: np.ndarray | None = None,
        cap: float = np.inf,
        links: np.ndarray | None = None,
    ) -> np.ndarray:
        """Deepest penetration (m, >= 0) of the robot and of ``held`` along each path (N, S,
        dof) into the obstacle, its frame per path (``rotation`` (N, 3, 3), ``position``
        (N, 3), robot root frame); each path's states from ``exempt`` (N,) on not checked;
        ``links``: (L + 1,) which links count (kernel positions; None: all)."""
        paths = np.asarray(paths, dtype=float)
        if paths.ndim == 2:
            paths = paths[:, None]
        n = len(paths)
        held_c, held_rad = np.zeros(3), 0.0
        points, held_link, depth_in, chunk_c, chunk_r, held_r, held_p = _held_arrays(held, n)
        if held is not None:
            held_c = (points.max(axis=0) + points.min(axis=0)) / 2
            held_rad = float(np.max(np.linalg.norm(points - held_c, axis=1))) + 1e-9
        held_cylinders, held_parts = np.zeros((5, 0)), np.zeros((15, 0))
        if held is not None and held.cylinders is not None:
            held_cylinders = kernel_array(np.asarray(held.cylinders, float).reshape(-1, 5).T)
        if held is not None and held.part_boxes is not None:
            held_parts = held.part_boxes.rows
        if exempt is None:
            exempt = np.full(n, paths.shape[1])
        cylinder, boxes = obstacle.kernel_shape
        radius, bound_radius = self.radius, self.bound_radius
        if links is not None:  # a link left out: spheres that never reach anything
            bound_radius = np.where(links, self.bound_radius, -np.inf)
            owner = np.repeat(np.arange(len(links)), np.diff(self.first))
            radius = np.where(links[owner], self.radius, -np.inf)
        return obstacle_deepest(
            kernel_array(paths),
            self.origin_r, self.origin_t, self.axis, self.kind, self.parent, self.column,
            self.value, self.first, self.local, kernel_array(radius), self.bound_centre,
            kernel_array(bound_radius), kernel_array(points.T), kernel_array(chunk_c.T),
            kernel_array(chunk_r), kernel_array(depth_in), held_r, held_p, held_link, CHUNK,
            kernel_array(held_c), held_rad, kernel_array(np.broadcast_to(rotation, (n, 3, 3))),
            kernel_array(np.broadcast_to(position, (n, 3))), cylinder, boxes,
            obstacle.reach, kernel_array(exempt, np.int64), float(cap), held_cylinders,
            held_parts, EDGE_PAD,
        )  # fmt: skip

    def penetration(
        self,
        paths: np.ndarray,
        boxes: Boxes,
        held: Held | None = None,
        cap: float = np.inf,
        floor: float = 0.0,
    ) -> np.ndarray:
        """Deepest penetration (m, ≥ 0) along each path, (N, S, dof) → (N,); (N, dof)
        configurations → (N,). The held object's frame is per path (row i of ``held``).
        With ``floor`` > 0, signed: a path clear by c gets -min(c, floor) — its clearance,
        up to ``floor``."""
        paths = np.asarray(paths, dtype=float)
        if paths.ndim == 2:
            paths = paths[:, None]
        n = len(paths)
        cylinders, part_boxes = np.zeros((5, 0)), np.zeros((15, 0))
        if held is not None and held.cylinders is not None:
            cylinders = kernel_array(np.asarray(held.cylinders, dtype=float).reshape(-1, 5).T)
        if held is not None and held.part_boxes is not None:
            part_boxes = held.part_boxes.rows
        points, held_link, depth_in, chunk_c, chunk_r, held_r, held_p = _held_arrays(held, n)
        return deepest(
            kernel_array(paths),
            self.origin_r, self.origin_t, self.axis, self.kind, self.parent, self.column,
            self.value, self.first, self.local, self.radius, self.self_radius, self.bound_centre,
            self.bound_radius, self.link_group, self.allowed, self.self_pairs,
            self.held_against, boxes.rows, boxes.kernel_group, kernel_array(points.T),
            kernel_array(chunk_c.T), kernel_array(chunk_r), kernel_array(depth_in), held_r,
            held_p, held_link, CHUNK, float(cap), float(floor), cylinders, part_boxes,
            EDGE_PAD,
        )  # fmt: skip


__all__ = ["Boxes", "CollisionModel", "Held", "Obstacle"]


def _held_arrays(held: Held | None, n: int):
    """The held object's arrays as the kernels take them, for ``n`` paths: its points, the
    kernel position of the link holding it (-1: none), each point's depth below the surface,
    its chunks' centres and radii, and its pose in that link's frame per path."""
    if held is None:
        return (
            np.zeros((0, 3)),
            -1,
            np.zeros(0),
            np.zeros((0, 3)),
            np.zeros(0),
            np.zeros((n, 3, 3)),
            np.zeros((n, 3)),
        )
    points = held.points
    return (
        points,
        held.link + 1,
        np.zeros(len(points)) if held.depth is None else held.depth,
        held.chunk_centre,
        held.chunk_radius,
        kernel_array(np.broadcast_to(held.rotation, (n, 3, 3))),
        kernel_array(np.broadcast_to(held.offset, (n, 3))),
    )

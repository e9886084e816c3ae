"""The tabletop's geometry in numpy, no engine: the arm's kinematics, and how deep a motion
of the arm (and of the block it carries) goes into the obstacles and the table.

The world is a side view: x runs along the table, z up, the table's top is z = 0. Every
function takes rows of samples (a leading ``(M, …)`` axis, or more) and returns as many.
Collisions are exact at the states a motion is checked at (segments and boxes, no sampled
points), and a motion's clearance covers what happens between them (``motion_depth``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shycobra_cli.worlds.via_points import dense_path, knots

# The suction cup at the arm's tip: it seals on a block's top face when all of it is on the
# face (its centre within the half width less CUP_RADIUS of the block's centre) and its
# spring, CUP_TRAVEL long, reaches the face.
CUP_RADIUS = 0.01  # m
CUP_TRAVEL = 0.01  # m


@dataclass(frozen=True)
class Arm:
    """Two revolute joints in the x-z plane: the shoulder at ``base``, then two links."""

    base: np.ndarray  # (2,) the shoulder's (x, z), m
    links: np.ndarray  # (2,) the links' lengths, m
    limits: np.ndarray  # (2, 2) rows: joint; columns: lower, upper (rad)


@dataclass(frozen=True)
class Block:
    width: float  # m, along x
    height: float  # m
    at: float  # where the simulation has its centre (x, m); the robot knows its belief only


@dataclass(frozen=True)
class Region:
    """A stretch of the table, ``low`` to ``high`` along x (m)."""

    low: float
    high: float

    def overhang(self, block: Block, x: np.ndarray) -> np.ndarray:
        """How far a block centred at ``x`` (...,) sticks out of the region: 0 inside (m)."""
        half = block.width / 2
        return np.maximum(self.low + half - x, 0.0) + np.maximum(x - (self.high - half), 0.0)


@dataclass
class Tabletop:
    """What the tabletop holds: the arm, the stretch of table poses lie on, the blocks, the
    regions and the box obstacles standing on the table (``TabletopWorld`` reads them from
    a problem; the constraints and the executor compute with them)."""

    arm: Arm
    table: Region
    blocks: dict[str, Block] = field(default_factory=dict)
    regions: dict[str, Region] = field(default_factory=dict)
    # the obstacles' lower and upper corners (x, z): (B, 2) each
    obstacles_low: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    obstacles_high: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def block(self, name: str) -> Block:
        return self.blocks[name]  # TabletopWorld.from_spec checks every block is described

    def region(self, name: str) -> Region:
        return self.regions[name]

    def motion_depth(
        self,
        q0: np.ndarray,
        t: np.ndarray,
        q1: np.ndarray,
        states: int,
        clearance: float,
        held: tuple[Block, np.ndarray] | None = None,
        swept: bool = True,
    ) -> np.ndarray:
        """How deep the motions q0 → t → q1 (rows) go into the world, checked at ``states``
        states a segment: the arm's links into an obstacle or below the table, a block
        ``held`` (the block, the cup's offset from its centre, (M,)) into an obstacle; (M,)
        m, 0 where each keeps ``clearance`` from them. ``swept``: the clearance is grown by
        half the farthest any point moves between two checked states, so that a motion
        clear at those states is clear all along (between two checked states a point is
        never farther than half its travel from where one of them has it). A carried block's bottom meets the table where
        it is put down, so only the arm is kept above the table."""
        elbow, tip = forward(self.arm, dense_path(q0, t, q1, states))  # (M, S, 2) each
        shoulder = np.broadcast_to(self.arm.base, elbow.shape)
        signed = -np.minimum(elbow[..., 1], tip[..., 1])  # the table's top is z = 0
        if held is not None:
            block, grasp = held
            centre = tip[..., 0] - grasp[:, None]
            held_low = np.stack([centre - block.width / 2, tip[..., 1] - block.height], axis=-1)
            held_high = np.stack([centre + block.width / 2, tip[..., 1]], axis=-1)
        for low, high in zip(self.obstacles_low, self.obstacles_high):
            signed = np.maximum(signed, segment_depth(shoulder, elbow, low, high))
            signed = np.maximum(signed, segment_depth(elbow, tip, low, high))
            if held is not None:
                signed = np.maximum(signed, box_overlap(held_low, held_high, low, high))
        margin = clearance
        if swept:
            margin = margin + self.travel(q0, t, q1, states, held[0] if held else None) / 2
        return np.maximum(signed.max(axis=-1) + margin, 0.0)

    def travel(self, q0, t, q1, states: int, held: Block | None = None) -> np.ndarray:
        """The farthest any point of the arm (or of the block ``held``) moves between two
        checked states of each motion (M,), m: a point r1 from the shoulder and r2 from the
        elbow moves at most r1 |Δq1| + r2 |Δq2| while the joints move by Δq."""
        extra = 0.0 if held is None else float(np.hypot(held.width, held.height))
        l1, l2 = self.arm.links
        reach = np.array([l1 + l2 + extra, l2 + extra])
        steps = np.abs(np.diff(knots(q0, t, q1), axis=1)) / states  # (M, segments, 2)
        return (steps @ reach).max(axis=-1)


def forward(arm: Arm, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The elbow and the tip (the suction cup) at configurations ``q`` (..., 2): each
    (..., 2). Joint 1 is the angle of link 1 from +x; joint 2 that of link 2 from link 1."""
    a1 = q[..., 0]
    a12 = a1 + q[..., 1]
    elbow = arm.base + arm.links[0] * np.stack([np.cos(a1), np.sin(a1)], axis=-1)
    tip = elbow + arm.links[1] * np.stack([np.cos(a12), np.sin(a12)], axis=-1)
    return elbow, tip


def inverse(arm: Arm, target: np.ndarray, elbow_up: np.ndarray) -> np.ndarray:
    """Configurations (n, 2) that put the tip at ``target`` (n, 2), the elbow above the line
    shoulder → target where ``elbow_up`` (n,) is True. A target out of reach gets the arm
    stretched (or folded) towards it: the nearest the tip gets."""
    l1, l2 = arm.links
    d = target - arm.base
    c2 = (np.sum(d * d, axis=-1) - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    q2 = np.where(elbow_up, -1.0, 1.0) * np.arccos(np.clip(c2, -1.0, 1.0))
    q1 = np.arctan2(d[:, 1], d[:, 0]) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return np.stack([q1, q2], axis=-1)


def segment_depth(a: np.ndarray, b: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """How deep the segments a → b (..., 2) go into the box ``low``/``high`` (2,): the most
    any point of one lies inside, as its distance to the nearest face; negative outside (minus
    the largest of the distances along x and z to the box), so that ``depth + c`` is the
    depth in the box grown by c on every side. Exact: along the segment the depth is the
    least of four linear functions, one a face, whose maximum is at an end of the segment or
    where two of them cross."""
    d = b - a
    c = np.stack(
        [a[..., 0] - low[0], high[0] - a[..., 0], a[..., 1] - low[1], high[1] - a[..., 1]], -1
    )
    k = np.stack([d[..., 0], -d[..., 0], d[..., 1], -d[..., 1]], axis=-1)
    i, j = np.triu_indices(4, 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        crossings = np.nan_to_num(np.clip((c[..., j] - c[..., i]) / (k[..., i] - k[..., j]), 0, 1))
    ends = np.broadcast_to(np.array([0.0, 1.0]), (*c.shape[:-1], 2))
    s = np.concatenate([ends, crossings], axis=-1)  # (..., 8) candidates along the segment
    return (c[..., None, :] + s[..., :, None] * k[..., None, :]).min(axis=-1).max(axis=-1)


def box_overlap(low: np.ndarray, high: np.ndarray, box_low: np.ndarray, box_high: np.ndarray):
    """How deep the boxes ``low``/``high`` (..., 2) go into the box ``box_low``/``box_high``
    (2,), signed as ``segment_depth``: the smaller of their overlaps along x and z."""
    return (np.minimum(high, box_high) - np.maximum(low, box_low)).min(axis=-1)

"""How the batched robot model agrees with PyBullet, the oracle: the same configurations (and
paths, holding an object or not) checked by both, the disagreements counted.

A configuration is *false-free* when the batched model calls it clear (below ``clear``) but
PyBullet finds it deeper than ``deep``; *false-collision* when the batched model rejects it
(``clear`` or deeper) and PyBullet finds no penetration at all. Used by the tests and by
``benchmarks/geometry.py``."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...plugins import REGISTRY
from ..via_points import dense_path
from .session import KitchenSession
from .validation import COLLISION_TOLERANCE

CLEAR = 0.002  # m: what the generators and the validation accept as clear
DEEP = 0.002  # m: PyBullet depth past which a configuration the model calls clear is wrong
# the states the kitchen's checks use: every station, the cabinet with each drawer state
STATES = (
    ("start", None),
    ("cabinet", None),
    ("cabinet", "drawer1"),
    ("cabinet", "drawer2"),
    ("cabinet", "*"),
    ("sink", None),
    ("stove", None),
    ("dining", None),
)


@dataclass(frozen=True)
class Agreement:
    station: str
    drawer: str | None
    held: str | None
    checked: int
    colliding: int  # PyBullet deeper than ``deep``
    false_free: int
    false_collision: int
    batched_s: float
    pybullet_s: float

    @property
    def false_free_rate(self) -> float:
        return self.false_free / self.checked

    @property
    def false_collision_rate(self) -> float:
        return self.false_collision / self.checked


def compare(
    world: KitchenSession,
    station: str,
    drawer: str | None,
    configs: np.ndarray,
    held: tuple[str, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Depths of each configuration (N, dof) by the batched model and by PyBullet, and the
    seconds each took; ``held`` = (object, grasps (N, 2)) for both."""
    first = None if held is None else (held[0], held[1][:1])
    world.arm.penetration(configs[:1], station, drawer, first)  # compiled before it is timed
    start = time.perf_counter()
    batched = world.arm.penetration(configs, station, drawer, held)
    batched_s = time.perf_counter() - start
    world.at_station(station)
    with world.drawers(drawer):
        start = time.perf_counter()
        if held is None:
            physics = np.array([world.penetration_at(q) for q in configs])
        else:
            with world.keeping_pose(held[0]):
                physics = np.array(
                    [world.penetration_at(q, (held[0], g)) for q, g in zip(configs, held[1])]
                )
        pybullet_s = time.perf_counter() - start
    return batched, physics, batched_s, pybullet_s


def measure(
    world: KitchenSession,
    rng: np.random.Generator,
    configs: int,
    held: str | None = None,
    path_states: int = 0,
    clear: float = CLEAR,
    deep: float = DEEP,
) -> list[Agreement]:
    """One Agreement per kitchen state: ``configs`` random configurations (uniform in the
    joint limits), or — with ``path_states`` — the states of random straight paths between
    random configurations, ``path_states`` a path; holding ``held`` with a random grasp of its
    family per state, if given."""
    out = []
    arm = world.arm
    for station, drawer in STATES:
        if path_states:
            k = max(1, configs // path_states)
            ends = rng.uniform(arm.lower, arm.upper, (2, k, arm.dof))
            q = dense_path(ends[0], np.zeros((k, 0)), ends[1], path_states - 1)
            q = q.reshape(-1, arm.dof)
        else:
            q = rng.uniform(arm.lower, arm.upper, (configs, arm.dof))
        grasps = None
        if held is not None:
            lo, hi = world.movable(held).grasp_band
            spread = world.movable(held).spread
            g = np.column_stack([rng.uniform(-spread, spread, len(q)), rng.uniform(lo, hi, len(q))])
            grasps = (held, g)
        batched, physics, batched_s, pybullet_s = compare(world, station, drawer, q, grasps)
        out.append(
            Agreement(
                station,
                drawer,
                held,
                len(q),
                int(np.sum(physics > deep)),
                int(np.sum((batched < clear) & (physics > deep))),
                int(np.sum((batched >= clear) & (physics <= 0.0))),
                batched_s,
                pybullet_s,
            )
        )
    return out


@dataclass(frozen=True)
class PathAgreement:
    """The batched model against PyBullet on the states of planned motions (``Motion``s the
    physics replay checked, as planned: held objects, loads, near contact), per held object
    and load ("-": the empty hand). A state is *false-free* when the model accepts it — its
    depth within the tolerance of the constraint that checked the motion (CFreeH's with an
    object in hand, CFree's without) — and PyBullet refuses it (deeper than the replay's
    COLLISION_TOLERANCE): what makes a plan the model bound invalid. *False-collision*: the
    model refuses it, PyBullet finds no penetration. *Near contact*: PyBullet finds contact
    or the model is within CLEAR of it. ``worst_under``: the largest PyBullet depth less the
    model's (m)."""

    held: str
    checked: int
    near_contact: int
    false_free: int
    false_collision: int
    worst_under: float

    @property
    def false_free_rate(self) -> float:
        return self.false_free / max(self.checked, 1)


def model_depths(world: KitchenSession, motion, floor: float = 0.0) -> np.ndarray:
    """The batched model's depth (S,) at each state of a replayed ``Motion``, in the state
    the replay checked it in (station, drawers, the held object by its grasp, the movables
    where they were, the picked one left out of its approach as the replay leaves it);
    signed down to -floor (a clear state: minus its clearance)."""
    held = None
    n = len(motion.states)
    if motion.held is not None:
        obj, g = motion.held
        held = (obj, np.tile(np.asarray(g, float), (n, 1)))
    arm = world.arm
    depth = arm.penetration(motion.states, motion.station, motion.drawer, held, floor=floor)
    for obj, pose in motion.obstacles.items():
        exempt = np.full(n, n)
        if obj == motion.picked:
            exempt = np.where(np.arange(n) < motion.approach, n, 0)
        into = arm.obstacle_penetration(
            motion.states[:, None], motion.station, obj, np.tile(pose, (n, 1)), held, exempt
        )
        depth = np.maximum(depth, np.where(into > 0.0, into, -np.inf))  # a signed clearance
    return depth  # stays the kitchen's


def accepted_depth(held: bool) -> float:
    """The depth (m) the motion constraints accept: CFreeH's holding, CFree's not."""
    return REGISTRY.find_constraint("CFreeH" if held else "CFree", "kitchen").tolerance


def path_agreement(
    world: KitchenSession, motions: list, clear: float = CLEAR
) -> list[PathAgreement]:
    """One PathAgreement per held object (with its load) over ``motions``."""
    groups: dict[str, list[tuple[np.ndarray, np.ndarray, float]]] = {}
    for motion in motions:
        key = "-" if motion.held is None else motion.held[0]
        key += "+" + "+".join(motion.load) if motion.load else ""
        signed = model_depths(world, motion, floor=clear)
        accepted = accepted_depth(motion.held is not None)
        groups.setdefault(key, []).append((signed, motion.depths, accepted))
    out = []
    for key, rows in sorted(groups.items()):
        signed = np.concatenate([b for b, _, _ in rows])
        batched = np.maximum(signed, 0.0)
        physics = np.concatenate([p for _, p, _ in rows])
        accepted = np.concatenate([np.full(len(b), a) for b, _, a in rows])
        out.append(
            PathAgreement(
                key,
                len(batched),
                int(np.sum((physics > 0.0) | (signed > -clear))),
                int(np.sum((batched <= accepted) & (physics > COLLISION_TOLERANCE))),
                int(np.sum((batched > accepted) & (physics <= 0.0))),
                float(np.max(physics - batched)),
            )
        )
    return out


__all__ = [
    "CLEAR",
    "DEEP",
    "STATES",
    "Agreement",
    "PathAgreement",
    "accepted_depth",
    "compare",
    "measure",
    "model_depths",
    "path_agreement",
]

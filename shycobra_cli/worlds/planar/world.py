"""Geometry of the planar world, read from a problem's ``(:world planar …)`` section."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ...language.syntax import Problem, WorldSpec, location_of
from ..contract import WorldBase
from ..values import Entry, SpecReader, check_beliefs_inside


@dataclass(frozen=True)
class Arm:
    base: np.ndarray  # (2,)
    links: np.ndarray  # (2,) link lengths
    limits: np.ndarray  # (2, 2) rows: joint, cols: low/high


@dataclass(frozen=True)
class Box:
    low: np.ndarray
    high: np.ndarray


@dataclass(frozen=True)
class Pillar:
    center: np.ndarray
    radius: float


@dataclass
class PlanarWorld(WorldBase):
    """A 2-link arm over a table with discs, regions and pillars; no physics (it neither
    validates nor executes plans): the ``World`` protocol's defaults but ``bounds``."""

    arm: Arm
    table: Box
    discs: dict[str, float] = field(default_factory=dict)  # name -> radius
    regions: dict[str, Box] = field(default_factory=dict)
    pillars: dict[str, Pillar] = field(default_factory=dict)
    via_points: int = 3  # the traj type has 2 * via_points numbers

    @property
    def pillar_centers(self) -> np.ndarray:
        return np.array([p.center for p in self.pillars.values()]).reshape(-1, 2)

    @property
    def pillar_radii(self) -> np.ndarray:
        return np.array([p.radius for p in self.pillars.values()])

    def radius(self, disc: str) -> float:
        if disc not in self.discs:
            raise InputError(f"planar world: no (disc {disc} :radius …) for '{disc}'")
        return self.discs[disc]

    def region(self, name: str) -> Box:
        if name not in self.regions:
            raise InputError(f"planar world: no (region {name} …) for '{name}'")
        return self.regions[name]

    def bounds(self, type_name: str) -> tuple[np.ndarray, np.ndarray] | None:
        """Box that samples of a continuous type are kept inside (None: unbounded)."""
        if type_name == "conf":
            return self.arm.limits[:, 0], self.arm.limits[:, 1]
        if type_name == "traj":  # offsets from the straight joint-space line
            span = self.arm.limits[:, 1] - self.arm.limits[:, 0]
            return np.tile(-span / 2, self.via_points), np.tile(span / 2, self.via_points)
        if type_name == "pose":
            return self.table.low, self.table.high
        return None

    # ------------------------------------------------------------ reading the spec
    @classmethod
    def from_spec(cls, spec: WorldSpec, problem: Problem) -> PlanarWorld:
        """Build the world from ``(:world planar …)``; a value it cannot use (a size that is
        not positive, a box with its corners out of order, joint limits the wrong way round,
        something off the table, a name described twice, a belief outside the world's
        bounds) is an ``InputError`` at the value."""
        reader = SpecReader("planar", spec)
        arm = Arm(np.zeros(2), np.array([0.5, 0.4]), np.array([[-np.pi, np.pi], [-np.pi, np.pi]]))
        table = Box(np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
        discs: dict[str, float] = {}
        regions: dict[str, Box] = {}
        pillars: dict[str, Pillar] = {}
        on_table: list[tuple[Entry, str]] = []  # (entry, key): a point that must be on the table
        for raw in spec.entries:
            entry = reader.entry(raw, _ENTRIES)
            if entry.kind in ("arm", "table"):
                reader.once(raw[0], f"({entry.kind} …)", key=f"({entry.kind})")
            if entry.kind == "arm":
                limits = reader.vector(entry, "limits", (2, 2), arm.limits)
                for joint, (lo, hi) in enumerate(limits):
                    if lo > hi:
                        raise reader.error(
                            f"(arm …) :limits of joint {joint}: the lower {lo:g} is above "
                            f"the upper {hi:g}",
                            location_of(_nth(entry.values["limits"], joint), entry.at("limits")),
                        )
                links = reader.positive(entry, "links", reader.vector(entry, "links", 2, arm.links))
                arm = Arm(reader.vector(entry, "base", 2, arm.base), links, limits)
            elif entry.kind == "table":
                table = Box(*reader.box(entry, 2))
            elif entry.kind == "disc":
                radius = reader.positive(entry, "radius", reader.vector(entry, "radius", 1))
                discs[entry.name] = float(radius[0])
            elif entry.kind == "region":
                low, high = reader.box(entry, 2)
                regions[entry.name] = Box(low, high)
                on_table += [(entry, "low"), (entry, "high")]
            else:
                center = reader.vector(entry, "center", 2)
                radius = reader.positive(entry, "radius", reader.vector(entry, "radius", 1))
                pillars[entry.name] = Pillar(center, float(radius[0]))
                on_table.append((entry, "center"))
        for entry, key in on_table:  # once the table is known, wherever it came
            what = f"{entry.label} :{key}"
            reader.inside(
                entry.values[key], table.low, table.high, what, "the table", entry.at(key)
            )
        world = cls(arm, table, discs, regions, pillars)
        world._check_objects(reader, problem)
        return world

    def _check_objects(self, reader: SpecReader, problem: Problem) -> None:
        """Every disc and region of the problem is described; beliefs lie inside the table
        (poses) and the joint limits (configurations)."""
        for obj in problem.objects:
            for kind, described in (("disc", self.discs), ("region", self.regions)):
                if kind in obj.type and obj.name not in described:
                    raise reader.error(
                        f"{kind} '{obj.name}' has no ({kind} {obj.name} …) in (:world planar …)",
                        obj.loc,
                    )
        check_beliefs_inside(
            reader,
            problem,
            {
                "pose": (self.table.low, self.table.high, "the table"),
                "conf": (self.arm.limits[:, 0], self.arm.limits[:, 1], "the joint limits"),
            },
        )


# entry kind -> (named, required keywords, optional keywords)
_ENTRIES: dict[str, tuple[bool, tuple[str, ...], tuple[str, ...]]] = {
    "arm": (False, (), ("base", "links", "limits")),
    "table": (False, ("low", "high"), ()),
    "disc": (True, ("radius",), ()),
    "region": (True, ("low", "high"), ()),
    "pillar": (True, ("center", "radius"), ()),
}


def _nth(value, index: int):
    return value[index] if isinstance(value, list) and index < len(value) else value

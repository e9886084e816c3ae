"""Geometry of the planar world, read from a problem's ``(:world planar …)`` section."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ...language.reader import keyword_args
from ...language.syntax import Problem, WorldSpec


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
class PlanarWorld:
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
        arm = Arm(np.zeros(2), np.array([0.5, 0.4]), np.array([[-np.pi, np.pi], [-np.pi, np.pi]]))
        table = Box(np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
        discs, regions, pillars = {}, {}, {}
        for entry in spec.entries:
            if not isinstance(entry, list) or not entry or not isinstance(entry[0], str):
                raise InputError(f"planar world: cannot read entry {entry!r}", spec.loc)
            kind, rest = entry[0], entry[1:]
            if kind == "arm":
                kw = keyword_args(rest, kind, spec.loc)
                arm = Arm(
                    _vec(kw.get("base", [0.0, 0.0]), 2, "arm :base", spec),
                    _vec(kw.get("links", [0.5, 0.4]), 2, "arm :links", spec),
                    _vec(kw.get("limits", arm.limits.tolist()), (2, 2), "arm :limits", spec),
                )
            elif kind == "table":
                kw = keyword_args(rest, kind, spec.loc)
                table = Box(
                    _vec(kw["low"], 2, "table :low", spec), _vec(kw["high"], 2, "table :high", spec)
                )
            elif kind in ("disc", "region", "pillar"):
                if not rest or not isinstance(rest[0], str):
                    raise InputError(f"planar world: ({kind} NAME …) needs a name", spec.loc)
                name, kw = rest[0], keyword_args(rest[1:], kind, spec.loc)
                if kind == "disc":
                    discs[name] = float(_vec(kw["radius"], 1, "disc :radius", spec)[0])
                elif kind == "region":
                    regions[name] = Box(
                        _vec(kw["low"], 2, ":low", spec), _vec(kw["high"], 2, ":high", spec)
                    )
                else:
                    pillars[name] = Pillar(
                        _vec(kw["center"], 2, ":center", spec),
                        float(_vec(kw["radius"], 1, ":radius", spec)[0]),
                    )
            else:
                raise InputError(
                    f"planar world: unknown entry '{kind}' (arm, table, disc, region, pillar)",
                    spec.loc,
                )
        return cls(arm, table, discs, regions, pillars)


def _vec(value, shape, what: str, spec: WorldSpec) -> np.ndarray:
    arr = np.asarray(value if isinstance(value, list) else [value], dtype=float)
    want = (shape,) if isinstance(shape, int) else shape
    if arr.shape != want:
        raise InputError(f"planar world: {what} must have shape {want}, got {arr.shape}", spec.loc)
    return arr

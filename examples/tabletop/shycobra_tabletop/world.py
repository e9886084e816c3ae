"""The tabletop world: what a problem's ``(:world tabletop …)`` section describes.

shycobra builds it with ``TabletopWorld.from_spec`` and hands it to every constraint function
and generator of the world (``constraints.py``, ``generators.py``) as their first argument.
It subclasses ``WorldBase`` for the ``World`` protocol's neutral defaults and writes what this
world needs: ``from_spec``, ``bounds``, and ``executor`` (the ``Executable`` capability,
which ``shycobra simulate`` needs; ``executor.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shycobra_cli.errors import InputError
from shycobra_cli.worlds.contract import Bounds, WorldBase
from shycobra_cli.worlds.values import SpecReader, check_beliefs_inside

from .executor import KinematicExecutor
from .geometry import Arm, Block, Region, Tabletop

VIA_POINTS = 3  # a traj is 2 * VIA_POINTS numbers: the domain's (traj 6)


@dataclass
class TabletopWorld(Tabletop, WorldBase):
    """A two-joint arm over a table with blocks, regions and box obstacles (side view): the
    ``Tabletop`` a problem describes, as a ``World``."""

    # ------------------------------------------------------------ World protocol
    def bounds(self, type_name: str) -> Bounds | None:
        """The box each continuous type's samples are kept in: the joint limits, the
        table, the widest block's half width, half the joint range for a via point."""
        if type_name == "conf":
            return self.arm.limits[:, 0], self.arm.limits[:, 1]
        if type_name == "pose":
            return np.array([self.table.low]), np.array([self.table.high])
        if type_name == "grasp":
            half = max((b.width / 2 for b in self.blocks.values()), default=0.05)
            return np.array([-half]), np.array([half])
        if type_name == "traj":
            span = self.arm.limits[:, 1] - self.arm.limits[:, 0]
            return np.tile(-span / 2, VIA_POINTS), np.tile(span / 2, VIA_POINTS)
        return None

    # ------------------------------------------------------------ Executable
    def executor(self, task, noise, rng):
        """A kinematic executor holding the true state (``executor.py``): ``simulate``."""
        return KinematicExecutor.start(self, task, noise, rng)

    # ------------------------------------------------------------ reading the spec
    @classmethod
    def from_spec(cls, spec, problem, gui: bool = False) -> TabletopWorld:
        """Build the world from ``(:world tabletop …)``. A value it cannot use (a size that
        is not positive, limits or corners out of order, a block or region off the table, a
        block or region of the problem not described, a belief outside the world) is an
        ``InputError`` at the value: the CLI prints ``file:line:column: message``, exit 2."""
        if gui:
            raise InputError("the tabletop world has no window (--gui)", spec.loc)
        reader = SpecReader("tabletop", spec)
        arm = Arm(np.zeros(2), np.array([0.45, 0.4]), np.array([[-np.pi, np.pi]] * 2))
        table = Region(0.0, 1.0)
        blocks: dict[str, Block] = {}
        regions: dict[str, Region] = {}
        low: list[np.ndarray] = []
        high: list[np.ndarray] = []
        on_table = []  # (entry, key): a position that must lie on the table
        for raw in spec.entries:
            entry = reader.entry(raw, ENTRIES)
            if entry.kind == "arm":
                reader.once(raw[0], "(arm …)", key="(arm)")
                limits = reader.vector(entry, "limits", (2, 2), arm.limits)
                if np.any(limits[:, 0] >= limits[:, 1]):
                    raise reader.error(
                        "(arm …) :limits: each joint's lower limit must be below its upper",
                        entry.at("limits"),
                    )
                links = reader.positive(entry, "links", reader.vector(entry, "links", 2))
                arm = Arm(reader.vector(entry, "base", 2, arm.base), links, limits)
            elif entry.kind == "table":
                reader.once(raw[0], "(table …)", key="(table)")
                table = Region(*(float(v[0]) for v in reader.box(entry, 1)))
            elif entry.kind == "block":
                width = reader.positive(entry, "width", reader.vector(entry, "width", 1))
                height = reader.positive(entry, "height", reader.vector(entry, "height", 1))
                at = reader.vector(entry, "at", 1)
                blocks[entry.name] = Block(float(width[0]), float(height[0]), float(at[0]))
                on_table.append((entry, "at"))
            elif entry.kind == "region":
                regions[entry.name] = Region(*(float(v[0]) for v in reader.box(entry, 1)))
                on_table += [(entry, "low"), (entry, "high")]
            else:  # an obstacle: a box standing on the table
                lo, hi = reader.box(entry, 2)
                low.append(lo)
                high.append(hi)
        for entry, key in on_table:  # once the table is known, wherever it came
            what = f"{entry.label} :{key}"
            reader.inside(
                entry.values[key], [table.low], [table.high], what, "the table", entry.at(key)
            )
        obstacles = np.reshape(low, (-1, 2)), np.reshape(high, (-1, 2))
        world = cls(arm, table, blocks, regions, *obstacles)
        world._check_objects(reader, problem)
        return world

    def _check_objects(self, reader: SpecReader, problem) -> None:
        """Every block and region of the problem is described; beliefs lie inside the table
        (poses) and the joint limits (configurations)."""
        for obj in problem.objects:
            for kind, described in (("block", self.blocks), ("region", self.regions)):
                if kind in obj.type and obj.name not in described:
                    raise reader.error(
                        f"{kind} '{obj.name}' has no ({kind} {obj.name} …) in (:world tabletop …)",
                        obj.loc,
                    )
        check_beliefs_inside(
            reader,
            problem,
            {
                "pose": (np.array([self.table.low]), np.array([self.table.high]), "the table"),
                "conf": (self.arm.limits[:, 0], self.arm.limits[:, 1], "the joint limits"),
            },
        )


# entry kind -> (named, required keywords, optional keywords)
ENTRIES: dict[str, tuple[bool, tuple[str, ...], tuple[str, ...]]] = {
    "arm": (False, ("links",), ("base", "limits")),
    "table": (False, ("low", "high"), ()),
    "block": (True, ("width", "height", "at"), ()),
    "region": (True, ("low", "high"), ()),
    "obstacle": (True, ("low", "high"), ()),
}

"""A robot as data (``data/<robot>.json``): its URDF, its sphere model, which joints a
configuration drives, where its root stands on the mobile base, the tool point, the gripper
(its coupled joints, how far they open, the pads' geometry the capture regions are made
of), the links that may touch what the hand handles or holds, the self-collision pairs left
out, the rest posture. A second robot is a second file, not new code.

A file is checked as it loads: a joint or link it names that its URDF lacks, or a field
missing or of the wrong shape, is a one-line ``InputError`` naming the file and the value.
The PyBullet indices of the named parts (what both the batched model and the physics use)
are derived here, once, from the URDF the physics loads."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ...errors import InputError
from .urdf import RobotDescription, read_urdf


def _resolve(ref: str, base: Path) -> Path:
    """A file named in a robot file: ``pybullet_data:PATH`` (the data files PyBullet's wheel
    ships; only their folder is looked up, no engine is loaded), else relative to the file."""
    if ref.startswith("pybullet_data:"):
        import pybullet_data

        return Path(pybullet_data.getDataPath()) / ref.split(":", 1)[1]
    return base / ref


@dataclass(frozen=True)
class Tool:
    """The tool point (the grasp point between the pads): ``xyz`` (m) in ``link``'s frame,
    its orientation that link's."""

    link: str
    xyz: np.ndarray


@dataclass(frozen=True)
class Coupling:
    """How the physics drives a linkage's coupled joints (PyBullet enforces no mimic joint):
    ``modes`` names, per mode, each follower joint's driver; ``uses`` the mode for what is
    gripped ("objects", "handles"). Every physics step each driver (a gripper joint no
    follower is) is driven to multiplier × the drive value, at most ``drive_speed`` (rad/s,
    m/s), and each follower to its multiplier × its driver's measured value over the
    driver's multiplier, with ``force`` (N·m, N) and ``position_gain``."""

    modes: dict[str, dict[str, str]]
    uses: dict[str, str]
    force: float
    position_gain: float
    drive_speed: float

    def followers(self, grips: str) -> dict[str, str]:
        """Follower joint -> its driver, gripping ``grips`` (no mode for it: none)."""
        return self.modes.get(self.uses.get(grips, ""), {})


@dataclass(frozen=True)
class Gripper:
    """The gripper as one drive value: each joint of ``joints`` takes multiplier × the drive
    (coupled joints: a linkage's mimic joints, which PyBullet does not enforce, are each
    driven by the physics arm). ``open``/``closed``: the drive fully open / closed;
    ``opening``: m between the pads fully open. The pads' geometry the capture regions are
    made of (kitchen/capture.py): ``pad_inset`` (m a pad stays beyond the surface it
    presses), ``pad_half_width`` (m, half a pad's width at its tip), ``fingertip`` (m the
    fingertips reach beyond the tool point along the approach), ``palm_depth`` (m the palm
    stands back of it); ``pads``: the links whose contacts are the gripper's touch;
    ``fingertip_closed``: the fingertips' reach closed (a press; None: ``fingertip``);
    ``force``: N (N·m) each driven joint closes with (None: the object's ``grip_force``, the
    kitchen's tuned force of a Panda finger); ``coupling``: how the physics drives the
    joints (None: each joint on its own to multiplier × the drive value)."""

    joints: dict[str, float]
    open: float
    closed: float
    opening: float
    pad_inset: float
    pad_half_width: float
    fingertip: float
    palm_depth: float
    pads: tuple[str, ...]
    fingertip_closed: float | None = None
    force: float | None = None
    coupling: Coupling | None = None

    @property
    def pressing_fingertip(self) -> float:
        """m the fingertips reach beyond the tool point closed, as a press is made."""
        return self.fingertip if self.fingertip_closed is None else self.fingertip_closed

    def closing_force(self, default: float | None) -> float | None:
        """The force each driven joint closes with: the gripper's, else ``default``."""
        return default if self.force is None else self.force

    def values(self, drive: float) -> dict[str, float]:
        """Each coupled joint's value at the drive value ``drive``."""
        return {j: m * drive for j, m in self.joints.items()}

    @property
    def per_metre(self) -> float:
        """Drive value per metre a pad moves out from the centre line (taken as linear
        between closed and open)."""
        return (self.open - self.closed) / (self.opening / 2)

    def _within(self, drive: float) -> float:
        return min(self.open, drive) if self.open >= self.closed else max(self.open, drive)

    def drive_at(self, half_width: float) -> float:
        """The drive value with each pad ``half_width`` m from the centre line (no more
        open than ``open``)."""
        return self._within(self.closed + half_width * self.per_metre)

    def opened_by(self, drive: float, metres: float) -> float:
        """The drive value ``drive`` opened by ``metres`` a pad (no more than ``open``)."""
        return self._within(drive + metres * self.per_metre)


@dataclass(frozen=True)
class RobotSpec:
    """A robot file as read (the fields are documented in each file's ``notes``)."""

    name: str  # the registry key (``--robot NAME``)
    title: str  # its human name
    path: Path  # the robot file
    urdf: Path
    spheres: Path
    arm: tuple[str, ...]  # joint names, in configuration order (DOF = their number)
    home: np.ndarray  # rest posture (DOF,)
    mount: np.ndarray  # m: the arm's root link frame from the mobile base's top centre
    tool: Tool
    gripper: Gripper
    hand: tuple[str, ...]  # links that may touch what the hand handles (the first: the hand)
    holds_with: tuple[str, ...]  # links a held object is not checked against
    ignored_pairs: tuple[tuple[str, str], ...]  # self-collision pairs left out
    # the pairs the physics filters out of its self-collision (None: ``ignored_pairs``)
    ignored_in_physics: tuple[tuple[str, str], ...] | None = None
    # PyBullet changeDynamics keywords for each pad link (its contact: friction, stiffness)
    pad_contact: dict = field(default_factory=dict)
    # share of each link's mean sphere overshoot the self-collision test insets its spheres
    # by (``collision.SELF_INSET`` unless the file says: the fit's, measured against PyBullet)
    self_inset: float | None = None
    description: RobotDescription = field(repr=False, compare=False, default=None)

    @classmethod
    def load(cls, path: str | Path) -> RobotSpec:
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            raise InputError(f"{path}: cannot read robot file: {e}") from None
        try:
            spec = cls._parse(data, path)
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{path}: malformed robot file ({type(e).__name__}: {e})") from None
        spec._check()
        return spec

    @classmethod
    def _parse(cls, data: dict, path: Path) -> RobotSpec:
        base = path.parent
        urdf = _resolve(data["urdf"], base)
        if not urdf.is_file():
            raise InputError(f"{path}: urdf '{data['urdf']}' not found ({urdf})")
        g = data["gripper"]
        gripper = Gripper(
            joints={str(k): float(v) for k, v in g["joints"].items()},
            open=float(g["open"]),
            closed=float(g["closed"]),
            opening=float(g["opening"]),
            pad_inset=float(g["pad_inset"]),
            pad_half_width=float(g["pad_half_width"]),
            fingertip=float(g["fingertip"]),
            palm_depth=float(g["palm_depth"]),
            pads=tuple(g["pads"]),
            fingertip_closed=None
            if g.get("fingertip_closed") is None
            else float(g["fingertip_closed"]),
            force=None if g.get("force") is None else float(g["force"]),
            coupling=None if g.get("coupling") is None else _coupling(g["coupling"]),
        )
        tool = Tool(str(data["tcp"]["link"]), np.array(data["tcp"].get("xyz", [0.0] * 3), float))
        return cls(
            name=str(data["name"]),
            title=str(data.get("title", data["name"])),
            path=path,
            urdf=urdf,
            spheres=_resolve(data["spheres"], base),
            arm=tuple(data["arm"]),
            home=np.array(data["home"], dtype=float),
            mount=np.array(data.get("mount", [0.0, 0.0, 0.0]), dtype=float),
            tool=tool,
            gripper=gripper,
            hand=tuple(data["hand"]),
            holds_with=tuple(data.get("holds_with", ())),
            ignored_pairs=tuple((str(a), str(b)) for a, b in data.get("ignored_pairs", ())),
            ignored_in_physics=None
            if data.get("ignored_in_physics") is None
            else tuple((str(a), str(b)) for a, b in data["ignored_in_physics"]),
            pad_contact=dict(data.get("pad_contact", {})),
            self_inset=None if data.get("self_inset") is None else float(data["self_inset"]),
            description=read_urdf(urdf),
        )

    def _check(self) -> None:
        """Every joint and link named is the URDF's; the vectors have their shapes."""
        d, where = self.description, f"{self.path}:"
        joints = {j.name: j for j in d.joints}
        links = {d.root, *d.links}
        for kind, names in (("arm joint", self.arm), ("gripper joint", self.gripper.joints)):
            for name in names:
                if name not in joints:
                    raise InputError(f"{where} {kind} '{name}' is not in {self.urdf.name}")
                if not joints[name].moves:
                    raise InputError(f"{where} {kind} '{name}' is fixed in {self.urdf.name}")
        named = [("tcp link", self.tool.link)]
        named += [("hand link", n) for n in self.hand]
        named += [("holds_with link", n) for n in self.holds_with]
        named += [("pad link", n) for n in self.gripper.pads]
        named += [("ignored_pairs link", n) for pair in self.ignored_pairs for n in pair]
        physics = self.ignored_in_physics or ()
        named += [("ignored_in_physics link", n) for pair in physics for n in pair]
        for kind, name in named:
            if name not in links:
                raise InputError(f"{where} {kind} '{name}' is not in {self.urdf.name}")
        if not self.hand:
            raise InputError(f"{where} 'hand' names no link")
        if self.home.shape != (self.dof,):
            raise InputError(f"{where} home has {self.home.size} values, arm {self.dof} joints")
        for name, v in (("mount", self.mount), ("tcp xyz", self.tool.xyz)):
            if v.shape != (3,):
                raise InputError(f"{where} {name} is not (x y z): {v.tolist()}")
        free = [
            j.name
            for i, j in enumerate(d.joints)
            if j.moves and j.name not in self.arm and j.name not in self.gripper.joints
        ]
        if free:
            raise InputError(f"{where} joint '{free[0]}' is neither an arm nor a gripper joint")
        coupling = self.gripper.coupling
        for mode, followers in (coupling.modes if coupling else {}).items():
            for follower, driver in followers.items():
                for name in (follower, driver):
                    if name not in self.gripper.joints:
                        raise InputError(
                            f"{where} coupling {mode}: '{name}' is not a gripper joint"
                        )
        for grips, mode in (coupling.uses if coupling else {}).items():
            if mode not in coupling.modes:
                raise InputError(f"{where} coupling for {grips}: no mode '{mode}'")

    # ------------------------------------------------------------ derived: PyBullet indices
    @property
    def dof(self) -> int:
        return len(self.arm)

    def joint(self, name: str) -> int:
        """PyBullet's index of the joint called ``name``."""
        return [j.name for j in self.description.joints].index(name)

    @cached_property
    def arm_joints(self) -> tuple[int, ...]:
        """PyBullet's indices of the arm's joints, in configuration order."""
        return tuple(self.joint(j) for j in self.arm)

    @cached_property
    def gripper_joints(self) -> dict[int, float]:
        """PyBullet's index of each coupled gripper joint -> its multiplier."""
        return {self.joint(j): m for j, m in self.gripper.joints.items()}

    def gripper_values(self, drive: float) -> dict[int, float]:
        """Each gripper joint's value (by PyBullet index) at the drive value ``drive``."""
        return {i: m * drive for i, m in self.gripper_joints.items()}

    @cached_property
    def pad_links(self) -> tuple[int, ...]:
        return tuple(self.description.index(n) for n in self.gripper.pads)

    @property
    def hand_link(self) -> int:
        return self.description.index(self.hand[0])

    @cached_property
    def hand_links(self) -> tuple[int, ...]:
        return tuple(self.description.index(n) for n in self.hand)

    @cached_property
    def holding_links(self) -> frozenset[int]:
        """The links a held object is not checked against (``holds_with``)."""
        return frozenset(self.description.index(n) for n in self.holds_with)

    @property
    def tcp_link(self) -> int:
        return self.description.index(self.tool.link)

    def _link_pairs(self, pairs) -> frozenset[tuple[int, int]]:
        index = self.description.index
        return frozenset(tuple(sorted((index(a), index(b)))) for a, b in pairs)

    @cached_property
    def ignored_link_pairs(self) -> frozenset[tuple[int, int]]:
        """``ignored_pairs`` as sorted pairs of link indices (the sphere model's)."""
        return self._link_pairs(self.ignored_pairs)

    @cached_property
    def physics_ignored_pairs(self) -> frozenset[tuple[int, int]]:
        """The pairs the physics leaves out of self-collision, as link indices."""
        pairs = self.ignored_pairs if self.ignored_in_physics is None else self.ignored_in_physics
        return self._link_pairs(pairs)


def _coupling(c: dict) -> Coupling:
    modes = {str(m): {str(f): str(d) for f, d in v.items()} for m, v in c["followers"].items()}
    uses = {k: str(v) for k, v in c.items() if isinstance(v, str)}
    return Coupling(
        modes, uses, float(c["force"]), float(c["position_gain"]), float(c["drive_speed"])
    )


def joint_index(description: RobotDescription, name: str) -> int:
    """PyBullet's index of the joint called ``name`` (= the index of the link it moves)."""
    names = [j.name for j in description.joints]
    if name not in names:
        raise ValueError(f"{description.path}: no joint '{name}'")
    return names.index(name)


__all__ = ["Coupling", "Gripper", "RobotSpec", "Tool", "joint_index"]

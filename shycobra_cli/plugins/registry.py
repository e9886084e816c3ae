"""The plugin registry: constraint functions, generators and worlds.

A constraint function is vectorized: it receives the world, then one argument per position of
its constraint atom — a ``str`` for a symbolic argument, an ``(M, d)`` float array for a
continuous one (all with the same M) — and returns an ``(M,)`` array of *violations*: 0 where
the constraint holds, growing with how badly it is broken, in the units of the world. The
network turns a violation ``v`` into the log weight ``-0.5 * (v / scale) ** 2`` and calls the
constraint satisfied when ``v <= tolerance``.

A constraint may also declare its ``success`` (``constraint(..., success=fn)``): the
probability (M,) that its step executes when its noisy arguments scatter as the noise and the
belief say, ``fn(world, *args, spread=Spread)``, e.g. the Gaussian mass of a capture region
(``worlds/gaussian_mass``). The robust weights then use its log in place of the J
sub-samples' mixture (``--subsample-weights success``, the default; docs/algorithm.md §5).

A generator proposes initial samples for a free variable of a continuous type. One registered
``via`` a constraint proposes from that constraint's other, already initialised, arguments (the
paper's grasp-per-pose, IK-per-grasp and trajectory-per-configuration generators); one without
``via`` proposes from the type alone.

Other packages add plugins without editing shycobra, through entry points::

    [project.entry-points."shycobra.constraints"]
    mylab = "mylab.constraints"          # a module that uses @constraint / @generator
    [project.entry-points."shycobra.worlds"]
    mylab = "mylab.world:MyWorld"        # a World (worlds/contract.py): from_spec(spec, problem)…
"""

from __future__ import annotations

import importlib.metadata
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..worlds.contract import check_world_class

ENTRY_POINT_GROUPS = ("shycobra.constraints", "shycobra.generators", "shycobra.worlds")

ConstraintFunction = Callable[..., np.ndarray]


@dataclass(frozen=True)
class Clearance:
    """What a constraint whose violation is ``max(0, signed)`` (a collision check: its depth,
    0 once clear) may tell the robust weights (``clearance=`` of ``constraint``): ``signed``
    (world, *args, floor=...) -> (M,), the violation before the max, down to -floor (minus
    the clearance); ``reach`` (world, *args) -> {argument position: (M, d)}: moving that
    argument by Δ closes the clearance by at most Σ_d reach_d |Δ_d| (a Lipschitz bound where
    clear; several arguments moved, by at most the sum of theirs). A noisy sub-sample whose
    moves cannot close the clearance holds: its weight is known without evaluating it
    (``inference/robust``)."""

    signed: Callable[..., np.ndarray]
    reach: Callable[..., dict[int, np.ndarray]]


@dataclass(frozen=True)
class Spread:
    """How a factor's continuous arguments scatter around their values as planned, for its
    ``success``: ``covariance[k]`` (d, d) is argument k's (its execution noise, its belief, or
    both); an argument not in it does not move."""

    covariance: dict[int, np.ndarray]

    def of(self, k: int, dim: int) -> np.ndarray:
        """Argument k's covariance (dim, dim), zero where it does not move."""
        return self.covariance.get(k, np.zeros((dim, dim)))


SuccessFunction = Callable[..., np.ndarray]  # (world, *args, spread=Spread) -> (M,) in [0, 1]


@dataclass(frozen=True)
class ConstraintSpec:
    name: str  # as displayed, e.g. "Kin"; looked up case-insensitively
    world: str
    arg_types: tuple[str, ...]
    function: ConstraintFunction
    scale: float
    tolerance: float
    doc: str
    expensive: bool = False  # e.g. a collision check along a path: evaluated lazily when decoding
    clearance: Clearance | None = None  # its signed form and Lipschitz bounds, if declared
    success: SuccessFunction | None = None  # the probability its step executes, if declared

    @property
    def summary(self) -> str:
        """The docstring's first paragraph, on one line."""
        first = self.doc.strip().split("\n\n")[0]
        return " ".join(line.strip() for line in first.splitlines())

    @property
    def signature(self) -> str:
        return f"({self.name} " + " ".join(self.arg_types) + ")"

    def log_weight(self, violation: np.ndarray) -> np.ndarray:
        return -0.5 * np.square(violation / self.scale)


@dataclass(frozen=True)
class GeneratorContext:
    """What a generator sees: the arguments of the ``via`` constraint (``str`` for symbols, an
    ``(n, d)`` array of initial samples for continuous ones, ``None`` at ``target``)."""

    args: tuple[object, ...] = ()
    target: int = -1


@dataclass(frozen=True)
class GeneratorSpec:
    type: str
    world: str
    via: str | None
    function: Callable[..., np.ndarray]  # (world, rng, n, GeneratorContext) -> (n, d)
    doc: str
    expensive: bool = False  # e.g. a motion planner: used to initialise, not for every draw
    position: int | None = None  # the via constraint's argument it proposes (None: any)
    uses: tuple[int, ...] | None = None  # the via arguments it reads (None: all of them)

    def ready(self, arguments, target: int, bound) -> bool:
        """Whether every continuous argument it reads (variable indices in ``arguments``, the
        via factor's, but the ``target``-th) is in ``bound``."""
        return all(
            a in bound
            for k, a in enumerate(arguments)
            if isinstance(a, int) and k != target and (self.uses is None or k in self.uses)
        )


@dataclass
class Registry:
    constraints: dict[tuple[str, str], ConstraintSpec] = field(default_factory=dict)
    generators: dict[tuple[str, str, str | None], GeneratorSpec] = field(default_factory=dict)
    worlds: dict[str, Callable] = field(default_factory=dict)
    loaded: bool = False  # every advertised plugin imported
    loaded_worlds: set[str] = field(default_factory=set)
    checked_worlds: set[str] = field(default_factory=set)  # found to be ``World``s

    # ------------------------------------------------------------ registration
    def constraint(
        self,
        name: str,
        *,
        world: str,
        args: tuple[str, ...],
        scale: float,
        tolerance: float = 0.0,
        expensive: bool = False,
        clearance: Clearance | None = None,
        success: SuccessFunction | None = None,
    ) -> Callable[[ConstraintFunction], ConstraintFunction]:
        """Register a vectorized constraint function (see the module docstring); with
        ``clearance``, its signed form and Lipschitz bounds (``Clearance``); with
        ``success``, the probability its step executes under a ``Spread``."""
        if scale <= 0:
            raise ValueError(f"constraint {name}: scale must be positive")

        def register(fn: ConstraintFunction) -> ConstraintFunction:
            key = (world, name.lower())
            if key in self.constraints and self.constraints[key].function is not fn:
                raise ValueError(f"constraint {name} is registered twice for world {world}")
            self.constraints[key] = ConstraintSpec(
                name,
                world,
                tuple(args),
                fn,
                float(scale),
                float(tolerance),
                fn.__doc__ or "",
                expensive,
                clearance,
                success,
            )
            return fn

        return register

    def generator(
        self,
        type_name: str,
        *,
        world: str,
        via: str | None = None,
        expensive: bool = False,
        position: int | None = None,
        uses: tuple[int, ...] | None = None,
    ):
        """Register a sample generator for a continuous type (optionally via a constraint,
        for the argument at ``position`` only where several arguments share the type;
        ``uses``: the via arguments it reads, if not all — it may then be called before the
        others are sampled, with ``None`` in their place)."""

        def register(fn):
            key = (world, type_name, via.lower() if via else None)
            self.generators[key] = GeneratorSpec(
                type_name, world, via, fn, fn.__doc__ or "", expensive, position, uses
            )
            return fn

        return register

    def world(self, name: str):
        """Register a world class: a ``World`` (``worlds/contract.py``; ``from_spec(spec,
        problem)`` builds it), checked when ``find_world`` hands it out."""

        def register(cls):
            self.worlds[name] = cls
            return cls

        return register

    # ------------------------------------------------------------ discovery
    def load_plugins(self, world: str | None = None) -> None:
        """Import the modules advertised in the ``shycobra.*`` entry-point groups: only those
        named after ``world`` when given (so planning in the planar world never imports
        PyBullet), else all of them. Each is imported once."""
        if self.loaded or (world is not None and world in self.loaded_worlds):
            return
        for group in ENTRY_POINT_GROUPS:
            for ep in importlib.metadata.entry_points(group=group):
                if world is not None and ep.name != world:
                    continue
                try:
                    obj = ep.load()
                except Exception as err:
                    raise InputError(
                        f"plugin '{ep.name}' ({ep.value}) failed to load: {err}"
                    ) from err
                if group == "shycobra.worlds":
                    self.worlds.setdefault(ep.name, obj)
        if world is None:
            self.loaded = True
        else:
            self.loaded_worlds.add(world)

    # ------------------------------------------------------------ lookup
    def names(self, world: str | None = None) -> list[str]:
        self.load_plugins(world)
        return sorted(
            {s.name for (w, _), s in self.constraints.items() if world is None or w == world}
        )

    def find_constraint(self, name: str, world: str) -> ConstraintSpec | None:
        self.load_plugins(world)
        return self.constraints.get((world, name.lower()))

    def find_generator(
        self, type_name: str, world: str, via: str | None, position: int | None = None
    ) -> GeneratorSpec | None:
        """The generator of the type (via the constraint, for its argument at ``position``)."""
        self.load_plugins(world)
        spec = self.generators.get((world, type_name, via.lower() if via else None))
        if spec is not None and spec.position is not None and spec.position != position:
            return None
        return spec

    def find_world(self, name: str):
        """The world class registered as ``name`` (None: none is), checked against the
        ``World`` protocol: a class that lacks one of its methods is an ``InputError`` (exit 2)
        naming it."""
        self.load_plugins(name)
        cls = self.worlds.get(name)
        if cls is not None and name not in self.checked_worlds:
            check_world_class(name, cls)
            self.checked_worlds.add(name)
        return cls

    def all_constraints(self) -> list[ConstraintSpec]:
        self.load_plugins()
        return sorted(self.constraints.values(), key=lambda s: (s.world, s.name.lower()))


REGISTRY = Registry()
constraint = REGISTRY.constraint
generator = REGISTRY.generator
world = REGISTRY.world

"""The constraint network: a factor graph over the continuous parameters of a skeleton."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..language.syntax import ContinuousBelief, Location


@dataclass(frozen=True)
class Variable:
    """A continuous parameter shared by every step that uses the same value."""

    name: str
    type: str
    dimension: int
    origin: str  # e.g. "initial p-d1" or "step 2 (place d1 shelf) ?g"
    belief: ContinuousBelief | None = None  # set for values the problem's belief describes
    step: int = -1  # the step that chooses this value; -1 for values from the initial state


@dataclass(frozen=True)
class Factor:
    """One constraint atom of one step. ``arguments`` holds, in the atom's order, a variable
    index (``int``) for each continuous argument and the object name for each symbolic one."""

    constraint: str
    arguments: tuple[int | str, ...]
    step: int
    loc: Location | None = None

    @property
    def variables(self) -> tuple[int, ...]:
        return tuple(a for a in self.arguments if isinstance(a, int))


@dataclass
class ConstraintNetwork:
    variables: list[Variable] = field(default_factory=list)
    factors: list[Factor] = field(default_factory=list)
    # per skeleton step: continuous parameter name -> variable index
    step_bindings: list[dict[str, int]] = field(default_factory=list)

    def index(self, name: str) -> int:
        return next(i for i, v in enumerate(self.variables) if v.name == name)

    def factors_of(self, var: int) -> list[int]:
        return [j for j, f in enumerate(self.factors) if var in f.variables]

    def label(self, factor: Factor) -> str:
        args = [self.variables[a].name if isinstance(a, int) else a for a in factor.arguments]
        return f"{factor.constraint}(" + ", ".join(args) + ")"

    def to_dot(self) -> str:
        """Graphviz DOT: circles for variables, boxes for factors (as in the paper's Fig. 3)."""
        lines = ["graph constraint_network {", "  rankdir=LR;", '  node [fontname="Helvetica"];']
        for i, v in enumerate(self.variables):
            style = ', style=filled, fillcolor="#dde8f5"' if v.belief is not None else ""
            lines.append(f'  v{i} [label="{v.name}\\n{v.type}", shape=ellipse{style}];')
        for j, f in enumerate(self.factors):
            lines.append(f'  f{j} [label="{f.constraint}\\nstep {f.step}", shape=box];')
            for a in f.variables:
                lines.append(f"  f{j} -- v{a};")
        lines.append("}")
        return "\n".join(lines) + "\n"

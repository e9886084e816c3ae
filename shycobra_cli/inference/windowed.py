"""Receding-horizon binding of long skeletons.

Max-product messages travel one factor per iteration, so on a 20-step skeleton (serve-meal:
~90 factors in one chain of configurations) ten iterations do not carry a late constraint back
to the early choices it depends on, and every iteration pays for every factor. A long skeleton
is therefore bound in overlapping windows of ``window`` steps:

1. the window [s, s + W) is a network of its own: the factors of its steps, the variables those
   steps choose free, every value an earlier window committed fixed (a ``Known`` belief);
2. PMPNBP binds it; the values chosen by its first ``commit`` steps are committed, the rest
   are bound again by the next window, which starts at s + C — so each choice has seen at least
   W − C steps of what follows it (the grasp picked and the place that needs it; the
   configuration a motion ends in and the IK the next step wants from it);
3. a window that leaves factors beyond tolerance is retried once from one commit length
   earlier, releasing those committed values.

A variable counts as chosen by the first step that constrains it (``choice_steps``): for the
compiler's networks the step that chooses it, for an initial pose under noise the first step
that reads it. The result is reported on the whole network, as ``infer`` does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..language.syntax import Known
from ..network.graph import ConstraintNetwork


@dataclass(frozen=True)
class Window:
    start: int  # first skeleton step of the window
    stop: int  # one past its last step
    commit: int  # values chosen by steps before this are committed after the window


def choice_steps(net: ConstraintNetwork) -> list[int]:
    """Per variable, the step whose window decides it: the first step with a factor on it —
    the step that chooses it, as the compiler builds networks, or for an initial value the
    first step that reads it; a variable no factor reads is decided by the step that chooses
    it (the last step for an initial one), a known value by none (-1)."""
    first: dict[int, int] = {}
    for f in net.factors:
        for a in f.variables:
            first[a] = min(first.get(a, f.step), f.step)
    last = steps_of(net) - 1
    return [
        -1 if isinstance(v.belief, Known) else first.get(i, v.step if v.step >= 0 else last)
        for i, v in enumerate(net.variables)
    ]


def windows(steps: int, size: int, commit: int) -> list[Window]:
    """The windows covering ``steps`` skeleton steps: ``size`` long, ``commit`` apart."""
    out, start = [], 0
    while True:
        stop = min(start + size, steps)
        if stop == steps:
            out.append(Window(start, stop, steps))
            return out
        out.append(Window(start, stop, start + commit))
        start += commit


def subnetwork(
    net: ConstraintNetwork, chosen: list[int], window: Window, committed: dict[int, np.ndarray]
) -> tuple[ConstraintNetwork, list[int]]:
    """The window's network and, per sub-variable, its index in ``net``: variables decided in
    the window free, the committed ones ``Known``, factors of the window's steps only."""
    factors = [f for f in net.factors if window.start <= f.step < window.stop]
    used = sorted(
        {a for f in factors for a in f.variables}
        | {a for a, c in enumerate(chosen) if window.start <= c < window.stop}
    )
    sub = ConstraintNetwork()
    index = {}
    for a in used:
        v = net.variables[a]
        if a in committed:
            v = replace(v, belief=Known(v.name, tuple(float(x) for x in committed[a])))
        elif not (window.start <= chosen[a] < window.stop) and not isinstance(v.belief, Known):
            raise AssertionError(f"variable {v.name} neither committed nor in the window")
        index[a] = len(sub.variables)
        sub.variables.append(v)
    for f in factors:
        sub.factors.append(
            replace(f, arguments=tuple(index[a] if isinstance(a, int) else a for a in f.arguments))
        )
    return sub, used


def steps_of(net: ConstraintNetwork) -> int:
    """Skeleton steps the network spans (by its factors and chosen variables)."""
    return 1 + max([f.step for f in net.factors] + [v.step for v in net.variables], default=-1)

"""Joint-space motion planning for the arm with OMPL's RRT-Connect (the ``ompl`` wheel),
straight line first, shortcut by OMPL's path simplifier, and reduced to the via points of a
kitchen trajectory.

OMPL draws from its own random generators, each seeded when it is made from a process-wide
seed generator. Every planning call reseeds that generator from the caller's numpy Generator
(``ompl.util.RNG.setSeed``) before it makes its planner and simplifier, so a path is a
function of its inputs and that Generator's state — not of what the process planned before
(seeded once per process, a test's paths depended on the tests run before it in the same
process).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache

import numpy as np

from ..via_points import dense_path, straight_line


def _ompl():
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    return ob, og, ou


def seed_from(rng: np.random.Generator) -> None:
    """Reseed OMPL's seed generator from ``rng``: the random generators OMPL makes from now
    on (a planner's sampler, a path simplifier's) draw a stream fixed by ``rng``'s state.
    OMPL logs an error when reseeded after its first draw; its log is off."""
    _, _, ou = _ompl()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(rng.integers(1, 2**31 - 1)))


@cache
def bisection_order(segments: int) -> np.ndarray:
    """The interior states 1 … segments − 1 of a motion in the order OMPL's
    DiscreteMotionValidator checks them: the middle first, then the middles of the halves,
    breadth first."""
    order, queue = [], [(1, segments - 1)] if segments >= 2 else []
    while queue:
        first, last = queue.pop(0)
        mid = (first + last) // 2
        order.append(mid)
        if first < mid:
            queue.append((first, mid - 1))
        if last > mid:
            queue.append((mid + 1, last))
    return np.array(order, dtype=int)


@dataclass
class MotionChecks:
    """OMPL's discrete motion check (the end state, then the interior states at the space's
    resolution in bisection order, stopping at the first invalid one) with the states of a
    motion checked in a few batched calls instead of one Python callback each. It counts the
    state checks OMPL's own validator would have made (``checks``), so the budget ends a
    search where it did and the same seed gives the same path."""

    valid: Callable[[np.ndarray], np.ndarray]
    dim: int
    first_batch: int = 4  # states checked before the rest: most invalid motions end early
    checks: int = 0
    space: object = field(default=None, repr=False)  # the OMPL state space (segment counts)

    def state(self, state) -> bool:
        self.checks += 1
        return bool(self.valid(self.array(state)[None])[0])

    def array(self, state) -> np.ndarray:
        return np.array([state[i] for i in range(self.dim)])

    def motion(self, s1, s2) -> bool:
        a, b = self.array(s1), self.array(s2)
        order = bisection_order(int(self.space.validSegmentCount(s1, s2)))
        nd = len(order) + 1
        # RealVectorStateSpace::interpolate: from + (to - from) * t, t = mid / nd
        states = np.concatenate([b[None], a + (b - a) * (order / nd)[:, None]])
        done = 0
        for end in (min(self.first_batch, len(states)), len(states)):
            if end <= done:
                continue
            ok = self.valid(states[done:end])
            bad = np.flatnonzero(~ok)
            if len(bad):
                self.checks += int(bad[0]) + 1
                return False
            self.checks += end - done
            done = end
        return True


@cache
def _validator_class(ob):
    """An ``ob.MotionValidator`` that asks ``MotionChecks`` (defined once OMPL is imported)."""

    class BatchedMotionValidator(ob.MotionValidator):
        def __init__(self, si, checks: MotionChecks):
            super().__init__(si)
            self.checks = checks

        def checkMotion(self, s1, s2) -> bool:  # OMPL's name
            return self.checks.motion(s1, s2)

    return BatchedMotionValidator


def offsets_from_path(q0: np.ndarray, q1: np.ndarray, states: np.ndarray, via: int) -> np.ndarray:
    """The path as ``via`` via points, returned as offsets from the straight line q0 → q1 (the
    kitchen's trajectory encoding). A path with at most ``via`` interior states keeps them
    exactly (the remaining via points halve its last segment); a longer one is resampled at
    evenly spaced arc lengths."""
    interior = states[1:-1]
    if len(interior) <= via:
        points = list(interior)
        while len(points) < via:
            last = points[-1] if points else q0
            points.append((last + q1) / 2)
        return (np.array(points) - straight_line(q0, q1, via)).reshape(-1)
    seg = np.linalg.norm(np.diff(states, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 1e-12:
        return np.zeros(via * len(q0))
    out = []
    for k in range(1, via + 1):
        u = k / (via + 1)
        point = np.array([np.interp(u * s[-1], s, states[:, d]) for d in range(states.shape[1])])
        out.append(point - (q0 + u * (q1 - q0)))
    return np.concatenate(out)


def plan_path(
    q0: np.ndarray,
    q1: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    valid: Callable[[np.ndarray], np.ndarray],
    rng: np.random.Generator,
    max_checks: int = 2500,
) -> np.ndarray | None:
    """States of a collision-free path q0 → q1 (None if RRT-Connect finds none within
    ``max_checks`` state validity checks — a budget in checks, not seconds, so that the same
    seed gives the same path on any machine). ``valid`` says which rows of an (S, dof) array
    of configurations are collision-free; OMPL asks it a single state (start, goal, tree
    growth) or a whole motion's states, in two batches (``MotionChecks``)."""
    if not valid(np.stack([q0, q1])).all():
        return None
    straight = dense_path(q0[None], np.zeros((1, 0)), q1[None], per_segment=16)[0]
    if valid(straight).all():
        return np.stack([q0, q1])
    ob, og, _ = _ompl()
    seed_from(rng)
    dim = len(q0)
    space = ob.RealVectorStateSpace(dim)
    bounds = ob.RealVectorBounds(dim)
    for i in range(dim):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    checks = MotionChecks(valid, dim, space=space)
    setup.setStateValidityChecker(checks.state)
    info = setup.getSpaceInformation()
    info.setStateValidityCheckingResolution(0.01)
    info.setMotionValidator(_validator_class(ob)(info, checks))
    start, goal = space.allocState(), space.allocState()
    for i in range(dim):
        start[i], goal[i] = float(q0[i]), float(q1[i])
    setup.setStartAndGoalStates(start, goal)
    setup.setPlanner(og.RRTConnect(setup.getSpaceInformation()))
    polls = [0]  # the planner polls the budget; a cap on that too, should it stop checking

    def spent() -> bool:
        polls[0] += 1
        return checks.checks >= max_checks or polls[0] >= 50 * max_checks

    budget = ob.PlannerTerminationCondition(spent)
    if not setup.solve(budget) or not setup.haveExactSolutionPath():
        return None
    path = setup.getSolutionPath()
    og.PathSimplifier(setup.getSpaceInformation()).simplifyMax(path)
    return np.array(
        [[path.getState(k)[i] for i in range(dim)] for k in range(path.getStateCount())]
    )

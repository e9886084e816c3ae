"""SS-Replan*: the sampling baseline of the paper's §VI, on the same skeleton and world.

SS-Replan (Garrett et al.) binds a plan skeleton the PDDLStream way: it *samples* the streams
(a pose, a grasp, an IK solution, an RRT-Connect path), *tests* the constraints on the
samples, *commits* the first binding that satisfies them, and samples more when none does.
SS-Replan* here keeps exactly that on shycobra's constraint network, step by step:

1. every value the belief describes is fixed at its most likely value (the particle of
   highest weight, a Gaussian's mean) — uncertainty about poses lives only in the belief,
   and execution noise on the arm is ignored;
2. for each skeleton step in order, a batch of candidate values for the variables the step
   chooses is drawn from the registered generators (streams), each variable from the first
   of its factors whose other arguments are bound, planners preferred for trajectories;
3. the step's constraints are tested on the batch — cheap ones first, collision checks only
   on the survivors, at the validation's fine resolution — and the first candidate that
   satisfies every one within tolerance is committed;
4. when ``attempts`` batches bring none, the previous step's commitment is undone and
   re-sampled (chronological backtracking), within a total budget of batches — and within
   the deadline: at it the sampler stops before its next batch, and the steps not yet
   committed keep a generator sample each (reported violated, the result ``timed_out``).

What it simplifies from SS-Replan: no focused/optimistic stream evaluation and no
re-planning of the skeleton from stream failures (the skeleton is Fast Downward's, as for
SHY-COBRA), and no deferred (cost-aware) streams. See docs/baseline.md.
"""

from __future__ import annotations

import time

import numpy as np

from ..deadline import Deadline
from ..inference.pmpnbp import PMPNBPConfig
from ..inference.result import InferenceResult
from ..inference.run import factor_reports, refined
from ..inference.sequential import SequentialConfig, SequentialSampler
from ..network.graph import ConstraintNetwork
from ..plugins import Registry


def bind(
    net: ConstraintNetwork,
    registry: Registry,
    world,
    world_name: str,
    rng: np.random.Generator,
    config: PMPNBPConfig | None = None,
    noise: dict[str, np.ndarray] | None = None,
    sampling: SequentialConfig | None = None,
    deadline: Deadline | None = None,
) -> InferenceResult:
    """Bind every variable of ``net`` by SS-Replan*'s sample-test-commit (module docstring),
    stopping at ``deadline`` with the best partial binding. ``config`` and ``noise`` are
    accepted for a common signature with ``infer``; the baseline ignores execution noise by
    design."""
    del config, noise
    t0 = time.perf_counter()
    sampler = SequentialSampler(
        net, registry, world, world_name, rng, sampling or SequentialConfig(), deadline
    )
    with refined(world):
        bound, _ = sampler.run()
        # a variable left unbound (budget spent) keeps a generator sample, reported violated
        for i in range(len(net.variables)):
            if i not in bound:
                rows = sampler.draw([i], bound, 1)
                bound[i] = rows[i][0]
        assignment = {v.name: bound[i] for i, v in enumerate(net.variables)}
        reports = factor_reports(net, registry, world, world_name, assignment)
    return InferenceResult(
        assignment,
        reports,
        sampler.batches,
        [],
        {"sampling": time.perf_counter() - t0},
        timed_out=sampler.timed_out,
    )

"""PMPNBP's configuration: M, K, J and every rule's parameter, with the measurement behind
each default (docs/algorithm.md); and the names of the reasons the iterations stop."""

from __future__ import annotations

from dataclasses import dataclass

from .sequential import SequentialConfig

WARM_START = SequentialConfig(budget=100)  # batches the warm start may spend (of 10 samples)


SUBSAMPLE_WEIGHTS = ("success", "per-source", "density", "mean")  # PMPNBPConfig.subsample_weights

# why the iterations stopped (``InferenceResult.stop``): the best assignment satisfies every
# factor and the hard part of its joint weight has not risen by ``min_gain`` for ``patience``
# iterations; it has not, but the warm start's feasible binding is there to fall back on (the
# ablation only); K iterations run; the deadline
STOP_CONVERGED, STOP_SETTLED, STOP_CEILING, STOP_DEADLINE = (
    "converged",
    "settled",
    "ceiling",
    "deadline",
)
# none ran: a replan's kept values left a step no particle of the forward pass satisfies, and
# they are released before any iteration (inference/run.py)
STOP_UNHELD = "unheld"


@dataclass(frozen=True)
class PMPNBPConfig:
    samples: int = 100  # M
    iterations: int = 10  # K
    combine: str = "product"  # product (PMPNBP belief on the shared support) | union
    # J, when planning and when acting: on wash at 15 mrad J = 1 erred 1.83 a run against
    # J = 16's 0.67 (3.8x the planning time); J = 100 costs 4x J = 16 an iteration and changed
    # no error measured at δp 4 mm x3 (docs/benchmark.md)
    noise_subsamples: int = 16
    # how the J sub-samples' weights mix: "density" — each by its normalised Gaussian
    # density p̂(φ^j), the paper's Eq. of §IV-F read literally, which counts the density
    # twice (the draws already follow it): sub-sample 0 (the value as planned, the peak)
    # takes 37-59 % of a 7-joint mixture, an effective 2.7-4.9 of 16; "mean" — each 1/J,
    # the Monte Carlo estimate of the expected weight under the noise. Measured (retrieve
    # and wash at δc 15 mrad, 12 problems each, J = 16): "mean" made more errors, 4.75 and
    # 3.33 a run against 2.58 and 2.08 (29 drawer grasp misses on retrieve against 12): the
    # inference fits the binding to the 15 fixed draws, and the density's weight on the
    # binding as planned is what keeps it from that (retrieve and wash, 12 problems);
    # under perception noise the mean made fewer (δp 4 mm x3: 0.50 and 0.67 against 1.08
    # and 0.92): paired with ε = 0, the belief's mode took 73 % of a pick's mixture and its
    # shape hardly counted. "per-source" — each source on its own, the noise by density,
    # the belief's draws by their mean, combined as independent (``_per_source``): 0.75 and
    # 0.75 there, 0.17 and 0.42 at δc 7 mrad (density 0.50 and 0.25, mean 0.83 and 0.58;
    # the same 12 problems a task). "success" (the default): a factor that declares the
    # probability its step executes (``constraint(success=…)``: the kitchen's Grip, a
    # capture region's Gaussian mass) is weighed by it, without sub-samples; the others per
    # source
    subsample_weights: str = "success"  # or "per-source", "density", "mean" (SUBSAMPLE_WEIGHTS)
    # J of an expensive factor (collision along a path: its cost is J paths a sample) is at
    # most this: at J = 100 the paths took 4.0 of a retrieve iteration's 0.56 s
    # (benchmarks/inference.py); the cheap factors that decide a pick (Grip) get all J
    expensive_subsamples: int = 8
    # values a belief describes (not Known) are nature's, not the plan's: held at their most
    # likely value, their J sub-samples drawn from the belief enter the robust weights (False:
    # inferred jointly with the rest, the belief a prior — estimation rather than planning)
    robust_beliefs: bool = True
    bandwidth: float = 0.5  # kernel width relative to the belief's spread (× M^(-1/(d+4)))
    # kernel width floor, relative to the variable's range: explore * decay**(iteration - 1),
    # never below min_bandwidth — coarse to fine, so a collapsed belief can still move
    explore: float = 0.05
    decay: float = 0.6
    min_bandwidth: float = 1e-4
    patience: int = 3
    # an iteration raising the best joint log weight by less than this (a factor's weight by
    # 10 %) counts as not improving: margins (Grip, placements) keep improving by crumbs
    min_gain: float = 0.1
    decode_sweeps: int = 6
    # a decoding sweep that raises the joint log weight by less than this is the last one
    # (docs/algorithm.md: late sweeps only shorten paths a little)
    decode_min_gain: float = 0.1
    # ... and once every factor is within tolerance, a sweep gaining less than this is the
    # last: a gain of 1 is one factor's violation going from 1.4 scales to 0 (on the kitchen's
    # cook, sweeps 3-5 gained 0.37, 0.18, 0.60 of 1454 and took 1.8 of the decoding's 3.0 s)
    decode_settled_gain: float = 1.0
    # after the first decoding sweep, revisit only the variables next to one that changed
    active_set: bool = True
    # coordinate-ascent sweeps over the samples for each iteration's max-product assignment
    iteration_sweeps: int = 1
    proposals: float = 0.25  # share of each draw proposed by generators from the neighbours' x̂
    lazy_top: int = 8  # candidates that expensive factors are evaluated on when decoding
    lazy_messages: int = 20  # samples an expensive factor's message is evaluated on (of M)
    # receding horizon (inference/windowed.py): skeletons longer than ``window`` steps are
    # bound in windows of that many steps, ``window_commit`` apart; 0 binds everything at once
    window: int = 0
    window_commit: int = 4
    # an ablation, off by default: start from a sequential sample-test-commit binding (the
    # baseline's binder, inference/sequential.py) as the elite sample, where one is found,
    # and return it where PMPNBP's own decoded binding leaves a factor violated
    warm_start: bool = False
    # the initial samples as M particles swept along the skeleton once, each step's factors
    # checked and the failed particles drawn again or replaced (inference/forward.py); False:
    # each variable drawn from its generators without a check (``initial_samples``)
    forward_pass: bool = True
    # a replan keeps the carried values that still hold and re-infers only what the change
    # touches (inference/reuse.py); False: every value is inferred again, from the carried
    # ones as elite samples
    keep_holding: bool = True

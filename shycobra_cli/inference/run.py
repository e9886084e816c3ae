"""Binding a constraint network by PMPNBP: the whole network at once (with the warm start from
the sequential sampler, then decoding) or window after window; and the factor reports of any
binding. Each stops at its ``Deadline`` with the best binding it has (``timed_out``)."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..deadline import Deadline
from ..errors import InputError
from ..network.graph import ConstraintNetwork
from ..plugins import Registry
from .config import STOP_UNHELD
from .forward import forward_pass
from .initialization import initial_samples
from .pmpnbp import SUBSAMPLE_WEIGHTS, WARM_START, PMPNBPConfig, _Inference
from .priors import sample_belief
from .result import FactorReport, InferenceResult
from .reuse import RELEASES, kept_values, released, with_kept
from .robust import refined
from .sequential import SequentialSampler
from .windowed import choice_steps, steps_of, subnetwork, windows


def _infer_whole(
    net, registry, world, world_name, rng, config, noise, deadline: Deadline, start=None,
    quit_unheld: bool = False,
) -> InferenceResult:  # fmt: skip
    """PMPNBP on the whole network (see ``infer``). ``quit_unheld``: where the forward pass
    leaves no particle that holds every step (a replan's kept values leave a step no binding),
    stop there with the elite's reports (``stop`` STOP_UNHELD) for the caller to release the
    kept values they name, rather than iterate and decode towards a violated binding."""
    t0 = time.perf_counter()
    engine = _Inference(net, registry, world, world_name, rng, config, noise, deadline)
    if config.forward_pass:
        forward = forward_pass(
            engine,
            registry,
            world_name,
            config.samples,
            deadline,
            quit_unheld and not config.warm_start,
        )
        init = forward.samples
    else:
        init = initial_samples(net, registry, world, world_name, rng, config.samples, deadline)
    for i, (value, _) in engine.believed.items():  # held at its most likely value
        init[i][0] = value
    seconds, warm = {}, None
    if config.warm_start:
        t = time.perf_counter()
        with refined(world):
            bound, complete = SequentialSampler(
                net, registry, world, world_name, rng, WARM_START, deadline
            ).run()
        for i, x in bound.items():  # the elite sample of each free variable
            if not engine.fixed[i]:
                init[i][0] = x
        if complete:
            warm = [init[i][0].copy() for i in range(len(net.variables))]
        seconds["warm_start"] = time.perf_counter() - t
    # an earlier binding's values (a replan's ``start``) join as the next elite sample
    if start:
        _join_start(engine, init, start, slot=1 if warm is not None else 0)
    if quit_unheld and config.forward_pass and forward.holding == 0 and warm is None:
        elite = [s[0] for s in init]
        with refined(world):
            reports = engine.reports(elite, robust=True)
        if forward.unheld is not None:  # the steps after it were drawn once, unchecked
            reports = [r for r in reports if r.step <= forward.unheld]
        return InferenceResult(
            {v.name: elite[i] for i, v in enumerate(net.variables)},
            reports,
            0,
            seconds={"generators": time.perf_counter() - t0},
            timed_out=engine.out_of_time(),
            stop=STOP_UNHELD,
        )
    t1 = time.perf_counter()
    best, history, iterations, candidates = engine.run(init, settle=warm is not None)
    t2 = time.perf_counter()
    with refined(world):
        assign = engine.decode(best, candidates)
        timed_out = engine.timed_out  # the deadline stopped an iteration or a sweep
        reports = engine.reports(assign, robust=True)
        if warm is not None and any(not r.satisfied for r in reports):
            # the maximum joint weight left a factor just beyond tolerance where the warm
            # start satisfied them all: a feasible binding beats a heavier infeasible one
            warm_reports = engine.reports(warm, robust=True)
            if all(r.satisfied for r in warm_reports):
                assign, reports = warm, warm_reports
    t3 = time.perf_counter()
    return InferenceResult(
        {v.name: assign[i] for i, v in enumerate(net.variables)},
        reports,
        iterations,
        history,
        {
            "generators": t1 - t0 - seconds.get("warm_start", 0.0),
            **seconds,
            "pmpnbp": t2 - t1,
            "decode": t3 - t2,
        },
        timed_out=timed_out,
        stop=engine.stop,
    )


def _join_start(engine, init: list[np.ndarray], start: dict[int, np.ndarray], slot: int) -> None:
    """Put the elite with a replan's earlier values (``start``) in place of its own at
    ``slot`` of the samples, and the elite as it was behind it — or, where the elite as it
    was holds the heavier joint weight (the forward pass's particle beats what an observation
    left of the earlier binding), the other way round."""
    elite = [s[slot].copy() for s in init]
    started = [
        (x if (x := start.get(i)) is not None and not engine.fixed[i] else elite[i])
        for i in range(len(init))
    ]
    with engine.finely():
        first, second = (
            (started, elite)
            if sum(engine.joint_parts(started)) >= sum(engine.joint_parts(elite))
            else (elite, started)
        )
    for i, s in enumerate(init):
        if engine.fixed[i] or len(s) <= slot:
            continue
        s[slot] = first[i]
        if len(s) > slot + 1:
            s[slot + 1] = second[i]


def factor_reports(
    net: ConstraintNetwork, registry: Registry, world, world_name: str, assignment: dict
) -> list[FactorReport]:
    """Every factor of ``net`` evaluated at ``assignment`` (variable name -> value)."""
    engine = _Inference(
        net, registry, world, world_name, np.random.default_rng(0), PMPNBPConfig(), {}
    )
    return engine.reports([np.asarray(assignment[v.name], float) for v in net.variables])


def _infer_windowed(
    net, registry, world, world_name, rng, config, noise, deadline: Deadline
) -> InferenceResult:
    """Bind window after window (inference/windowed.py), then report on the whole network.
    At the deadline the window being bound keeps the best binding it has, and the variables
    of the windows not reached get a generator sample each."""
    chosen = choice_steps(net)
    committed: dict[int, np.ndarray] = {}
    history, iterations, seconds, timed_out, stop = [], 0, {}, False, ""
    for window in windows(steps_of(net), config.window, config.window_commit):
        if deadline.expired():
            timed_out = True
            break
        attempts = [window]
        if window.start > 0:
            attempts.append(replace(window, start=max(0, window.start - config.window_commit)))
        for attempt in attempts:
            kept = {a: x for a, x in committed.items() if chosen[a] < attempt.start}
            sub, used = subnetwork(net, chosen, attempt, kept)
            result = _infer_whole(sub, registry, world, world_name, rng, config, noise, deadline)
            history.extend(result.history)
            iterations += result.iterations
            stop = result.stop
            for key, value in result.seconds.items():
                seconds[key] = seconds.get(key, 0.0) + value
            if result.solved or result.timed_out:
                break
        committed = kept
        timed_out = result.timed_out
        for k, a in enumerate(used):
            if a not in committed and (chosen[a] < attempt.commit or timed_out):
                committed[a] = np.asarray(result.assignment[sub.variables[k].name], float)
        if timed_out:
            break
    t0 = time.perf_counter()
    engine = _Inference(net, registry, world, world_name, rng, config, noise)
    sampler = None
    for i, v in enumerate(net.variables):
        if i in committed:
            continue
        if v.belief is not None:  # known values (and, past the deadline, believed ones)
            committed[i] = sample_belief(v.belief, rng, 1, v.dimension)[0]
        else:  # past the deadline: a window not reached
            sampler = sampler or SequentialSampler(
                net, registry, world, world_name, rng, WARM_START
            )
            committed[i] = sampler.draw([i], committed, 1)[i][0]
    assign = [committed[i] for i in range(len(net.variables))]
    with refined(world):
        reports = engine.reports(assign, robust=True)
    seconds["decode"] = seconds.get("decode", 0.0) + time.perf_counter() - t0
    return InferenceResult(
        {v.name: assign[i] for i, v in enumerate(net.variables)},
        reports,
        iterations,
        history,
        seconds,
        timed_out=timed_out,
        stop=stop,
    )


def _add_seconds(result: InferenceResult, spent: dict[str, float]) -> None:
    """Count ``spent`` (earlier attempts' time, by stage) into the result's."""
    for key, value in spent.items():
        result.seconds[key] = result.seconds.get(key, 0.0) + value


def infer(
    net: ConstraintNetwork,
    registry: Registry,
    world,
    world_name: str,
    rng: np.random.Generator,
    config: PMPNBPConfig | None = None,
    noise: dict[str, np.ndarray] | None = None,
    deadline: Deadline | None = None,
    start: dict[int, np.ndarray] | None = None,
) -> InferenceResult:
    """Bind every variable of ``net`` by max-product PMPNBP (see the module docstring); a
    skeleton longer than ``config.window`` steps window by window (inference/windowed.py).
    At ``deadline`` it stops with the best binding so far, ``timed_out``. ``start``: values
    of some variables to start from (a replan's earlier binding, ``network/carry.py``):
    those that still hold are kept and the rest re-inferred from them as elite samples
    (``keep_holding``, inference/reuse.py); where that leaves a factor violated, the kept
    values next to it are released (``released``), and the whole network is bound again
    where that fails too."""
    config = config or PMPNBPConfig()
    deadline = deadline or Deadline()
    if config.subsample_weights not in SUBSAMPLE_WEIGHTS:
        raise InputError(
            f"subsample_weights must be one of {', '.join(SUBSAMPLE_WEIGHTS)}, "
            f"not {config.subsample_weights!r}"
        )
    if config.combine not in ("union", "product"):
        raise InputError(f"combine must be 'union' or 'product', not {config.combine!r}")
    if config.window and not 0 < config.window_commit <= config.window:
        raise InputError(
            f"window_commit must be between 1 and window ({config.window}), "
            f"not {config.window_commit}"
        )
    if config.window and steps_of(net) > config.window:
        return _infer_windowed(net, registry, world, world_name, rng, config, noise or {}, deadline)
    if start and config.keep_holding:
        t0 = time.perf_counter()
        with refined(world):
            kept = kept_values(net, registry, world, world_name, start)
        spent = {"reuse": time.perf_counter() - t0}
        rest = {i: x for i, x in start.items() if i not in kept}
        for attempt in range(RELEASES + 1):
            if not kept:
                break
            result = _infer_whole(
                with_kept(net, kept), registry, world, world_name, rng, config, noise or {},
                deadline, rest, quit_unheld=True,
            )  # fmt: skip
            _add_seconds(result, spent)
            result.kept = len(kept)
            if result.solved or result.timed_out:
                return result
            spent = result.seconds  # every attempt's time counts
            if attempt == RELEASES:
                break
            # release what the violated factors touch; start again from what this attempt found
            freed = released(net, kept, [f.variables for f in result.violated])
            if freed.keys() == kept.keys():
                break  # the violated factors touch no kept value: the same attempt again
            kept = freed
            found = [np.asarray(result.assignment[v.name], float) for v in net.variables]
            rest = {
                i: found[i]
                for i, v in enumerate(net.variables)
                if v.belief is None and i not in kept
            }
        result = _infer_whole(
            net, registry, world, world_name, rng, config, noise or {}, deadline, start
        )
        _add_seconds(result, spent)
        return result
    return _infer_whole(net, registry, world, world_name, rng, config, noise or {}, deadline, start)

"""What a step's observations do to the robot's belief (paper Algorithm 1's update): Bayes'
rule for each observed fact and pose, a pose belief following its object's most likely
location, categoricals that became certain turned into facts; the pose a placement gives an
object (``put_down``)."""

from __future__ import annotations

import numpy as np

from ..worlds.contract import World
from .belief import Belief, ParticleSet
from .noise import NoiseModel
from .outcome import ContactObservation, FactObservation, PoseObservation, StepOutcome
from .state import BelievedState


def observe(
    outcome: StepOutcome,
    state: BelievedState,
    belief: Belief,
    noise: NoiseModel,
    world: World,
    rng: np.random.Generator,
    assumed: dict,
) -> set[str]:
    """Bayes' rule for each observation: facts first, then an object's pose belief follows
    its most likely location (as ``world`` says), then pose observations (resampled from
    ``rng``); categoricals that became certain turn into facts of the state. The names of the
    pose beliefs that changed."""
    changed = set()
    for obs in outcome.observations:
        if isinstance(obs, FactObservation):
            cat = belief.categorical_of(obs.fact)
            if cat is not None:
                cat.observe(obs.fact, obs.holds)
    follow_location_changes(world, belief, state, assumed)
    contradicted = {}  # a belief what was felt contradicts: re-seeded by the next look
    for obs in outcome.observations:  # what a failure felt, before what the robot then saw
        if isinstance(obs, ContactObservation):
            where = state.holder_of("at", obs.obj)
            if where is not None and where in belief.continuous:
                particles = belief.continuous[where]

                def felt(values, obj=obs.obj, likelihood=obs.likelihood):
                    # of the object where it is: a load's pose carried on (World.located_as)
                    located = world.located_as(
                        obj, values, state.facts, lambda name: belief.continuous[name].mean
                    )
                    return likelihood(located)

                if not particles.weigh(felt(particles.values)):
                    contradicted[where] = felt
                changed.add(where)
    for obs in outcome.observations:
        if isinstance(obs, PoseObservation):
            where = state.holder_of("at", obs.obj)
            if where is not None and where in belief.continuous:
                # e.g. a load's pose is the loading pose (World.perceived_as)
                seen = world.perceived_as(
                    obs.obj, obs.value, state.facts, lambda name: belief.continuous[name].mean
                )
                spread = noise.pose_std if obs.covariance is None else obs.covariance
                particles = belief.continuous[where]
                felt = contradicted.pop(where, None)
                particles.observe(seen, spread, rng, reseed=obs.disturbed or felt is not None)
                if felt is not None:  # the look's belief, and what was felt of it
                    particles.weigh(felt(particles.values))
                changed.add(where)
    state.facts.update(belief.settle())
    return changed


def follow_location_changes(
    world: World, belief: Belief, state: BelievedState, assumed: dict
) -> None:
    """When the most likely location of an object changes (the pear is not in drawer 2, so
    drawer 1 it is), its pose belief moves with it, as the world says (``location_offset``)."""
    for cat in belief.categoricals:
        fact = cat.most_likely
        before = assumed.get(id(cat))
        assumed[id(cat)] = fact
        if before is None or before == fact:
            continue
        offset = world.location_offset(before, fact)
        where = state.holder_of("at", fact.args[0])
        if offset is not None and where in belief.continuous:
            belief.continuous[where].shift(offset)


def put_down(
    fresh: list[str],
    state: BelievedState,
    belief: Belief,
    stood: dict[str, str],
    rng: np.random.Generator,
    world: World,
) -> None:
    """A pose the step's effect gave an object (``fresh``: the belief is the aimed value
    alone) takes on the uncertainty of where the object stood when it was taken
    (``ParticleSet.put_down``), before the step's observations update it — but for the
    axes the surface it was put on fixes (``World.resting_axes``), exact at the aimed
    value. Taken from an exact pose, it is that value, exact on those axes only: the look
    after the placement re-seeds the rest, conditioned on them. Re-seeded wholly, a tray
    put on the dining table was believed 14.6 mm below where it stood (one look, 24 mm
    along the camera's ray), the pear it carried as low, and that height, exact in the
    pear's belief, bent every look at the pear by up to 40 mm (serve-meal, δp 8 mm ×3,
    bench --seed 6363 problem 7)."""
    for name in fresh:
        obj = next(
            (f.args[0] for f in state.facts if f.predicate == "at" and f.args[1] == name), None
        )
        taken = belief.continuous.get(stood.get(obj, ""))
        if obj is None or taken is None or stood[obj] == name:
            continue
        value = belief.continuous[name].values[0]
        resting = tuple(i for i in world.resting_axes(obj) if i < min(3, len(value)))
        if not np.any(np.diag(taken.position_covariance()) > 0):
            belief.continuous[name] = ParticleSet(value[None].copy(), np.ones(1), resting)
            continue
        belief.continuous[name] = ParticleSet.put_down(value, taken, rng, exact=resting)

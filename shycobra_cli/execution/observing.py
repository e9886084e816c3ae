"""What a step's observations do to the robot's belief (paper Algorithm 1's update): Bayes'
rule for each observed fact and pose, a pose belief following its object's most likely
location, categoricals that became certain turned into facts."""

from __future__ import annotations

import numpy as np

from ..worlds.contract import World
from .belief import Belief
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

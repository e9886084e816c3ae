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
    for obs in outcome.observations:  # what a failure felt, before what the robot then saw
        if isinstance(obs, ContactObservation):
            where = state.holder_of("at", obs.obj)
            if where is not None and where in belief.continuous:
                particles = belief.continuous[where]
                particles.weigh(obs.likelihood(particles.values))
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
                belief.continuous[where].observe(seen, spread, rng, reseed=obs.disturbed)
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

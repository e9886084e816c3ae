"""A constraint's value is a function of its own arguments: the same for a candidate alone
as among others in a batch (SS-Replan* tests ten candidates at once, then reports the one it
committed alone; PMPNBP evaluates thousands). The kitchen's approach and later-grasp checks
run IK with random restarts for the targets their first start misses: each such target
restarts from the same postures, whatever else is in its batch."""

from __future__ import annotations

import numpy as np
import pytest

from shycobra_cli.plugins import REGISTRY
from shycobra_cli.worlds.kitchen.world import KitchenWorld


@pytest.fixture(scope="module")
def world():
    return KitchenWorld.create()


def _alone_and_batched(fn, args, n):
    """fn's values on the whole batch of (M, d) arguments, and on each row alone."""
    batched = np.asarray(fn(*args))
    alone = np.array(
        [fn(*[a if isinstance(a, str) else a[i : i + 1] for a in args])[0] for i in range(n)]
    )
    return batched, alone


def test_the_approach_check_of_a_posture_does_not_depend_on_its_batch(world):
    rng = np.random.default_rng(3)
    n = 24
    q = rng.uniform(world.arm.lower, world.arm.upper, (n, 7))
    fn = REGISTRY.find_constraint("Approach", "kitchen").function
    batched, alone = _alone_and_batched(lambda *a: fn(world, *a), ("stove", q), n)
    assert np.allclose(batched, alone)


def test_the_later_grasp_check_does_not_depend_on_its_batch(world):
    rng = np.random.default_rng(5)
    n = 24
    # pear poses around the stove counter, some out of reach: their first IK start misses
    p = np.column_stack(
        [
            rng.uniform(-0.6, 0.6, n),
            rng.uniform(-2.3, -1.3, n),
            np.full(n, 0.9),
            rng.uniform(-np.pi, np.pi, n),
        ]
    )
    g = np.column_stack([rng.uniform(-np.pi, np.pi, n), np.full(n, 0.06)])
    fn = REGISTRY.find_constraint("Grasp", "kitchen").function
    batched, alone = _alone_and_batched(lambda *a: fn(world, *a), ("stove", "pear", g, p), n)
    assert np.allclose(batched, alone)

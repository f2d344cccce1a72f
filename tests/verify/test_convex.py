"""The clearance lower bound of convex shapes: stopping a pair once it is certified apart."""

from __future__ import annotations

import numpy as np

from modcad.modules.shape_kinds import Box, Cylinder
from modcad.transforms import rotation
from modcad.verify.convex import Shapes, clearance_lower_bound


def _shapes(rng: np.random.Generator, count: int, spread: float) -> Shapes:
    kind = rng.choice([Cylinder.code, Box.code], count)
    axis = rng.normal(size=3)
    axes = rotation(axis / np.linalg.norm(axis), rng.uniform(-np.pi, np.pi, count))[:, :3, :3]
    size = rng.uniform(0.01, 0.05, (count, 3))
    size[kind == Cylinder.code, 2] = 0.0
    return Shapes(kind, rng.uniform(-spread, spread, (count, 3)), axes, size)


def test_stopping_once_apart_keeps_every_verdict_and_the_bound_of_the_pairs_that_step_on() -> None:
    rng = np.random.default_rng(5)
    a, b = _shapes(rng, 2000, 0.05), _shapes(rng, 2000, 0.05)
    full = clearance_lower_bound(a, b)
    early = clearance_lower_bound(a, b, until_apart=True)
    assert np.array_equal(full > 0, early > 0)  # the same pairs certified apart
    assert np.all(early <= full)  # with a weaker bound, never a larger one
    assert (early < full).any()  # some pairs did stop early
    stepped_on = early <= 0
    assert stepped_on.any() and np.array_equal(full[stepped_on], early[stepped_on])

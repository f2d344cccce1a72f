"""The compiled statics (:mod:`modcad.verify.kernels`, used for a behavior's many samples) are the NumPy
statements' (used for one state) to rounding: the loads (:meth:`LoadModel.loads`: every cut's fraction of
its limit and every component, on every design of the library and the examples and each of their own
behaviors, with the same findings) and the centre of mass."""

from __future__ import annotations

import numpy as np
import pytest

from modcad.verify import force, stability, verify
from tests.verify.verdicts import _load, capture_loads, design_names


def _loads_both_ways(config, behavior: str | None, monkeypatch: pytest.MonkeyPatch):  # noqa: ANN001, ANN202
    captured = capture_loads(monkeypatch)
    results = []
    for threshold in (1, 10**9):  # every call compiled, then none
        monkeypatch.setattr(force, "COMPILED_STATES", threshold)
        captured.clear()
        report = verify(config, behavior, dt=0.05)
        results.append((report, list(captured)))
    return results


@pytest.mark.parametrize("design", design_names())
def test_compiled_loads_are_the_numpy_loads(design: str, monkeypatch: pytest.MonkeyPatch) -> None:
    config = _load(design)
    for behavior in [None, *config.behavior_catalog.own]:
        (compiled_report, compiled), (numpy_report, reference) = _loads_both_ways(config, behavior, monkeypatch)
        assert len(compiled) == len(reference) > 0
        for (fraction_a, detail_a), (fraction_b, detail_b) in zip(compiled, reference, strict=True):
            assert fraction_a.shape == fraction_b.shape
            np.testing.assert_allclose(fraction_a, fraction_b, rtol=1e-9, atol=1e-11)
            np.testing.assert_allclose(detail_a, detail_b, rtol=1e-9, atol=1e-9)
        assert [f.message for f in compiled_report.findings] == [f.message for f in numpy_report.findings]


@pytest.mark.parametrize("design", design_names())
def test_the_compiled_centre_of_mass_is_the_numpy_one(design: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Random states of every design, with and without a payload held by its first module: the same centre of
    mass to rounding."""
    config = _load(design)
    rng = np.random.default_rng(7)
    states = config.default_state + rng.uniform(-1.0, 1.0, size=(70, len(config.joints)))
    solution = config.kinematics.solve(states)
    payload = np.zeros((70, config.module_count))
    payload[:, 0] = rng.uniform(0.0, 2.0, size=70)
    for held in (None, payload):
        monkeypatch.setattr(stability, "COMPILED_STATES", 1)
        compiled = stability.centre_of_mass(config, solution, held)
        monkeypatch.setattr(stability, "COMPILED_STATES", 10**9)
        reference = stability.centre_of_mass(config, solution, held)
        np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12)

"""The compiled statics (:mod:`modcad.verify.kernels`, used for a behavior's many samples) are the NumPy
statements' (used for one state) to rounding: the loads (:meth:`LoadModel.loads`: every cut's fraction of
its limit and every component, on every design of the library and the examples and each of their own
behaviors, with the same findings) and the centre of mass."""

from __future__ import annotations

from importlib import import_module

import numpy as np
import pytest

from modcad.verify import force, stability, verify
from tests.verify.verdicts import _load, capture_loads, design_names

verify_module = import_module("modcad.verify.verify")  # the module (the package's ``verify`` is the function)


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


def _support_cases() -> list[tuple[np.ndarray, np.ndarray]]:
    """Touching points (K, 2) and a centre of mass: random polygons with the centre inside and outside, and
    the degenerate supports: one point (also repeated), two, several on a line, a square's corners with
    points on its edges, duplicates that differ below the rounding."""
    rng = np.random.default_rng(11)
    cases = []
    for k in range(200):
        points = rng.uniform(-0.2, 0.2, size=(int(rng.integers(3, 25)), 2))
        cases.append((points, rng.uniform(-0.3, 0.3, size=2) if k % 2 else points.mean(axis=0)))
    square = np.array([[0, 0], [0.1, 0], [0.1, 0.1], [0, 0.1], [0.05, 0], [0.1, 0.05], [0.05, 0.05]])
    line = np.array([[0.0, 0.0], [0.05, 0.05], [0.1, 0.1], [0.02, 0.02]])
    for centre in ([0.05, 0.02], [0.2, 0.05], [0.05, 0.1], [-0.1, -0.1], [0.1, 0.1]):
        point = np.array(centre, dtype=float)
        cases += [
            (square, point),
            (line, point),
            (line[:2], point),
            (np.array([[0.03, 0.04]] * 3), point),
            (square + np.array([[1e-12, 0.0]] * 7) * np.arange(7)[:, None], point),
        ]
    return cases


def test_the_compiled_support_margin_is_the_numpy_one() -> None:
    """A behavior's states are judged by the compiled support margin, one state by Qhull's hull: the same kind,
    margin (to rounding) and polygon."""
    from modcad.verify.kernels import support_margins_kernel

    names = ("polygon", "line", "point")
    cases = _support_cases()
    width = max(len(points) for points, _ in cases)
    n = len(cases)
    points = np.zeros((n, width, 3))
    touching = np.zeros((n, width), dtype=bool)
    com = np.zeros((n, 3))
    for k, (xy, centre) in enumerate(cases):
        points[k, : len(xy), :2], touching[k, : len(xy)], com[k, :2] = xy, True, centre
    margin, code = np.empty(n), np.zeros(n, dtype=np.int64)
    vertices, count = np.empty((n, width, 2)), np.zeros(n, dtype=np.int64)
    support_margins_kernel(points, touching, com, np.arange(n), margin, code, vertices, count)
    for k, (xy, centre) in enumerate(cases):
        expected_margin, expected_kind, expected_polygon = stability.support_margin(xy, centre)
        assert names[code[k]] == expected_kind, k
        assert margin[k] == pytest.approx(expected_margin, abs=1e-12), k
        polygon = vertices[k, : count[k]]
        if expected_kind == "polygon":  # the same vertices, both counterclockwise
            assert len(polygon) == len(expected_polygon), k
            start = int(np.argmin(np.linalg.norm(expected_polygon - polygon[0], axis=1)))
            np.testing.assert_allclose(np.roll(expected_polygon, -start, axis=0), polygon, atol=1e-12)
        elif expected_kind == "line":  # the same ends, in either order
            assert {tuple(np.round(p, 9)) for p in polygon} == {tuple(np.round(p, 9)) for p in expected_polygon}, k
        else:
            np.testing.assert_allclose(polygon, expected_polygon, atol=1e-12)


@pytest.mark.parametrize("design", design_names())
def test_the_compiled_link_contacts_are_the_numpy_ones(design: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Random states of every design, placed and come to rest: which links touch, where and how firmly, the
    same to rounding whether compiled (a behavior's many states) or not (one state)."""
    from modcad.verify.rest import come_to_rest

    config = _load(design)
    states = config.default_state + np.random.default_rng(5).uniform(-0.5, 0.5, size=(70, len(config.joints)))
    resting = come_to_rest(config, config.kinematics.solve(states))
    compiled = verify_module.link_contact(config, resting.contacts)
    monkeypatch.setattr(verify_module, "COMPILED_STATES", 10**9)
    reference = verify_module.link_contact(config, resting.contacts)
    np.testing.assert_array_equal(compiled[0], reference[0])
    np.testing.assert_allclose(compiled[1], reference[1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(compiled[2], reference[2], rtol=0, atol=1e-12)

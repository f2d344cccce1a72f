"""The documented top-level Python names (the design notes' contract), used as a new user would."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import modcad

ROOT = Path(__file__).parents[1]


def test_load_gives_a_configuration_with_the_documented_facts() -> None:
    walkbot = modcad.load("walkbot")
    assert (walkbot.order, len(walkbot.modules), len(walkbot.joints)) == (3, 18, 72)
    assert "walk" in walkbot.behaviors and walkbot.default_state.shape == (72,)
    poses = walkbot.forward_kinematics(walkbot.default_state)
    assert set(poses) == set(walkbot.modules) and poses["a.palm.m1"].shape == (4, 4)
    batched = walkbot.forward_kinematics(np.tile(walkbot.default_state, (5, 1)))
    np.testing.assert_allclose(batched["a.palm.m1"][3], poses["a.palm.m1"])
    assert modcad.load(ROOT / "examples" / "old_puma.yaml").module_count == 4  # a path works too


def test_execute_samples_a_run_and_lists_its_events() -> None:
    car = modcad.load("car")
    run = modcad.execute(car, "drive")
    assert run.duration == pytest.approx(3.0)
    assert run.sample(np.array([0.0, 1.5, 3.0])).shape == (3, len(car.joints))
    assert {e.reason for e in run.events} == {"timeout"}  # every spin runs its 3 s
    assert modcad.execute(car, car.behavior("drive")).duration == run.duration  # a node works too


@pytest.mark.slow
def test_verify_gives_a_report_with_json() -> None:
    centaur = modcad.load("centaur")
    report = modcad.verify(centaur, "pick_and_carry", dt=0.02)
    assert report.valid and report.findings == ()
    data = json.loads(json.dumps(report.to_json()))
    assert {"design", "modules", "order", "behavior", "valid", "findings"} <= set(data)
    assert data["summary"]["max_payload_kg"] == pytest.approx(0.05)
    assert not modcad.verify(modcad.load(ROOT / "examples" / "walkbot_legs_up.yaml")).valid


def test_simulate_takes_a_scene_file_and_reports_distance_and_speed() -> None:
    module = modcad.load("module")
    result = modcad.simulate(module, "forward", duration=1.5, scene=ROOT / "examples" / "scenes" / "box_beside.yaml")
    # One second of both wheels at 138°/s on 45 mm wheels: about 0.108 m forward (it slips a little).
    assert result.events == () and 0.08 < result.travelled_m < 0.115
    assert result.real_time_factor > 0
    data = json.loads(json.dumps(result.to_json()))
    assert data["props"]["box"]["start_m"] == [0.1, 0.0, 0.55]

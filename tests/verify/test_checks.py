"""Conflicts, limits, loops, the ground, the report's JSON, and the CLI's bad input."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

import modcad.loading as loading
from modcad import Configuration, compose
from modcad.errors import ModcadError
from modcad.verify import verify
from tests.behavior.helpers import with_behaviors

EXAMPLES = Path(__file__).parents[2] / "examples"


def test_static_and_dynamic_conflicts() -> None:
    car = loading.load(EXAMPLES / "conflicting_car.yaml")
    report = verify(car, "confused")
    static = [f for f in report.by_check("conflict") if f.severity == "warning"]
    dynamic = [f for f in report.by_check("conflict") if f.severity == "error"]
    assert static[0].data["branches"] == ["confused/c.drive", "confused/c.turn_left"]
    assert "c.column.m1.left" in static[0].joints
    wheel = next(f for f in dynamic if f.joints == ("c.column.m1.left",))
    assert wheel.t_start == 0.0 and "both command c.column.m1.left" in wheel.message
    assert not report.valid


def test_limits(module: Configuration) -> None:
    config = with_behaviors(module, far="set(module.tilt, 120deg)", fast="set(module.tilt, 30deg, speed=500deg/s)")
    (far,) = verify(config, "far").by_check("limits")
    assert far.severity == "error" and "120.0°, outside its range [-90°, 90°]" in far.message
    (fast,) = verify(config, "fast").by_check("limits")
    assert fast.severity == "warning" and "above its maximum 138°/s" in fast.message
    bent = compose({"a": module, "b": module}, [("a.front", "b.back", 0)], state={"a.tilt": math.radians(100)})
    (state,) = verify(bent).by_check("limits")
    assert state.joints == ("a.tilt",)


def test_loop_disagreement(ring: Configuration) -> None:
    (finding,) = verify(ring, state=ring.state({"m1.tilt": math.pi / 6})).by_check("loop")
    assert finding.data["position_error_m"] == pytest.approx(2 * 0.05 * math.sin(math.pi / 12))
    assert finding.data["angle_error_deg"] == pytest.approx(30, abs=1e-4)
    assert verify(ring).by_check("loop") == ()
    config = with_behaviors(ring, bend="set(m1.tilt, 30deg, speed=30deg/s)")
    (moving,) = verify(config, "bend").by_check("loop")
    # The faces part by more than 1 mm once the tilt passes 2·asin(0.01)·… ≈ 1.15°, at 30°/s: ≈ 0.04 s.
    assert 0.03 <= moving.t_start <= 0.05 and moving.t_end == pytest.approx(1.0, abs=0.011)


def test_a_part_driven_into_the_ground(module: Configuration) -> None:
    chain = compose(
        {"m1": module, "m2": module, "m3": module},
        [("m1.front", "m2.back", 0), ("m2.front", "m3.back", 0)],
        root="m1",
        behaviors={"dig": "set(m1.tilt, -30deg)"},
    )
    report = verify(chain, "dig")
    modules = {f.modules[0] for f in report.by_check("ground")}
    assert {"m2", "m3"} <= modules
    deepest = max(report.by_check("ground"), key=lambda f: f.data["depth_m"])
    # m3's centre drops 0.2·sin 30° = 0.1 m below the held height; it goes at least 0.1 − 0.045 below.
    assert deepest.modules == ("m3",) and deepest.data["depth_m"] > 0.1 - 0.045


def test_report_json_matches_the_contract(pair: Configuration) -> None:
    data = verify(pair, state=pair.state({"a.tilt": math.radians(100)})).to_json()
    assert set(data) >= {"design", "modules", "order", "behavior", "valid", "findings"}
    assert data["valid"] is False
    assert set(data["findings"][0]) >= {"check", "severity", "t_start", "t_end", "modules", "joints", "message"}


def test_bad_dt(pair: Configuration) -> None:
    with pytest.raises(ModcadError, match="dt must be a positive number"):
        verify(pair, "x", dt=0)


def modcad(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "modcad", *args], capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_cli_exit_codes() -> None:
    ok = modcad("verify", "car", "--json")
    assert ok.returncode == 0 and json.loads(ok.stdout)["valid"] is True
    bad = modcad("verify", str(EXAMPLES / "walkbot_legs_up.yaml"))
    assert bad.returncode == 1 and "unstable" in bad.stdout
    both = modcad("verify", "car", "--all-behaviors", "--json")
    reports = json.loads(both.stdout)
    assert both.returncode == 0 and [r["behavior"] for r in reports] == [
        None,
        "drive",
        "turn_left",
        "turn_right",
        "square",
    ]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("verify", "nothing"), "unknown design 'nothing'"),
        pytest.param(("verify", "car", "--behavior", "fly"), "'car' has no behavior 'fly'", marks=pytest.mark.slow),
        pytest.param(
            ("verify", "car", "--behavior", "drive", "--dt", "0"), "--dt must be a time step in seconds", marks=pytest.mark.slow
        ),
        pytest.param(("verify", "car", "--dt", "fast"), "Invalid value for '--dt'", marks=pytest.mark.slow),
        pytest.param(
            ("verify", "car", "--behavior", "drive", "--all-behaviors"),
            "give --behavior NAME or --all-behaviors",
            marks=pytest.mark.slow,
        ),
        pytest.param(("verify", "car", "--t-max", "-1"), "--t-max must be a time in seconds", marks=pytest.mark.slow),
    ],
)
def test_cli_bad_input(args: tuple[str, ...], message: str) -> None:
    result = modcad(*args)
    assert result.returncode == 2, result.stdout
    assert message in " ".join(result.stderr.split()) and "Traceback" not in result.stderr


@pytest.mark.slow
def test_the_papers_demonstrations() -> None:
    legs_up = verify(loading.load(EXAMPLES / "walkbot_legs_up.yaml"))
    (unstable,) = legs_up.by_check("stability")
    # It stands on its two right feet (0.08 m wide plates, at x = 0); its centre of mass is over the
    # middle of its body (x = −0.05, less what the right legs pull it over): outside by about 1 cm.
    assert unstable.severity == "error" and legs_up.summary["stability_margin_m"] < -0.005
    gait = verify(loading.load(EXAMPLES / "walkbot_colliding_gait.yaml"), "bad_walk")
    collisions = gait.by_check("collision")
    assert any(f.modules == ("w.b.f1.m3", "w.b.f2.m3") and f.t_start > 0.5 for f in collisions)


def test_legs_joined_half_a_turn_round_leave_the_hips_apart() -> None:
    """The flipped walkbot: b's fingers joined at 180° turn each of its legs back to front about its own
    (vertical) axis. A leg's hip module then has its right face where its left face was, pointing away from
    the a leg beside it: the hip connection's faces are two half pitches apart (100 mm) and face the same
    way (180°). It still stands on its four feet, as the walkbot does (margin 90 mm)."""
    flipped = verify(loading.load(EXAMPLES / "walkbot_flipped_legs.yaml"))
    loops = flipped.by_check("loop")
    assert not flipped.valid
    assert {f.modules for f in loops} == {("a.f1.m1", "b.f2.m1"), ("a.f2.m1", "b.f1.m1")}
    assert all(f.severity == "error" and "100.0 mm and 180.0° apart" in f.message for f in loops)
    assert [f.check for f in flipped.findings if f.severity == "error"] == ["loop", "loop"]
    assert flipped.summary["stability_margin_m"] == pytest.approx(0.09, abs=1e-6)


def test_a_loop_finding_reports_its_worst_sample_by_either_tolerance() -> None:
    """Faces whose centres meet but turn apart: the finding gives the largest angle of the run, not the angle
    at the sample whose (tiny) distance happens to be largest."""
    import numpy as np

    from modcad.configuration.connection import Connection
    from modcad.configuration.kinematics import LoopClosure
    from modcad.verify.checks import loop_findings

    closure = LoopClosure(
        Connection("a.front", "b.back", 0),
        position_error=np.array([0.0, 3e-17, 1e-17, 2e-17, 0.0]),  # the largest distance at 5°
        angle_error=np.radians([0.0, 5.0, 18.4, 2.0, 0.0]),
    )
    (finding,) = loop_findings((closure,), np.arange(5) * 0.1)
    assert finding.t_start == pytest.approx(0.1) and finding.t_end == pytest.approx(0.3)
    assert finding.data["angle_error_deg"] == pytest.approx(18.4)
    assert "18.4°" in finding.message and math.isclose(finding.data["position_error_m"], 1e-17)

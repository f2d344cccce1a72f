"""The MuJoCo runner: connectors that hold and break, a car that drives and turns, a walkbot that falls."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import pytest

import modcad.loading as loading
from modcad import Configuration
from modcad.sim import Simulation, simulate

EXAMPLES = Path(__file__).parents[2] / "examples"


@pytest.mark.parametrize(("pull", "breaks"), [(60.0, False), (120.0, True)])
def test_a_connector_pulled_by_hand_holds_below_its_limit_and_breaks_above(
    pair: Configuration, pull: float, breaks: bool
) -> None:
    """Pull the two modules of a pair apart along their joined faces; the EP-face holds 89 N."""
    simulation = Simulation(pair)
    a = mujoco.mj_name2id(simulation.model, mujoco.mjtObj.mjOBJ_BODY, "a")
    b = mujoco.mj_name2id(simulation.model, mujoco.mjtObj.mjOBJ_BODY, "b")

    def apply(s: Simulation) -> None:
        s.data.xfrc_applied[a, :3] = (0.0, -pull, 0.0)
        s.data.xfrc_applied[b, :3] = (0.0, pull, 0.0)

    result = simulation.run(duration=0.3, on_step=apply)
    disconnections = [e for e in result.events if e.kind == "disconnection"]
    if breaks:
        (event,) = disconnections
        assert event.data["kind"] == "pull" and event.data["load"] > 89.0 and event.data["limit"] == 89.0
        assert not simulation.data.eq_active[0]  # the weld is off: the parts separate
    else:
        assert disconnections == []
        assert simulation.weld_loads()[0, 0] == pytest.approx(pull, rel=0.05)


def test_the_car_drives_forward() -> None:
    """Wheels at full speed for 3 s allow about 0.33 m."""
    result = simulate(loading.load("car"), "drive")
    assert result.travelled >= 0.2
    assert [e for e in result.events if e.kind in ("disconnection", "fall")] == []


def test_the_car_turns() -> None:
    result = simulate(loading.load("car"), "turn_left")
    assert math.degrees(result.heading_change) > 10
    assert [e for e in result.events if e.kind in ("disconnection", "fall")] == []


def test_the_lifted_cantilever_disconnects_or_cannot_lift() -> None:
    result = simulate(loading.load(EXAMPLES / "cantilever.yaml"), "lift")
    assert {e.kind for e in result.events} & {"disconnection", "tracking"}
    assert not result.report.valid


def test_the_legs_up_walkbot_falls() -> None:
    result = simulate(loading.load(EXAMPLES / "walkbot_legs_up.yaml"), duration=2.0)
    assert any(e.kind == "fall" for e in result.events)
    assert not result.report.valid


@pytest.mark.slow
def test_cli_simulate() -> None:
    import json
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, "-m", "modcad", "simulate", "car", "--behavior", "drive", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["valid"] is True and data["travelled_m"] >= 0.2 and data["real_time_factor"] > 0
    assert {"design", "modules", "order", "behavior", "findings", "events"} <= set(data)
    bad = subprocess.run(
        [sys.executable, "-m", "modcad", "simulate", "car", "--duration", "-1"], capture_output=True, text=True, timeout=300
    )
    assert bad.returncode == 2 and "--duration must be" in bad.stderr and "Traceback" not in bad.stderr
    assert "warning" not in result.stderr  # the car's connections all close


@pytest.mark.slow
def test_cli_simulate_warns_of_connections_that_cannot_be_made() -> None:
    """The flipped walkbot's two hip connections are 100 mm and 180° apart in its state: simulate says so
    before it runs (MuJoCo welds them together anyway), with the same numbers as verify, and still runs."""
    import json
    import subprocess
    import sys

    run = subprocess.run(
        [sys.executable, "-m", "modcad", "simulate", str(EXAMPLES / "walkbot_flipped_legs.yaml"), "--duration", "0.1", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    warnings = [line for line in run.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 2 and all("cannot be made" in w and "100.0 mm and 180.0° apart" in w for w in warnings)
    assert {w.split(" cannot")[0] for w in warnings} == {
        "warning: connection a.f1.m1.left : b.f2.m1.right (0 deg)",
        "warning: connection a.f2.m1.left : b.f1.m1.right (0 deg)",
    }
    assert run.returncode == 1 and json.loads(run.stdout)["valid"] is False


@pytest.mark.slow
def test_a_video_is_filmed(tmp_path: Path) -> None:
    from PIL import Image

    out = tmp_path / "car.gif"
    simulate(loading.load("car"), "drive", duration=0.5, video=out)
    with Image.open(out) as image:
        assert image.n_frames == 16 and image.size == (640, 480)  # 30 frames a second, from 0 s to 0.5 s


def test_a_bad_video_name_is_refused_before_any_work() -> None:
    from modcad.errors import ModcadError
    from modcad.sim.video import check_video_path

    with pytest.raises(ModcadError, match="choose a file ending in .mp4 or .gif"):
        check_video_path(Path("car.avi"))

"""The explore, repair and library-metrics commands: output, exit codes, one message for bad input."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).parents[2] / "examples"


def _modcad(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "modcad", *args], capture_output=True, text=True, check=False)


@pytest.mark.slow
def test_library_metrics_where() -> None:
    run = _modcad("library", "--metrics", "--no-simulate", "--where", "height_m < 0.1", "--where", "modules >= 3", "--json")
    assert run.returncode == 0, run.stderr
    rows = {row["name"]: row for row in json.loads(run.stdout)}
    assert set(rows) == {"chain3", "car", "ep_car", "ckbot_snake"}  # under 10 cm tall and of three modules or more
    assert rows["ckbot_snake"]["height_m"] == pytest.approx(0.06)
    bad = _modcad("library", "--where", "speed_cm_s >> 2")
    assert bad.returncode == 2 and "column 13" in bad.stderr and "Traceback" not in bad.stderr
    unknown = _modcad("library", "--where", "sped_cm_s > 2")
    assert unknown.returncode == 2 and "speed_cm_s" in unknown.stderr


@pytest.mark.slow
def test_explore_in_process_and_bad_input(tmp_path: Path) -> None:
    run = _modcad("explore", "walkbot", "--offset", "b.palm.m1.left", "--joint", "a.f1.m1.tilt=0deg:10deg:10deg", "--json")
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert result["checked"] == 8 and result["best"]["valid"]
    assert set(result["variants"][0]) == {"changes", "valid", "margin_m", "worst_load", "error"}
    for args, message in (
        (("explore", "walkbot"), "nothing to vary"),
        (("explore", "walkbot", "--offset", "b.palm.m2.left"), "face 'b.palm.m2.left' is not joined to anything"),
        (("explore", "walkbot", "--offset", "b.palm.m1.left", "--workers", "2", "--scheduler", "tcp://127.0.0.1:9"), "not both"),
        (("explore", "walkbot", "--offset", "b.palm.m1.left", "--plot", str(tmp_path / "x.svg")), "ending in .png"),
        (("explore", "walkbot", "--offset", "b.palm.m1.left", "--behavior", "fly"), "fly"),
    ):
        bad = _modcad(*args)
        assert bad.returncode == 2 and message in bad.stderr and "Traceback" not in bad.stderr, (args, bad.stderr)


@pytest.mark.slow
def test_explore_on_local_workers() -> None:
    run = _modcad("explore", "walkbot", "--offset", "b.palm.m1.left", "--offset", "b.palm.m3.left", "--workers", "2", "--json")
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["checked"] == 16


@pytest.mark.slow
def test_ctrl_c_stops_an_exploration_with_what_was_checked() -> None:
    """3,904 variants (a hip's tilt at 61 angles, three fingers' offsets): interrupted after 10 s, the command
    says how many it checked, and its JSON has exactly those, with no traceback."""
    args = ["explore", "walkbot", "--joint", "a.f1.m1.tilt=-30deg:30deg:1deg", "--json"]
    for face in ("b.palm.m1.left", "b.palm.m3.left", "a.palm.m1.left"):
        args += ["--offset", face]
    process = subprocess.Popen(
        [sys.executable, "-m", "modcad", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # Ctrl-C as a terminal delivers it, however the tests were started: a shell's background job
        # (``make test-slow &``) passes SIGINT on ignored, and Python then never turns it into KeyboardInterrupt.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    time.sleep(10)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    stopped = re.search(r"stopped: (\d+) of 3904 variants checked", err)
    assert stopped is not None and "Traceback" not in err, err
    checked = int(stopped.group(1))
    assert 0 < checked < 3904 and process.returncode in (0, 1)
    result = json.loads(out)
    assert result["checked"] == checked == len(result["variants"])

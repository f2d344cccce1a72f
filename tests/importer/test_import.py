"""Importing the SMORES lab's original design files: positions reproduced, gaits preserved, errors clear."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from modcad.behavior.nodes import Action, Parallel, Series
from modcad.behavior.schedule import execute
from modcad.importer import import_file
from modcad.importer.formats import LegacyFormatError

DATA = Path(__file__).parents[3] / "shared" / "modasl"
if not DATA.is_dir():  # the data set lies beside the project, as shared/ does for CI and sessions
    DATA = Path(__file__).resolve().parents[2].parent / "shared" / "modasl"
pytestmark = pytest.mark.skipif(
    not DATA.is_dir(), reason="the original tool's data set (shared/modasl) is not beside the project"
)

CONFS = sorted(DATA.glob("*/*.conf"))
GAITS = sorted(DATA.glob("*/*.gait"))
CONTROLS = sorted(DATA.glob("*/*.control"))
MISSING = {"car": "drive1.conf", "walkbot": "vleg.conf"}  # the .struct files there name parts not in the set


@pytest.mark.parametrize("path", CONFS, ids=lambda p: p.name)
def test_every_conf_reproduces_its_recorded_positions(path: Path) -> None:
    result = import_file(path)
    assert result.deviation < 1e-3 and result.disagreeing == ()
    assert result.config.modules[0].startswith(("Module_", "Gripper_"))  # original names kept


def test_positions_come_from_connections_not_from_the_record(tmp_path: Path) -> None:
    """Move one recorded position by 5 cm: the importer still builds the same design and names it."""
    text = (DATA / "puma" / "pumaArm.conf").read_text().replace("<position>0.1", "<position>0.15", 1)
    path = tmp_path / "pumaArm.conf"
    path.write_text(text)
    result = import_file(path)
    assert result.deviation > 0.02 and len(result.disagreeing) >= 1
    assert "more than 1 mm from their recorded positions" in result.warnings[0]


@pytest.mark.parametrize("path", GAITS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_gait_imports_into_a_behavior_that_runs(path: Path) -> None:
    result = import_file(path)
    run = execute(result.config, result.config.behavior(result.behavior))
    assert run.duration > 0 and len(run.records) > 0


@pytest.mark.parametrize("path", CONTROLS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_control_imports_or_names_the_missing_file(path: Path) -> None:
    if path.parent.name in MISSING:
        with pytest.raises(LegacyFormatError, match=rf"configuration file '{MISSING[path.parent.name]}' is missing"):
            import_file(path)
        return
    result = import_file(path)
    assert result.config.order == 2 and result.config.part_names[0].startswith("Component_")
    run = execute(result.config, result.config.behavior(result.behavior))
    assert run.duration > 0


def test_a_gait_by_hand() -> None:
    """waggle.gait: three commands in {Section_0} (no trigger: at once), then three in {Section_1}
    triggered by Section_0, each command p0 p0 p0 p<tilt>: series(parallel(12 sets), parallel(12 sets))."""
    result = import_file(DATA / "smallSnake" / "waggle.gait")
    body = result.config.behavior("waggle").body
    assert isinstance(body, Series) and len(body.items) == 2
    first, second = body.items
    assert isinstance(first, Parallel) and len(first.items) == 12
    tilts = {a.joint: a.target for a in first.items if isinstance(a, Action) and a.joint.endswith(".tilt")}
    assert tilts == pytest.approx({"Module_0.tilt": 1.3962634016, "Module_1.tilt": -1.3962634016, "Module_2.tilt": -1.3962634016})
    assert all(a.target == 0.0 for a in second.items)  # type: ignore[attr-defined]


def test_ignored_joints_are_left_out() -> None:
    """drive3.gait: 'Module_6 i p3 p3 i': only the wheels are commanded."""
    result = import_file(DATA / "car" / "drive3.gait")
    joints = result.config.behavior("drive3").joints
    assert joints == {f"Module_{m}.{w}" for m in (0, 2, 3, 4, 5, 6) for w in ("left", "right")}


def test_a_join_waits_for_every_branch() -> None:
    """snake.gait: groups 1-0 … 6-0 start at once; group 0-0's commands each wait for one of them."""
    result = import_file(DATA / "snake" / "snake.gait")
    body = result.config.behavior("snake").body
    assert isinstance(body, Series)
    first = body.items[0]
    assert isinstance(first, Parallel) and len(first.items) == 6  # the six START groups


def _copy(tmp_path: Path, folder: str, *names: str) -> Path:
    for name in names:
        shutil.copy(DATA / folder / name, tmp_path / name)
    return tmp_path


@pytest.mark.parametrize(
    ("name", "text", "message"),
    [
        ("bad.conf", "<configuration><modules><module><name>M", "bad.conf:1:"),
        ("bad.conf", "<configuration><modules></modules></configuration>", "no <module> elements"),
        (
            "bad.conf",
            "<configuration><modules><module><name>A</name><position>0 0 0</position><joints>0 0 0 0</joints>"
            "</module></modules></configuration>",
            "module A <position>: expected 6 or 7 numbers, got 3",
        ),
        (
            "bad.conf",
            "<configuration><modules><module><name>A</name><position>0 0 0 0 0 0</position><joints>0 0 0 0</joints>"
            "</module><module><name>B</name><position>0 0 0 0 0 0</position><joints>0 0 0 0</joints></module></modules>"
            "<connections><connection><module1>A</module1><module2>B</module2><node1>7</node1><node2>3</node2>"
            "<distance>0</distance><angle>0</angle></connection></connections></configuration>",
            "connection 1: <node1> is '7'; nodes are 0 (front), 1 (left), 2 (right), 3 (back)",
        ),
        (
            "bad.conf",
            "<configuration><modules><module><name>A</name><position>0 0 0 0 0 0</position><joints>0 0 0 0</joints>"
            "</module></modules><connections><connection><module1>A</module1><module2>Z</module2><node1>0</node1>"
            "<node2>3</node2><distance>0</distance><angle>0</angle></connection></connections></configuration>",
            "connection 1: unknown module 'Z'; modules are A",
        ),
        (
            "bad.struct",
            "<Structure><Components><Component><component_id>C0</component_id>"
            "<file_path>/home/x/nowhere/nothing.conf</file_path></Component></Components></Structure>",
            "component C0: configuration file 'nothing.conf' is missing",
        ),
    ],
)
def test_bad_files(tmp_path: Path, name: str, text: str, message: str) -> None:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(LegacyFormatError) as info:
        import_file(path)
    assert str(path) in str(info.value) and message in str(info.value), str(info.value)


def test_bad_gaits(tmp_path: Path) -> None:
    _copy(tmp_path, "smallSnake", "smallSnake.conf")
    cases = {
        "Module_0 p0 p0 p0 {A} ;\n": "bad.gait:1: expected 'Module_X",
        "Module_0 p0 q0 p0 p0 {A} ;\n": "bad.gait:1: bad command 'q0'",
        "Module_9 p0 p0 p0 p0 {A} ;\n": "bad.gait:1: module 'Module_9' is not in the design",
        "Module_0 p0 p0 p0 p0 {A} (B) ;\nModule_1 p0 p0 p0 p0 {B} (A) ;\n": "triggers go round in a circle",
    }
    for text, message in cases.items():
        (tmp_path / "bad.gait").write_text(text)
        with pytest.raises(LegacyFormatError, match=message.replace("(", r"\(")):
            import_file(tmp_path / "bad.gait")


def test_a_gait_needs_one_design_beside_it(tmp_path: Path) -> None:
    (tmp_path / "lonely.gait").write_text("Module_0 p0 p0 p0 p0 {A} ;\n")
    with pytest.raises(LegacyFormatError, match="needs exactly one .conf file beside it to apply to; found none"):
        import_file(tmp_path / "lonely.gait")


def modcad(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "modcad", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.slow
def test_cli_import_writes_an_ordinary_design_file(tmp_path: Path) -> None:
    result = modcad("import", str(DATA / "snake" / "snake.control"), "-o", "snake.yaml", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["smallSnake.yaml", "snake.yaml"]
    assert "largest deviation from the recorded positions 0.000 mm" in result.stderr
    shown = modcad("show", "snake.yaml", "--json", cwd=tmp_path)
    assert shown.returncode == 0 and '"snake"' in shown.stdout
    direct = modcad("verify", str(DATA / "puma" / "pumaArm.conf"), "--json", cwd=tmp_path)
    assert direct.returncode in (0, 1) and '"design": "pumaArm"' in direct.stdout


@pytest.mark.slow
def test_cli_import_failure_writes_nothing(tmp_path: Path) -> None:
    result = modcad("import", str(DATA / "walkbot" / "walkbot.struct"), "-o", "walkbot.yaml", cwd=tmp_path)
    assert result.returncode == 2 and "vleg.conf' is missing" in " ".join(result.stderr.split())
    assert "Traceback" not in result.stderr and list(tmp_path.iterdir()) == []
    unknown = modcad("import", "design.step", cwd=tmp_path)
    assert unknown.returncode == 2 and "no such file" in unknown.stderr


def test_imported_positions_match_to_a_rigid_transform() -> None:
    from modcad.importer.formats import read_conf
    from modcad.importer.legacy import position_deviation

    conf = read_conf(DATA / "walkbot" / "walkbot.conf")
    result = import_file(DATA / "walkbot" / "walkbot.conf")
    _, _, distances = position_deviation(result.config, conf)
    assert np.all(distances < 1e-9)


def test_a_gait_that_is_not_text(tmp_path: Path) -> None:
    _copy(tmp_path, "smallSnake", "smallSnake.conf")
    (tmp_path / "binary.gait").write_bytes(b"\xff\xfe\x00bad")
    with pytest.raises(LegacyFormatError, match="binary.gait: not a gait table"):
        import_file(tmp_path / "binary.gait")

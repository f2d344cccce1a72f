"""A ``.conf`` whose modules form groups that no connection joins: one design per group, placed as recorded."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from modcad.importer import Imported, import_file
from modcad.importer.formats import LegacyFormatError, read_conf
from modcad.importer.legacy import split_groups
from modcad.loading import load
from tests.importer.test_import import CONFS, DATA, modcad

pytestmark = pytest.mark.skipif(
    not DATA.is_dir(), reason="the original tool's data set (shared/modasl) is not beside the project"
)


def _without_connection(folder: Path, source: Path, module1: str, module2: str) -> Path:
    """A copy of a lab file, written into ``folder`` (under tmp_path), without the connection between two modules."""
    tree = ET.parse(source)
    holder = tree.getroot().find("connections")
    assert holder is not None
    (cut,) = [c for c in holder.findall("connection") if {c.findtext("module1"), c.findtext("module2")} == {module1, module2}]
    holder.remove(cut)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / source.name
    tree.write(path)
    return path


def _edited(folder: Path, source: Path, old: str, new: str) -> Path:
    text = source.read_text()
    assert text.count(old) == 1, old
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / source.name
    path.write_text(text.replace(old, new))
    return path


def placed_distances(result: Imported, path: Path) -> dict[str, float]:
    """Module -> distance (m) from where the tool recorded it to where its group's placement puts it."""
    recorded = {m.name: np.array(m.position[:3]) for m in read_conf(path).modules}
    return {
        module: float(np.linalg.norm(pose[:3, 3] - recorded[module]))
        for group in result.groups
        for module, pose in group.world_poses().items()
    }


CAR_FRONT = ["Module_0", "Module_1", "Module_3", "Module_4"]
WALKBOT_BODY = [f"Module_{k}" for k in (0, 1, 2, 3, 4, *range(8, 17))]
SPLITS = [
    # the car cut between its middle and rear modules: a group of 4 and a group of 3
    pytest.param(
        DATA / "car" / "car.conf", ("Module_2", "Module_1"), [CAR_FRONT, ["Module_2", "Module_5", "Module_6"]], id="car"
    ),
    # a walkbot leg cut off its body: the leg's root (Module_5) is tilted by 90°, so the tool recorded it turned
    pytest.param(
        DATA / "walkbot" / "walkbot.conf",
        ("Module_1", "Module_5"),
        [WALKBOT_BODY, ["Module_5", "Module_6", "Module_7"]],
        id="walkbot",
    ),
]


@pytest.mark.parametrize(("source", "cut", "expected"), SPLITS)
def test_a_conf_in_two_groups_imports_one_design_per_group(
    tmp_path: Path, source: Path, cut: tuple[str, str], expected: list[list[str]]
) -> None:
    path = _without_connection(tmp_path, source, *cut)
    result = import_file(path)
    assert [list(g.config.modules) for g in result.groups] == expected
    assert sum(g.config.module_count for g in result.groups) == len(read_conf(source).modules)
    first, second = result.groups
    assert result.config is first.config and first.config.name == source.stem
    assert second.config.name == f"{source.stem}_{expected[1][0]}" and second.config.root == expected[1][0]
    assert result.parts == {f"{second.config.name}.yaml": second.config}  # written beside the design
    # each group from its connections alone, as before, and every module where the tool put it
    assert result.deviation < 1e-9 and result.disagreeing == ()
    assert max(placed_distances(result, path).values()) < 1e-9
    assert "2 groups of modules that no connection joins" in result.warnings[0]
    assert f"{expected[1][0]} recorded at" in second.config.description


@pytest.mark.parametrize("path", CONFS, ids=lambda p: p.name)
def test_every_conf_is_placed_where_the_tool_recorded_it(path: Path) -> None:
    """The placement uses the root's recorded orientation: every other module's position checks it."""
    result = import_file(path)
    assert len(result.groups) == 1 and result.groups[0].config is result.config
    assert max(placed_distances(result, path).values()) < 1e-9


def test_moving_a_group_moves_only_its_placement(tmp_path: Path) -> None:
    """The rear group of the cut car recorded 1 m further on: same designs, the rear placed 1 m on."""
    cut = _without_connection(tmp_path / "cut", DATA / "car" / "car.conf", "Module_2", "Module_1")
    before = import_file(cut)
    tree = ET.parse(cut)
    for module in tree.getroot().iter("module"):
        if module.findtext("name") in ("Module_2", "Module_5", "Module_6"):
            holder = module.find("position")
            assert holder is not None and holder.text is not None
            x, y, *rest = holder.text.split()
            holder.text = " ".join([x, str(float(y) + 1.0), *rest])
    (tmp_path / "moved").mkdir()
    moved = tmp_path / "moved" / "car.conf"
    tree.write(moved)
    after = import_file(moved)
    assert after.deviation < 1e-9 and max(placed_distances(after, moved).values()) < 1e-9
    shift = after.groups[1].placement[:3, 3] - before.groups[1].placement[:3, 3]
    assert np.allclose(shift, [0.0, 1.0, 0.0]) and np.allclose(after.groups[0].placement, before.groups[0].placement)


def test_split_groups_keeps_file_order(tmp_path: Path) -> None:
    path = _without_connection(tmp_path, DATA / "car" / "car.conf", "Module_2", "Module_1")
    groups = split_groups(read_conf(path))
    assert [[c.module1 for c in g.connections] for g in groups] == [
        ["Module_1", "Module_0", "Module_0"],
        ["Module_2", "Module_2"],
    ]


def test_cli_writes_one_design_file_per_group(tmp_path: Path) -> None:
    path = _without_connection(tmp_path / "cut", DATA / "car" / "car.conf", "Module_2", "Module_1")
    out = tmp_path / "out"
    out.mkdir()
    result = modcad("import", str(path), "-o", "car.yaml", cwd=out)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["car.yaml", "car_Module_2.yaml"]
    assert "4 modules, order 1; largest deviation from the recorded positions 0.000 mm" in result.stderr
    assert "2 groups of modules that no connection joins" in result.stderr
    assert load(out / "car_Module_2.yaml").modules == ("Module_2", "Module_5", "Module_6")
    assert load(out / "car.yaml").modules == tuple(CAR_FRONT)


def _missing_position(folder: Path) -> Path:
    path = _without_connection(folder, DATA / "car" / "car.conf", "Module_0", "Module_3")  # a wheel on its own
    tree = ET.parse(path)
    (wheel,) = [m for m in tree.getroot().iter("module") if m.findtext("name") == "Module_3"]
    holder = wheel.find("position")
    assert holder is not None
    wheel.remove(holder)
    tree.write(path)
    return path


def test_bad_placements(tmp_path: Path) -> None:
    cut = _without_connection(tmp_path / "cut", DATA / "car" / "car.conf", "Module_2", "Module_1")
    cases = {
        _missing_position(tmp_path / "missing"): "car.conf: module Module_3: missing <position>",
        _edited(
            tmp_path / "quaternion", cut, "<position>0.0 0.2 0.05 1.0 0.0 0.0 0.0", "<position>0.0 0.2 0.05 2.0 0.0 0.0 0.0"
        ): "car.conf: module Module_2 <position>: the orientation 2 0 0 0 (qw qx qy qz) is not a unit quaternion (length 2), "
        "so the group of Module_2 cannot be placed where the tool recorded it",
        _edited(
            tmp_path / "nan", cut, "<position>0.0 0.2 0.05 1.0 0.0 0.0 0.0", "<position>0.0 nan 0.05 1.0 0.0 0.0 0.0"
        ): "car.conf: module Module_2 <position>: expected finite numbers, got '0.0 nan 0.05 1.0 0.0 0.0 0.0'",
    }
    for path, message in cases.items():
        with pytest.raises(LegacyFormatError) as info:
            import_file(path)
        assert str(path) in str(info.value) and message in str(info.value), str(info.value)


@pytest.mark.slow
def test_cli_bad_placement_exits_2_without_traceback(tmp_path: Path) -> None:
    path = _missing_position(tmp_path / "in")
    (tmp_path / "out").mkdir()
    result = modcad("import", str(path), "-o", "car.yaml", cwd=tmp_path / "out")
    assert result.returncode == 2 and "module Module_3: missing <position>" in " ".join(result.stderr.split())
    assert "Traceback" not in result.stderr and list((tmp_path / "out").iterdir()) == []


def test_a_gait_on_another_group_is_refused(tmp_path: Path) -> None:
    _without_connection(tmp_path, DATA / "car" / "car.conf", "Module_2", "Module_1")
    (tmp_path / "drive.gait").write_text("Module_0 p0 p1 p1 p0 {A} ;\nModule_5 p0 p1 p1 p0 {A} ;\n")
    with pytest.raises(LegacyFormatError) as info:
        import_file(tmp_path / "drive.gait")
    assert str(info.value) == (
        f"{tmp_path / 'drive.gait'}:2: module 'Module_5' is in car_Module_2, a group of modules that no connection joins "
        "to the design this gait applies to; a gait runs on one connected design, whose modules are "
        "Module_0, Module_1, Module_3, Module_4"
    )
    (tmp_path / "drive.gait").write_text("Module_0 p0 p1 p1 p0 {A} ;\n")
    result = import_file(tmp_path / "drive.gait")
    assert result.behavior == "drive" and len(result.groups) == 2 and result.groups[0].config is result.config


def test_a_struct_component_must_be_one_group(tmp_path: Path) -> None:
    """A .struct composes designs; a component in two groups is refused, naming the file and the loose modules."""
    path = _without_connection(tmp_path, DATA / "car" / "car.conf", "Module_2", "Module_1")
    (tmp_path / "car.struct").write_text(
        "<Structure><Components><Component><component_id>C0</component_id>"
        f"<file_path>/home/x/car/{path.name}</file_path></Component></Components></Structure>"
    )
    with pytest.raises(LegacyFormatError) as info:
        import_file(tmp_path / "car.struct")
    assert str(info.value).startswith(f"{path}: parts Module_2, Module_5, Module_6 of 'car' are not connected to part 'Module_0'")

"""Input that asks for too much, and a cache that must notice edited parts: each refused or handled
with one message, exit code 2 from the command line, and no traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import modcad
import modcad.loading as loading
from modcad.errors import BehaviorError, DesignFileError, ModcadError

ONE_MODULE = "modcad: 1\nname: {name}\nparts:\n  m1: module\n"


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "modcad", *args], capture_output=True, text=True, timeout=300)


def _refused(result: subprocess.CompletedProcess[str], words: str) -> None:
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr and result.stderr.strip().count("\n") == 0, result.stderr
    assert words in result.stderr


def test_an_edited_part_file_is_read_again_by_the_design_that_uses_it(tmp_path: Path) -> None:
    """The design's own file is unchanged; its part (two levels down) grows from 2 to 3 modules."""
    (tmp_path / "pair.yaml").write_text(
        "modcad: 1\nname: pair\nparts:\n  a: module\n  b: module\nconnections:\n- [a.front, b.back, 0]\n"
    )
    (tmp_path / "mid.yaml").write_text("modcad: 1\nname: mid\nparts:\n  p: pair.yaml\n")
    (tmp_path / "top.yaml").write_text(
        "modcad: 1\nname: top\nparts:\n  q: mid.yaml\n  m: module\nconnections:\n- [q.p.b.front, m.back, 0]\n"
    )
    first = loading.load(tmp_path / "top.yaml")
    assert first.module_count == 3 and loading.load(tmp_path / "top.yaml") is first  # cached while nothing changed
    (tmp_path / "pair.yaml").write_text(
        "modcad: 1\nname: pair\nparts:\n  a: module\n  b: module\n  c: module\n"
        "connections:\n- [a.front, b.back, 0]\n- [a.left, c.right, 0]\n"
    )
    assert loading.load(tmp_path / "top.yaml").module_count == 4


@pytest.mark.slow
def test_parts_nested_past_the_bound_are_one_message(tmp_path: Path) -> None:
    (tmp_path / "p0.yaml").write_text(ONE_MODULE.format(name="p0"))
    for i in range(1, loading.MAX_PART_DEPTH + 2):
        (tmp_path / f"p{i}.yaml").write_text(f"modcad: 1\nname: p{i}\nparts:\n  a: p{i - 1}.yaml\n")
    assert loading.load(tmp_path / "p40.yaml").module_count == 1  # deep, but within the bound
    deepest = tmp_path / f"p{loading.MAX_PART_DEPTH + 1}.yaml"
    for command in ("show", "verify"):
        _refused(_cli(command, str(deepest)), f"its parts nest more than {loading.MAX_PART_DEPTH} files deep")


@pytest.mark.slow
def test_yaml_nested_thousands_deep_is_one_message(tmp_path: Path) -> None:
    design = tmp_path / "deep.yaml"
    design.write_text(ONE_MODULE.format(name="deep") + "state: " + "[" * 5000 + "]" * 5000 + "\n")
    _refused(_cli("show", str(design)), "nested more than 16 levels deep")
    shallow = tmp_path / "shallow.yaml"
    shallow.write_text(ONE_MODULE.format(name="shallow") + "state: " + "[" * 20 + "]" * 20 + "\n")
    with pytest.raises(DesignFileError, match="nested more than 16 levels deep"):
        loading.load(shallow)


@pytest.mark.slow
def test_behaviors_nested_thousands_deep_are_one_message(tmp_path: Path) -> None:
    design = tmp_path / "deep.yaml"
    design.write_text(ONE_MODULE.format(name="deep") + "behaviors:\n  deep: " + "series(" * 3000 + "wait(1s)" + ")" * 3000 + "\n")
    for command in ("show", "run", "verify"):
        args = (command, str(design)) if command == "show" else (command, str(design), "-b", "deep")
        _refused(_cli(*args), "calls nested more than 64 deep")
    config = modcad.load("module")
    text = "series(" * 63 + "wait(1s)" + ")" * 63  # 64 calls, one in another: exactly at the bound, fine
    assert config.with_behaviors({"deep": text}).behavior("deep").action_count == 1
    with pytest.raises(BehaviorError, match="nested more than 64") as error:
        config.with_behaviors({"deep": "series(" + text + ")"}).behavior("deep")
    assert (error.value.line, error.value.column) == (1, 64 * 7 + 5)  # the 65th '(', the wait's


def test_names_using_names_past_the_bound_are_one_message() -> None:
    chain = {f"b{i}": f"b{i + 1}" for i in range(100)} | {"b100": "wait(1s)"}
    with pytest.raises(BehaviorError, match="more than 64 deep"):
        modcad.load("module").with_behaviors(chain).behavior("b0")


@pytest.mark.slow
@pytest.mark.parametrize(
    ("behavior", "words"),
    [
        ("wait(1e12s)", "wait() needs a duration from 0 s to 86400 s (a day), found 1e+12 s"),
        ("spin(m1.left, 1e308rad/s, for=1e308s)", "'for' must be from 0 s to 86400 s (a day), found 1e+308 s"),
        ("set(m1.tilt, 10deg, timeout=2e5s)", "'timeout' must be from 0 s to 86400 s (a day)"),
        ("repeat(20000, wait(1s))", "repeat() needs a whole number from 1 to 10,000, found 20000"),
    ],
)
def test_durations_and_counts_past_their_bounds_are_refused_where_they_are_written(
    tmp_path: Path, behavior: str, words: str
) -> None:
    design = tmp_path / "bad.yaml"
    design.write_text(ONE_MODULE.format(name="bad") + f"behaviors:\n  b: {behavior}\n")
    _refused(_cli("run", str(design), "-b", "b"), words)


def test_a_behavior_of_too_many_actions_or_samples_is_refused() -> None:
    config = modcad.load("module").with_behaviors(
        {"many": "repeat(10000, repeat(10000, wait(1s)))", "long": "repeat(10000, wait(80000s))"}
    )
    with pytest.raises(BehaviorError, match="runs 100,000,000 actions .* the most is 100,000"):
        modcad.execute(config, "many")
    with pytest.raises(ModcadError, match="takes 80,000,000,000 samples; the most is 2,000,000"):
        modcad.verify(config, "long")
    _refused(_cli("verify", "car", "-b", "drive", "--dt", "1e-9"), "takes 3,000,000,000 samples; the most is 2,000,000")

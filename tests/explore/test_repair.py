"""Repair: the fewest changes that make a design valid, found around the findings' culprits."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

import modcad
from modcad import compose, module_configuration
from modcad.explore.repair import repair
from modcad.modules import load_module_type

EXAMPLES = Path(__file__).parents[2] / "examples"


def test_the_legs_up_walkbot_is_repaired_by_rejoining_a_finger() -> None:
    """Its grasper b has both fingers on its palm's right wheels, which point up: it stands on a's two
    legs and tips. Rejoining one finger at the left wheel, as the grasper has it, brings a third leg down:
    one change, and it stands (no offset or starting angle alone can: a finger hangs along its hip's
    axis, so turning it about that axis only turns the straight leg in place)."""
    legs_up = modcad.load(EXAMPLES / "walkbot_legs_up.yaml")
    result = repair(legs_up)
    assert not result.original.valid and result.fixed is not None
    assert len(result.fixed.changes) == 1
    change = result.fixed.changes[0]
    assert change.kind == "face" and change.before in ("b.palm.m1.right", "b.palm.m3.right")
    assert change.after == str(change.before).replace("right", "left")
    assert set(result.candidates) == {"offset", "joint", "face"}


def test_legs_joined_half_a_turn_round_are_repaired_by_their_two_offsets() -> None:
    """The flipped walkbot's hips cannot close: b's two fingers are joined at 180°. Each offset mends one
    hip connection, so the fewest changes are two: both back to 0°."""
    result = repair(modcad.load(EXAMPLES / "walkbot_flipped_legs.yaml"))
    assert not result.original.valid and result.fixed is not None
    changes = sorted(result.fixed.changes, key=lambda c: c.target)
    assert [(c.kind, c.target, c.before, c.after) for c in changes] == [
        ("offset", "b.palm.m1.left", 180.0, 0.0),
        ("offset", "b.palm.m3.left", 180.0, 0.0),
    ]
    assert result.fixed.valid and result.fixed.margin_m == pytest.approx(0.09, abs=1e-6)


def test_a_valid_design_needs_no_change() -> None:
    result = repair(modcad.load("car"))
    assert result.original.valid and result.fixed is result.original and result.checked == 1


def test_a_fallen_tower_is_repaired_by_its_starting_angle() -> None:
    """A SMORES module on another's front face, the base tilted to 80°: the pair rolls over. The tilt a
    finding names is tried on a grid over its range; upright (0°) it stands."""
    module = module_configuration(load_module_type("smores"))
    tower = compose(
        {"base": module, "top": module}, [("base.front", "top.back", 0)], state={"base.tilt": math.radians(80)}, root="base"
    )
    result = repair(tower)
    assert result.fixed is not None and len(result.fixed.changes) == 1
    assert modcad.verify(modcad.explore.variants.vary(tower, result.fixed.changes)).valid


def _repair_and_verify(example: str, fixed: Path) -> str:
    """``modcad repair`` of an example into ``fixed``, which must then verify valid: repair's output."""
    run = subprocess.run(
        [sys.executable, "-m", "modcad", "repair", str(EXAMPLES / example), "-o", str(fixed)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    check = subprocess.run(
        [sys.executable, "-m", "modcad", "verify", str(fixed), "--json"], capture_output=True, text=True, check=False
    )
    assert check.returncode == 0 and json.loads(check.stdout)["valid"]
    return " ".join(run.stdout.split())


@pytest.mark.slow
def test_modcad_repair_writes_a_design_that_verifies(tmp_path: Path) -> None:
    fixed = tmp_path / "fixed.yaml"
    out = _repair_and_verify("walkbot_legs_up.yaml", fixed)
    assert "1 change(s) make it valid" in out and "joined to b.palm.m" in out
    assert "rejoin:" in fixed.read_text()
    turned = tmp_path / "turned.yaml"
    out = _repair_and_verify("walkbot_flipped_legs.yaml", turned)
    assert "2 change(s) make it valid" in out
    assert "b.palm.m1.left: offset 180° → 0°" in out and "b.palm.m3.left: offset 180° → 0°" in out
    written = turned.read_text()
    assert "b.palm.m1.left: 0\n" in written and "b.palm.m3.left: 0\n" in written
    again = subprocess.run(
        [sys.executable, "-m", "modcad", "repair", "car", "--json"], capture_output=True, text=True, check=False
    )
    assert again.returncode == 0 and json.loads(again.stdout)["valid_before"]
    bad = subprocess.run(
        [sys.executable, "-m", "modcad", "repair", "car", "--max-changes", "9"], capture_output=True, text=True, check=False
    )
    assert bad.returncode == 2 and "--max-changes must be 1 to 4" in bad.stderr and "Traceback" not in bad.stderr

"""``modcad embed`` and ``modcad import`` end to end: the JSON contract, exit codes, the adopted design."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import modcad
from modcad.loading import save
from tests.embedding.helpers import flat_copy
from tests.test_cli import modcad as command

MODASL = Path(__file__).resolve().parents[2].parent / "shared" / "modasl"


@pytest.fixture
def flat_walkbot(tmp_path: Path) -> Path:
    flat, _ = flat_copy(modcad.load("walkbot"), seed=2)
    return save(flat, tmp_path / "flat_walkbot.yaml")


def test_embed_json_is_the_contract_and_writes_the_adopted_design(flat_walkbot: Path, tmp_path: Path) -> None:
    out = tmp_path / "adopted.yaml"
    result = command("embed", "grasper", str(flat_walkbot), "--json", "-o", str(out))
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    assert set(answer) == {"sub", "design", "embeddings"} and answer["sub"] == "grasper" and answer["design"] == "flat_walkbot"
    assert len(answer["embeddings"]) == 2
    for embedding in answer["embeddings"]:
        assert set(embedding) == {"exact", "modules", "joints", "held"} and embedding["exact"] is True
        assert len(embedding["modules"]) == 9 and embedding["held"] == {}
        assert all(set(j) == {"joint", "sign", "offset"} and j["sign"] in (1, -1) for j in embedding["joints"].values())
    adopted = modcad.load(out)
    grasps = sorted(b for b in adopted.behaviors if b.endswith("_grasp"))
    assert len(grasps) == 2
    # It runs and is judged like any behavior: in the walkbot the grasper's fingers are legs, so opening
    # them swings each into its neighbour (as the walkbot's own a.grasp does).
    verdict = command("verify", str(out), "--behavior", grasps[0], "--json")
    assert verdict.returncode == 1 and "collision" in {f["check"] for f in json.loads(verdict.stdout)["findings"]}
    # An existing output is never replaced without --overwrite, and nothing else is written.
    again = command("embed", "grasper", str(flat_walkbot), "-o", str(out))
    assert again.returncode == 2 and "already exists" in again.stderr and "Traceback" not in again.stderr


@pytest.mark.slow
def test_embed_exit_codes_and_messages(flat_walkbot: Path) -> None:
    assert command("embed", "car", str(flat_walkbot)).returncode == 1  # none found
    assert command("embed", "grasper", str(flat_walkbot), "--exact").returncode == 0
    for args, message in (
        (("embed", "grasper", "missing.yaml"), "does not exist"),
        (("embed", "grasperr", str(flat_walkbot)), "unknown design 'grasperr'"),
        (("embed", "grasper"), "modcad embed SUB DESIGN"),
        (("embed", "grasper", str(flat_walkbot), "-o", "out.txt"), "ending in .yaml"),
        (("embed", "--library", "walkbot", "car"), "--library takes one design"),
    ):
        result = command(*args)
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr, (args, result.stderr)


@pytest.mark.slow
def test_embed_library_lists_what_a_design_contains(flat_walkbot: Path) -> None:
    result = command("embed", "--library", str(flat_walkbot), "--json")
    assert result.returncode == 0, result.stderr
    counts = {row["name"]: row["count"] for row in json.loads(result.stdout)["contains"]}
    assert counts["walkbot"] == 1 and counts["grasper"] == 2 and counts["chain3"] == 10
    text = command("embed", "--library", str(flat_walkbot))
    assert "grasper ×2" in text.stdout


@pytest.mark.slow
@pytest.mark.skipif(not MODASL.is_dir(), reason="the original tool's data set (shared/modasl) is not beside the project")
def test_import_reports_the_library_designs_and_adopts_their_behaviors(tmp_path: Path) -> None:
    out = tmp_path / "car.yaml"
    result = command("import", str(MODASL / "car" / "car.conf"), "-o", str(out), "--adopt")
    assert result.returncode == 0, result.stderr
    assert "it contains car ×1, chain3 ×1; their behaviors are adopted" in result.stderr
    design = modcad.load(out)
    drives = [b for b in design.behaviors if b.startswith("car_") and b.endswith("_drive")]
    assert len(drives) == 1
    run = modcad.execute(design, drives[0])
    assert run.duration > 0
    plain = command("import", str(MODASL / "car" / "car.conf"))
    assert plain.returncode == 0 and "--adopt adds their behaviors" in plain.stderr

"""Verification gives the verdicts it gave when ``tests/verify/data/verdicts.json`` was written.

Every design and behavior of :mod:`tests.verify.verdicts` is checked again and compared with the stored file:
the same designs and behaviors, the same ``valid``, and the same findings, matched one to one by check, severity
modules and joints, each finding's start and end within one sampling step of the stored ones. Messages are not compared.
After a change that is meant to change verdicts, write the file again (``python -m tests.verify.verdicts``) and
review its diff.
"""

from __future__ import annotations

import json
from collections import defaultdict
from typing import Any

import pytest

from tests.verify.verdicts import DATA, DT, design_names, design_verdicts

STORED: dict[str, Any] = json.loads(DATA.read_text())
TOLERANCE = STORED["dt"] + 1e-9  # one sampling step


def _label(case: dict[str, Any]) -> str:
    return "configuration" if case["behavior"] is None else f"behavior {case['behavior']}"


def _show(finding: dict[str, Any]) -> str:
    joints = f" joints {finding['joints']}" if finding["joints"] else ""
    return f"{finding['check']} {finding['severity']} {finding['modules']}{joints} {finding['t_start']}..{finding['t_end']} s"


def _close(a: dict[str, Any], b: dict[str, Any]) -> bool:
    return abs(a["t_start"] - b["t_start"]) <= TOLERANCE and abs(a["t_end"] - b["t_end"]) <= TOLERANCE


def _match(stored: list[dict[str, Any]], now: list[dict[str, Any]]) -> tuple[list[int], list[int]]:
    """A largest one-to-one matching of findings whose times are close (augmenting paths): the indices of the
    stored findings and of the current ones left unmatched."""
    partner: dict[int, int] = {}  # current index -> stored index

    def augment(i: int, seen: set[int]) -> bool:
        for j, finding in enumerate(now):
            if j not in seen and _close(stored[i], finding):
                seen.add(j)
                if j not in partner or augment(partner[j], seen):
                    partner[j] = i
                    return True
        return False

    unmatched_stored = [i for i in range(len(stored)) if not augment(i, set())]
    return unmatched_stored, [j for j in range(len(now)) if j not in partner]


def _differences(stored: dict[str, Any], now: dict[str, Any]) -> list[str]:
    out = []
    if stored["valid"] != now["valid"]:
        out.append(f"valid was {stored['valid']}, now {now['valid']}")
    if stored["kind"] != now["kind"]:
        out.append(f"kind was {stored['kind']}, now {now['kind']}")
    groups: dict[tuple[Any, ...], tuple[list[dict[str, Any]], list[dict[str, Any]]]] = defaultdict(lambda: ([], []))
    for side, findings in enumerate((stored["findings"], now["findings"])):
        for finding in findings:
            groups[(finding["check"], finding["severity"], tuple(finding["modules"]), tuple(finding["joints"]))][side].append(
                finding
            )
    for key in sorted(groups):
        before, after = groups[key]
        lost, new = _match(before, after)
        out += [f"finding gone: {_show(before[i])}" for i in lost]
        out += [f"finding new: {_show(after[j])}" for j in new]
    return out


def test_same_designs() -> None:
    stored, now = set(STORED["designs"]), set(design_names())
    assert stored == now, f"designs gone: {sorted(stored - now)}; designs new: {sorted(now - stored)}"


def test_same_sampling_step() -> None:
    assert STORED["dt"] == DT, f"verify's default dt was {STORED['dt']} s, now {DT} s"


@pytest.mark.slow
@pytest.mark.parametrize("design", sorted(STORED["designs"]))
def test_verdicts_unchanged(design: str) -> None:
    stored = {case["behavior"]: case for case in STORED["designs"][design]}
    now = {case["behavior"]: case for case in design_verdicts(design)}
    problems = [f"{design}: behavior gone: {stored[b]['behavior']}" for b in stored if b not in now]
    problems += [f"{design}: behavior new: {now[b]['behavior']}" for b in now if b not in stored]
    for behavior in (b for b in stored if b in now):
        problems += [f"{design}, {_label(stored[behavior])}: {d}" for d in _differences(stored[behavior], now[behavior])]
    assert not problems, f"{len(problems)} verdict differences (tolerance {TOLERANCE:g} s):\n" + "\n".join(problems)

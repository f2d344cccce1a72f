"""Today's verdicts of :func:`modcad.verify.verify`, as data, so that work on the checks cannot change one silently.

For every library design and every example design (``examples/*.yaml``) it records the configuration check and
the check of each behavior the design names directly: its own behaviors (the ones ``modcad verify NAME
--all-behaviors`` checks) and its direct parts' own behaviors under their instance paths (``c1.drive``: the ones
``modcad show NAME`` lists), all at verify's default sampling step. A report becomes its verdict (``valid``) and
its findings as ``{check, severity, modules, joints, t_start, t_end}``; messages are left out (their figures may change in
the last digit). ``tests/verify/test_verdicts_unchanged.py`` recomputes them and compares with the stored file::

    python -m tests.verify.verdicts     # writes tests/verify/data/verdicts.json from the code as it is
"""

from __future__ import annotations

import inspect
import json
import sys
import time
from pathlib import Path
from typing import Any

import yaml

import modcad.loading as loading
from modcad.library import library_names
from modcad.verify import verify

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data" / "verdicts.json"
DT: float = inspect.signature(verify).parameters["dt"].default  # the sampling step every check here uses


def _is_design(path: Path) -> bool:
    """A design file has the format's ``modcad:`` version key; a scene (``props:``) or other YAML does not."""
    data = yaml.safe_load(path.read_text())
    return isinstance(data, dict) and "modcad" in data


def example_names() -> list[str]:
    """The example design files, as paths relative to the project (``examples/cantilever.yaml``)."""
    return [p.relative_to(ROOT).as_posix() for p in sorted((ROOT / "examples").glob("*.yaml")) if _is_design(p)]


def design_names() -> list[str]:
    """Every design compared: the library's names, then the examples' paths. None of them is meant to fail to
    load, so a design that does not load is an error here, not skipped."""
    return list(library_names()) + example_names()


def _load(name: str) -> Any:
    return loading.load(ROOT / name if name.endswith(".yaml") else name)


def behaviors_of(config: Any) -> list[tuple[str, str]]:
    """``(kind, behavior)``: the design's own behaviors, then each direct part's own, as ``<instance>.<name>``."""
    own = [("own", name) for name in config.behavior_catalog.own]
    parts = [("part", f"{instance}.{name}") for instance, part in config.parts for name in part.behavior_catalog.own]
    return own + parts


def finding_record(finding: Any) -> dict[str, Any]:
    return {
        "check": finding.check,
        "severity": finding.severity,
        "modules": sorted(finding.modules),
        "joints": sorted(finding.joints),
        "t_start": round(float(finding.t_start), 6),
        "t_end": round(float(finding.t_end), 6),
    }


def _sort_key(record: dict[str, Any]) -> tuple[Any, ...]:
    return (record["check"], record["severity"], record["modules"], record["joints"], record["t_start"], record["t_end"])


def report_record(report: Any) -> dict[str, Any]:
    return {"valid": bool(report.valid), "findings": sorted((finding_record(f) for f in report.findings), key=_sort_key)}


def design_verdicts(name: str) -> list[dict[str, Any]]:
    """One design's cases: the configuration check (``behavior`` null), then every behavior of :func:`behaviors_of`."""
    config = _load(name)
    cases = [{"behavior": None, "kind": "configuration", **report_record(verify(config))}]
    for kind, behavior in behaviors_of(config):
        cases.append({"behavior": behavior, "kind": kind, **report_record(verify(config, behavior))})
    return cases


def verdicts(progress: bool = False) -> dict[str, Any]:
    """``{"dt": sampling step, "designs": {design: [case, ...]}}`` for every design of :func:`design_names`."""
    designs: dict[str, Any] = {}
    for name in design_names():
        start = time.perf_counter()
        designs[name] = design_verdicts(name)
        if progress:
            print(f"{name}: {len(designs[name])} cases, {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return {"dt": DT, "designs": designs}


def main() -> None:
    start = time.perf_counter()
    result = verdicts(progress=True)
    DATA.parent.mkdir(parents=True, exist_ok=True)
    DATA.write_text(json.dumps(result, indent=2) + "\n")
    cases = sum(len(c) for c in result["designs"].values())
    print(f"wrote {DATA}: {len(result['designs'])} designs, {cases} cases, {time.perf_counter() - start:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()


def capture_loads(monkeypatch: Any) -> list[tuple[Any, Any]]:
    """From now on (within the test), every ``LoadModel.loads`` result's fraction and detail, in call order."""
    from modcad.verify.force import LoadModel

    captured: list[tuple[Any, Any]] = []
    original = LoadModel.loads

    def spy(self: Any, *args: Any, **kwargs: Any) -> Any:
        out = original(self, *args, **kwargs)
        captured.append((out.fraction, out.detail))
        return out

    monkeypatch.setattr(LoadModel, "loads", spy)
    return captured

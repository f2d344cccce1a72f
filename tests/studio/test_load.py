"""The studio under load: 20 pages turning joints at 10 changes a second each, for 15 seconds.

The load itself is ``benchmarks/studio_load.py`` (run it for the full minute and its figures); this
test runs it shorter and asserts its pass conditions, never its latency: no error, every tab's
verdicts its own, no memory growth after warm-up, and no session left once the pages close.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

BENCHMARK = Path(__file__).parents[2] / "benchmarks" / "studio_load.py"


def _benchmark() -> ModuleType:
    """``benchmarks/studio_load.py`` as a module (benchmarks/ is no package; load it from its path)."""
    name = "studio_load_benchmark"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, BENCHMARK)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # before running it: its dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_twenty_tabs_turning_joints() -> None:
    result: dict[str, Any] = _benchmark().run_load(clients=20, rate=10.0, seconds=15.0)
    summary = {k: v for k, v in result.items() if k != "rss_mib"} | {
        "rss_mib": {k: v for k, v in result["rss_mib"].items() if k != "samples"}
    }
    assert result["clients_ready"] == 20, summary
    assert result["changes_sent"] == 20 * 10 * 15, summary
    assert result["checks"]["errors"], result["errors"]
    assert result["changes_unacknowledged"] == 0, summary
    assert result["checks"]["isolation"], result["isolation_problems"]
    assert result["checks"]["memory"], result["rss_mib"]
    assert result["sessions_left_after_disconnect"] == 0, summary
    assert result["checks"]["disconnect"], summary
    assert result["passed"], result["reasons"]

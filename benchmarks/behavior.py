"""Parse, execute and sample the centaur's longest behavior at 1 ms, printed as JSON.

The figure to watch is the sampling cost per module-sample (target: well
under a microsecond). For scale, the same states are also computed by the
step-by-step interpreter with an ideal servo (a reference run in the same
process), and the ratio is printed.

    python benchmarks/behavior.py
"""

from __future__ import annotations

import json
import time

import numpy as np

import modcad.loading as loading
from modcad.behavior.catalog import BehaviorCatalog
from modcad.behavior.interpreter import run_stepped
from modcad.behavior.schedule import execute


def timed(work):  # noqa: ANN001, ANN201
    start = time.perf_counter()
    result = work()
    return result, time.perf_counter() - start


def main() -> None:
    config = loading.load("centaur")
    longest = max(config.behaviors, key=lambda name: execute(config, config.behavior(name)).duration)
    best: dict[str, float] = {}
    for _ in range(5):
        catalog, parse_s = timed(lambda: BehaviorCatalog(config).own)
        node = catalog[longest]
        run, execute_s = timed(lambda node=node: execute(config, node, name=longest))
        times = np.arange(0.0, run.settled, 0.001)
        states, sample_s = timed(lambda run=run, times=times: run.sample(times))
        for key, value in (("parse", parse_s), ("execute", execute_s), ("sample", sample_s)):
            best[key] = min(best.get(key, np.inf), value)
    _, stepped_s = timed(lambda: run_stepped(config, node, 0.001, name=longest))
    module_samples = len(times) * config.module_count
    print(
        json.dumps(
            {
                "design": "centaur",
                "behavior": longest,
                "duration_s": round(run.duration, 3),
                "actions": len(run.records),
                "samples_at_1ms": len(times),
                "parse_all_own_behaviors_s": round(best["parse"], 5),
                "execute_s": round(best["execute"], 5),
                "sample_s": round(best["sample"], 5),
                "sample_ns_per_module_sample": round(best["sample"] / module_samples * 1e9, 2),
                "reference_step_interpreter_s": round(stepped_s, 3),
                "ratio_exact_to_reference": round((best["execute"] + best["sample"]) / stepped_s, 4),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()

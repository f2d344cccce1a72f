"""Embedding speed, printed as JSON.

1. A grasper (9 modules) in designs of 30, 100 and 1,000 modules: the grasper with a chain of modules
   hanging from its palm's free face (goal: the 1,000-module design in under 1 s), and the growth
   exponent of a fit of time ∝ modules^k.
2. Every chain3 in a 1,000-module chain (998 of them).

Each figure is the best of a few runs of ``modcad.embedding.embed`` (levels 1 and 2), the module
type's symmetries already derived (that takes about a second once a process).

    python benchmarks/embedding.py
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

import modcad.loading as loading
from modcad import compose, module_configuration
from modcad.configuration.generated import chain
from modcad.embedding import embed, symmetries
from modcad.modules import load_module_type


def best(repeats: int, work) -> tuple[float, object]:  # noqa: ANN001
    out, result = math.inf, None
    for _ in range(repeats):
        start = time.perf_counter()
        result = work()
        out = min(out, time.perf_counter() - start)
    return out, result


def grasper_with_chain(total: int):  # noqa: ANN201
    module = module_configuration(load_module_type())
    parts = [("g", loading.load("grasper"))] + [(f"c{i}", module) for i in range(total - 9)]
    connections = [("g.palm.m2.left", "c0.back", 0)] + [(f"c{i}.front", f"c{i + 1}.back", 0) for i in range(total - 10)]
    return compose(parts, connections, name=f"grasper_and_chain{total}")


def main() -> None:
    start = time.perf_counter()
    symmetries(load_module_type())
    derive = time.perf_counter() - start
    grasper = loading.load("grasper")
    rows = []
    for size in (30, 100, 1000):
        design = grasper_with_chain(size)
        seconds, found = best(3, lambda design=design: embed(grasper, design))
        rows.append({"modules": size, "seconds": round(seconds, 4), "embeddings": len(found)})
    k = float(np.polyfit(np.log([r["modules"] for r in rows]), np.log([r["seconds"] for r in rows]), 1)[0])
    long_chain = chain(1000)
    seconds, found = best(2, lambda: embed(loading.load("chain3"), long_chain))
    print(
        json.dumps(
            {
                "symmetries_derived_s": round(derive, 3),
                "grasper_in": rows,
                "grasper_growth_exponent": round(k, 2),
                "grasper_in_1000_under_1_s": rows[-1]["seconds"] < 1.0,
                "chain3_in_chain1000": {"seconds": round(seconds, 4), "embeddings": len(found)},
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()

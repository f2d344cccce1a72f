"""Forward kinematics of the 29-module centaur for 10,000 states (batched), printed as JSON.

Also prints, for scale, the same work done one state at a time (first 200
states, extrapolated) as a reference run in the same process: the ratio shows
what batching buys.

    python benchmarks/kinematics.py
"""

from __future__ import annotations

import json
import time

import numpy as np

import modcad.loading as loading


def best_of(repeats: int, work) -> float:  # noqa: ANN001
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    config = loading.load("centaur")
    rng = np.random.default_rng(0)
    states = rng.uniform(-np.pi / 2, np.pi / 2, size=(10_000, config.joint_count))
    kinematics = config.kinematics
    kinematics.module_poses(states[:10])  # warm up
    rooted = best_of(5, lambda: kinematics.module_poses(states, placement="root"))
    grounded = best_of(5, lambda: kinematics.module_poses(states, placement="ground"))
    one_by_one = best_of(3, lambda: [kinematics.module_poses(s[None], placement="root") for s in states[:200]]) * 50
    print(
        json.dumps(
            {
                "design": "centaur",
                "modules": config.module_count,
                "states": len(states),
                "fk_root_placement_s": round(rooted, 4),
                "fk_ground_placement_s": round(grounded, 4),
                "per_module_state_us": round(rooted / (len(states) * config.module_count) * 1e6, 3),
                "reference_one_state_at_a_time_s": round(one_by_one, 3),
                "ratio_batched_to_reference": round(rooted / one_by_one, 4),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()

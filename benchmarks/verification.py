"""Verification speed, printed as JSON.

1. The configuration check of the 29-module centaur (target: under 5 ms), and of synthetic designs
   of 100, 1,000 and 10,000 modules (a chain, and a square lattice joined on every side, so full
   of loops), to show how the cost grows with the module count (the exponent of a fit of
   time ∝ modules^k: 1 is linear, 2 quadratic). Cold: composing the design and its first check
   (every per-design model built on the way), as a user's first ``modcad verify`` of a new design;
   warm: the models kept, as the studio does. The process loads its compiled kernels once, before
   (about 0.3 s, paid by whatever check comes first in a process, whatever its design).
2. The behavior check of the centaur's longest behavior at dt = 1 ms, against a reference in the
   same run: MuJoCo (mujoco==4.0.1) computing mj_kinematics + mj_collision on the same design's
   exported model for every sample of the same trajectory. The ratio modcad / MuJoCo is printed
   (below 1 means modcad is faster).

    python benchmarks/verification.py [--quick]
"""

from __future__ import annotations

import json
import math
import sys
import time

import numpy as np

import modcad.loading as loading
from modcad.configuration import generated
from modcad.configuration.generated import chain
from modcad.verify import verify


def best(repeats: int, work) -> float:  # noqa: ANN001
    out = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        out = min(out, time.perf_counter() - start)
    return out


def lattice(count: int):  # noqa: ANN201
    """The square lattice of about ``count`` modules."""
    return generated.lattice(int(round(math.sqrt(count))))


def configuration_checks(sizes: list[int]) -> dict[str, object]:
    centaur = loading.load("centaur")
    verify(centaur)
    verify(lattice(25))  # the process's one-time load of the compiled kernels of many loops, not any design's
    out: dict[str, object] = {"centaur_ms": round(best(20, lambda: verify(centaur)) * 1000, 3)}
    for kind, make in (("chain", chain), ("lattice", lattice)):
        rows = []
        for size in sizes:
            start = time.perf_counter()
            config = make(size)
            composed = time.perf_counter() - start
            cold = best(1, lambda config=config: verify(config))
            warm = best(3, lambda config=config: verify(config))
            rows.append(
                {
                    "modules": config.module_count,
                    "compose_s": round(composed, 4),
                    "first_check_s": round(cold, 4),
                    "compose_and_first_check_s": round(composed + cold, 4),
                    "check_s": round(warm, 4),
                    "valid": verify(config).valid,
                }
            )
        modules = np.log([r["modules"] for r in rows])
        fit = {}
        for key in ("compose_and_first_check_s", "check_s"):
            seconds = np.log([r[key] for r in rows])
            fit[key] = round(float(np.polyfit(modules, seconds, 1)[0]), 2) if len(rows) > 1 else float("nan")
        out[kind] = {
            "runs": rows,
            "growth_exponent": fit["check_s"],
            "growth_exponent_cold": fit["compose_and_first_check_s"],
        }
    return out


def behavior_check(dt: float) -> dict[str, object]:
    import mujoco

    from modcad.behavior.schedule import execute
    from modcad.export.mjcf import mjcf_text

    config = loading.load("centaur")
    name = max(config.behaviors, key=lambda b: execute(config, config.behavior(b)).duration)
    run = execute(config, config.behavior(name))
    times = np.append(np.arange(0.0, run.settled, dt), run.settled)
    verify(config, name, dt=dt)  # warm
    ours = best(2, lambda: verify(config, name, dt=dt))
    model = mujoco.MjModel.from_xml_string(mjcf_text(config))
    data = mujoco.MjData(model)
    states = run.sample(times)
    address = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in config.joints]

    def reference() -> None:
        for state in states:
            data.qpos[address] = state
            mujoco.mj_kinematics(model, data)
            mujoco.mj_collision(model, data)

    theirs = best(2, reference)
    return {
        "design": "centaur",
        "behavior": name,
        "dt_s": dt,
        "samples": len(times),
        "modcad_behavior_check_s": round(ours, 3),
        "reference_mujoco_kinematics_collision_s": round(theirs, 3),
        "ratio_modcad_to_mujoco": round(ours / theirs, 2),
        "note": "modcad's check also does stability, loads, ground, loops, limits and the between-samples refinement",
    }


def main() -> None:
    quick = "--quick" in sys.argv
    sizes = [100, 1000] if quick else [100, 1000, 10000]
    print(json.dumps({"configuration": configuration_checks(sizes), "behavior": behavior_check(0.001)}, indent=2))


if __name__ == "__main__":
    main()

"""Simulation speed: real-time factors of library behaviors in MuJoCo, printed as JSON.

The issue's goal: the centaur's walk at least 10× faster than real time on one core. The centaur
(24 modules) is too heavy for the walkbot's gait, so its walk (``body.walk``, inherited) breaks hip
connectors early on; its own ``pick_and_carry`` is timed too. Each figure
includes modcad's own work per 10 ms control step (the interpreter, connector loads, events);
the raw MuJoCo stepping rate of the same model is printed beside it as the reference.

    python benchmarks/simulation.py
"""

from __future__ import annotations

import json
import time

import mujoco

import modcad.loading as loading
from modcad.sim import Simulation, simulate


def raw_rate(name: str, seconds: float = 2.0) -> float:
    simulation = Simulation(loading.load(name))
    simulation.reset()
    steps = int(seconds / simulation.model.opt.timestep)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(simulation.model, simulation.data)
    return seconds / (time.perf_counter() - start)


def main() -> None:
    rows = []
    cases = (
        ("car", "drive"),
        ("walkbot", "walk"),
        ("centaur", "body.walk"),
        ("centaur", "pick_and_carry"),
        ("backhoe", "patrol"),
    )
    for design, behavior in cases:
        result = simulate(loading.load(design), behavior)
        rows.append(
            {
                "design": design,
                "behavior": behavior,
                "simulated_s": round(result.duration, 2),
                "real_time_factor": round(result.real_time_factor, 2),
                "reference_mujoco_standing_real_time_factor": round(raw_rate(design), 2),
                "events": len(result.events),
            }
        )
    print(json.dumps({"timestep_s": Simulation(loading.load("module")).model.opt.timestep, "runs": rows}, indent=2))


if __name__ == "__main__":
    main()

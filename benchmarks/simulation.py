"""Simulation speed: real-time factors of library behaviors in MuJoCo, printed as JSON.

The goal: the centaur's walk (29 modules, its body's crawl) at least 10× faster than real time on
one core; its ``pick_and_carry`` among the props of ``examples/scenes/box_beside.yaml`` is timed
too. Each figure includes modcad's own work per control period (8 ms at a 4 ms step: the
interpreter, connector loads, events); the raw MuJoCo stepping rate of the same model standing is printed beside it as
the reference, and their ratio is the share of the time MuJoCo itself takes.

    python benchmarks/simulation.py
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import mujoco

import modcad.loading as loading
from modcad.sim import Simulation, simulate
from modcad.sim.scene import load_scene

SCENE = Path(__file__).parents[1] / "examples" / "scenes" / "box_beside.yaml"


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
        ("car", "drive", None),
        ("walkbot", "walk", None),
        ("centaur", "walk", None),
        ("centaur", "pick_and_carry", SCENE),
        ("backhoe", "patrol", None),
    )
    for design, behavior, scene in cases:
        result = simulate(loading.load(design), behavior, props=load_scene(scene) if scene else ())
        rows.append(
            {
                "design": design,
                "behavior": behavior,
                "scene": scene.stem if scene else None,
                "travelled_m": round(result.travelled_m, 3),
                "simulated_s": round(result.duration, 2),
                "real_time_factor": round(result.real_time_factor, 2),
                "reference_mujoco_standing_real_time_factor": round(raw_rate(design), 2),
                "events": len(result.events),
            }
        )
    print(json.dumps({"timestep_s": Simulation(loading.load("module")).model.opt.timestep, "runs": rows}, indent=2))


if __name__ == "__main__":
    main()

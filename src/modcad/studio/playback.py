"""A behavior simulated in MuJoCo, kept for the studio to play back: the result and the links' poses.

The page moves the design's shapes by link poses, so the run records every module link's world
frame :data:`FPS` times a simulated second. MuJoCo is imported only when a simulation runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from modcad.configuration.configuration import Configuration

if TYPE_CHECKING:
    from modcad.sim.runner import Simulation, SimulationResult

Array = NDArray[np.float64]
FPS = 30  # recorded frames per simulated second


@dataclass(frozen=True)
class Simulated:
    """A finished simulation of one behavior, with what playback shows."""

    behavior: str
    result: SimulationResult
    link_poses: Array  # (frames, modules, links, 4, 4): world frames, frame k at k / FPS seconds

    @property
    def duration(self) -> float:
        """Seconds of simulated time that the frames cover."""
        return len(self.link_poses) / FPS

    def frame_at(self, time: float) -> Array:
        """The link poses ``(modules, links, 4, 4)`` shown at ``time`` seconds (the last after the end)."""
        return self.link_poses[min(max(int(time * FPS), 0), len(self.link_poses) - 1)]


def simulate_for_playback(design: Configuration, behavior: str) -> Simulated:
    """Run ``behavior`` of ``design`` in MuJoCo from the design's default state, recording link poses."""
    from modcad.sim import Simulation

    simulation = Simulation(design)
    bodies = _link_bodies(simulation)
    frames: list[Array] = []

    def record(sim: Simulation) -> None:
        if sim.data.time * FPS >= len(frames):
            frames.append(_link_poses(sim, bodies))

    result = simulation.run(design.behavior(behavior), name=behavior, on_step=record)
    return Simulated(behavior, result, np.array(frames))


def _link_bodies(simulation: Simulation) -> list[list[int]]:
    """MuJoCo's body id of every module's links, in link order (from the model's map)."""
    return [[int(b) for b in row if b >= 0] for row in simulation.ids.link_bodies]


def _link_poses(simulation: Simulation, bodies: list[list[int]]) -> Array:
    links = max(len(b) for b in bodies)
    poses = np.tile(np.eye(4), (len(bodies), links, 1, 1))
    for m, ids in enumerate(bodies):
        for li, body in enumerate(ids):
            poses[m, li, :3, :3] = simulation.data.xmat[body].reshape(3, 3)
            poses[m, li, :3, 3] = simulation.data.xpos[body]
    return poses

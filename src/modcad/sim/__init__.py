"""Physics simulation in MuJoCo: connectors that break, actuators that saturate, robots that fall.

This is a shell around the core (it imports the physics engine); nothing in ``configuration/``,
``behavior/`` or ``verify/`` imports it.
"""

import os

# Off-screen rendering (videos) needs a GL platform chosen before MuJoCo is imported; EGL works with
# software Mesa on machines without a display. A value set by the user wins.
os.environ.setdefault("MUJOCO_GL", "egl")

from modcad.sim.runner import Event, Simulation, SimulationResult, simulate  # noqa: E402

__all__ = ["Event", "Simulation", "SimulationResult", "simulate"]

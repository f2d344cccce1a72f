"""Physics simulation in MuJoCo: connectors that break, actuators that saturate, robots that fall.

This is a shell around the core (it imports the physics engine); nothing in ``configuration/``,
``behavior/`` or ``verify/`` imports it.
"""

from modcad.sim.runner import Event, Simulation, SimulationResult, simulate

__all__ = ["Event", "Simulation", "SimulationResult", "simulate"]

"""modcad: computer-aided compositional design and verification for modular robots.

Build a robot by composing configurations from a library at their faces,
program it by composing behaviors in series and parallel, and verify both
before touching hardware (after Tosun, Jing, Kress-Gazit and Yim, ISRR 2015).

The documented entry points::

    import modcad
    walkbot = modcad.load("walkbot")               # a library name or a design file
    run = modcad.execute(walkbot, "walk")          # the exact kinematic run
    report = modcad.verify(walkbot, "walk")        # findings and the verdict
    result = modcad.simulate(walkbot, "walk")      # MuJoCo (imported on first use)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import modcad.verify as _verify_package  # the package first: the name `verify` below is the function
from modcad.configuration.configuration import Configuration, Connection, compose, module_configuration
from modcad.errors import ModcadError
from modcad.loading import load
from modcad.verify.verify import verify

if TYPE_CHECKING:
    from pathlib import Path

    from modcad.behavior.nodes import Node
    from modcad.behavior.schedule import Run
    from modcad.sim.runner import SimulationResult
    from modcad.sim.scene import Prop

__all__ = [
    "Configuration",
    "Connection",
    "ModcadError",
    "compose",
    "execute",
    "load",
    "module_configuration",
    "simulate",
    "verify",
]
__version__ = "0.1.0"
del _verify_package


def execute(config: Configuration, behavior: str | Node, start_state: Any = None) -> Run:
    """Run ``behavior`` (a name of the design's behaviors, or a node) under the kinematic model, exactly.

    The run has ``.duration``, ``.sample(times) -> (N, joints)`` and ``.events`` (every action's start,
    end and why).
    """
    from modcad.behavior.nodes import Named
    from modcad.behavior.schedule import execute as run_exactly

    node = config.behavior(behavior) if isinstance(behavior, str) else behavior
    name = behavior if isinstance(behavior, str) else (node.name if isinstance(node, Named) else "behavior")
    return run_exactly(config, node, start_state, name=name)


def simulate(
    config: Configuration,
    behavior: str | Node | None = None,
    duration: float | None = None,
    scene: str | Path | Sequence[Prop] | None = None,
    *,
    video: str | Path | None = None,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate ``config`` in MuJoCo (running ``behavior`` if given) among the objects of ``scene`` (a scene
    file, or props). The result has ``.events``, ``.travelled_m``, ``.real_time_factor`` and ``.to_json()``."""
    from pathlib import Path

    from modcad.sim.runner import simulate as run_physics
    from modcad.sim.scene import load_scene

    props = load_scene(Path(scene)) if isinstance(scene, str | Path) else tuple(scene or ())
    return run_physics(
        config, behavior, duration=duration, props=props, video=None if video is None else Path(video), progress=progress
    )

"""Compile the numba kernels (statics, kinematics, the simulation's) into numba's cache ahead of the first use.

    python -m modcad.verify.precompile

``make`` runs it when it installs, so that a user's first behavior check does not wait the 10–20 s
numba takes to compile them.
"""

from __future__ import annotations


def precompile() -> None:
    """Compile the kernels into numba's cache (``python -m modcad.verify.precompile``, run at install), so
    that a first behavior check does not wait for them: the statics of a short behavior of the library's walker,
    and the configuration check of a 5 × 5 lattice (16 loops: the elastic system of many loops)."""
    import modcad.loading as loading
    from modcad.behavior.schedule import execute
    from modcad.configuration.generated import lattice
    from modcad.configuration.shapes import COMPILED_STATES
    from modcad.verify.verify import verify

    config = loading.load("walkbot")
    name = next(iter(config.behaviors))
    duration = execute(config, config.behavior(name)).settled
    verify(config, name, dt=duration / (2 * COMPILED_STATES))  # enough samples for the compiled path
    verify(lattice(5))
    from modcad.sim.kernels import warm

    warm()  # and the simulation's


if __name__ == "__main__":
    precompile()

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
    from modcad import compose, module_configuration
    from modcad.behavior.schedule import execute
    from modcad.configuration.shapes import COMPILED_STATES
    from modcad.modules import load_module_type
    from modcad.verify.verify import verify

    config = loading.load("walkbot")
    name = next(iter(config.behaviors))
    duration = execute(config, config.behavior(name)).settled
    verify(config, name, dt=duration / (2 * COMPILED_STATES))  # enough samples for the compiled path
    module = module_configuration(load_module_type())
    parts = [(f"m{r}_{c}", module) for r in range(5) for c in range(5)]
    joined = [(f"m{r}_{c}.right", f"m{r}_{c + 1}.left", 0) for r in range(5) for c in range(4)]
    joined += [(f"m{r}_{c}.front", f"m{r + 1}_{c}.back", 0) for r in range(4) for c in range(5)]
    verify(compose(parts, joined, name="lattice25"))
    from modcad.sim.kernels import warm

    warm()  # and the simulation's


if __name__ == "__main__":
    precompile()

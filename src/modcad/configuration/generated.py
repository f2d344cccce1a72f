"""Designs made by rule rather than drawn: a chain and a square lattice of one module type, of any size.

They are how the speed of composition and verification is measured as designs grow (``benchmarks/``),
and how the tests build designs full of loops: in :func:`lattice` every module is joined on all four
sides it has neighbours, so a side × side lattice closes (side − 1)² loops.
"""

from __future__ import annotations

from modcad.collector import collector_paused
from modcad.configuration.configuration import Configuration, compose, module_configuration


def _module(module: Configuration | None) -> Configuration:
    if module is not None:
        return module
    from modcad.modules import load_module_type

    return module_configuration(load_module_type())


@collector_paused()  # its names and joins, as compose's own objects, are many lasting objects at once
def chain(count: int, module: Configuration | None = None) -> Configuration:
    """``count`` modules ``m0`` … in a row, each one's front joined to the next one's back (offset 0°);
    ``module``: the part repeated (default: one SMORES module)."""
    part = _module(module)
    parts = [(f"m{i}", part) for i in range(count)]
    return compose(parts, [(f"m{i}.front", f"m{i + 1}.back", 0) for i in range(count - 1)], name=f"chain{count}")


@collector_paused()
def lattice(side: int, module: Configuration | None = None) -> Configuration:
    """``side`` × ``side`` modules ``m<row>_<column>``, each one's right joined to the left of the next in its
    row and its front to the back of the next in its column (offsets 0°); ``module`` as for :func:`chain`."""
    part = _module(module)
    parts = [(f"m{r}_{c}", part) for r in range(side) for c in range(side)]
    joins = [(f"m{r}_{c}.right", f"m{r}_{c + 1}.left", 0) for r in range(side) for c in range(side - 1)]
    joins += [(f"m{r}_{c}.front", f"m{r + 1}_{c}.back", 0) for r in range(side - 1) for c in range(side)]
    return compose(parts, joins, name=f"lattice{side * side}")

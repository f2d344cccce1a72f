"""Behaviors: Series-Parallel Action Graphs, their text language and their executors.

- :mod:`~modcad.behavior.nodes`: the immutable graph (actions, waits, series, parallel, repeat).
- :mod:`~modcad.behavior.language`: the text language, parsed by a grammar.
- :mod:`~modcad.behavior.catalog`: the behaviors of a configuration, own and inherited.
- :mod:`~modcad.behavior.schedule`: exact kinematic execution and sampling.
- :mod:`~modcad.behavior.interpreter`: the step-by-step interpreter ``B(t, X) -> X_set``.
"""

from modcad.behavior.nodes import (
    Action,
    Carry,
    Condition,
    Drop,
    Named,
    Node,
    Parallel,
    Repeat,
    Series,
    Wait,
    parallel,
    repeat,
    series,
)

__all__ = [
    "Action",
    "Carry",
    "Condition",
    "Drop",
    "Named",
    "Node",
    "Parallel",
    "Repeat",
    "Series",
    "Wait",
    "parallel",
    "repeat",
    "series",
]

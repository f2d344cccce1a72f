"""Python's cyclic garbage collector, paused while a large design is built or checked.

Composing a design of 10,000 modules and building its models makes hundreds of thousands of objects
that all live on (the design, its tables, its cached models). CPython's collector counts them as they
are made and, every so often, walks every object the process holds, looking for unreachable cycles
that this work does not make: on a 10,000-module lattice two such walks took a quarter of a second
of its first check. :func:`collector_paused` holds collections off while a design is composed (and
made by rule, :mod:`modcad.configuration.generated`), while its models are built and while one state of
it is checked: bounded work, never a behavior check, whose samples have no bound. Any garbage made
meanwhile is collected at the first collection after it. The pause is the whole process's: work on
another thread meanwhile (in the studio, a behavior check beside a fix search's state checks) runs
without collections until the last open pause ends.
"""

from __future__ import annotations

import gc
import threading
from collections.abc import Iterator
from contextlib import contextmanager

_LOCK = threading.Lock()
_PAUSES = 0  # pauses open, over all threads
_RESUME = False  # whether the collector was on when the first of them began


@contextmanager
def collector_paused() -> Iterator[None]:
    """No cyclic garbage collection inside the block (nested, or from several threads: the collector is
    back as it was when the last open pause ends)."""
    global _PAUSES, _RESUME
    with _LOCK:
        if _PAUSES == 0:
            _RESUME = gc.isenabled()
            gc.disable()
        _PAUSES += 1
    try:
        yield
    finally:
        with _LOCK:
            _PAUSES -= 1
            if _PAUSES == 0 and _RESUME:
                gc.enable()

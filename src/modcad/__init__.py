"""modcad: computer-aided compositional design and verification for modular robots.

Build a robot by composing configurations from a library at their faces,
program it by composing behaviors in series and parallel, and verify both
before touching hardware (after Tosun, Jing, Kress-Gazit and Yim, ISRR 2015).
"""

from modcad.configuration.configuration import Configuration, Connection, compose, module_configuration
from modcad.errors import ModcadError

__all__ = ["Configuration", "Connection", "ModcadError", "compose", "module_configuration"]
__version__ = "0.1.0"

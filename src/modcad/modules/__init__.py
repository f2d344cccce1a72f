"""Module types: data files plus the loader that validates them."""

from modcad.modules.module_type import ModuleType, load_module_type, load_module_type_file

__all__ = ["ModuleType", "load_module_type", "load_module_type_file"]

"""Small configurations with behaviors, built in Python for the behavior tests."""

from __future__ import annotations

from modcad import Configuration, compose
from modcad.behavior.catalog import BehaviorCatalog
from modcad.behavior.nodes import Node


def with_behaviors(config: Configuration, **texts: str) -> Configuration:
    """``config`` with its own behaviors replaced by ``texts`` (parsed on first use)."""
    if config.is_module:
        return Configuration(name=config.name, module_type=config.module_type, behaviors=texts)
    return compose(
        config.parts,
        config.own_connections,
        name=config.name,
        root=config.root_module,
        state=config.own_state,
        behaviors=texts,
    )


def behavior(config: Configuration, text: str) -> Node:
    """One behavior text parsed against ``config``."""
    return BehaviorCatalog(with_behaviors(config, b=text)).get("b")

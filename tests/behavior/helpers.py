"""Small configurations with behaviors, built in Python for the behavior tests."""

from __future__ import annotations

from modcad import Configuration
from modcad.behavior.catalog import BehaviorCatalog
from modcad.behavior.nodes import Node


def with_behaviors(config: Configuration, **texts: str) -> Configuration:
    """``config`` with its own behaviors replaced by ``texts`` (parsed on first use)."""
    return config.with_behaviors(texts)


def behavior(config: Configuration, text: str) -> Node:
    """One behavior text parsed against ``config``."""
    return BehaviorCatalog(with_behaviors(config, b=text)).get("b")

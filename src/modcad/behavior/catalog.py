"""The behaviors of a configuration: its own (parsed from text) and its parts' (inherited).

A part's behaviors are available under its instance path (``c1.drive``,
``front.c2.curl``) with their joints renamed into the configuration. Own
behaviors may use any of them, and each other, by name; a behavior that
uses itself, directly or not, is an error.
"""

from __future__ import annotations

import difflib
from functools import cached_property, partial
from typing import TYPE_CHECKING

from modcad import naming
from modcad.behavior.language import KEYWORDS, MAX_NESTING, build
from modcad.behavior.nodes import Named
from modcad.errors import BehaviorError, CompositionError, choices
from modcad.naming import rename_into

MAX_NAME_DEPTH = MAX_NESTING  # behaviors naming behaviors, as deep as calls may nest

if TYPE_CHECKING:
    from modcad.configuration.configuration import Configuration


class BehaviorCatalog:
    """Every behavior a configuration can run, by name."""

    def __init__(self, config: Configuration) -> None:
        self.config = config
        self._own: dict[str, Named] = {}
        self._resolving: list[str] = []

    @cached_property
    def inherited(self) -> dict[str, Named]:
        """The parts' behaviors (their own and inherited), under ``<instance>.<name>``."""
        out: dict[str, Named] = {}
        for instance, part in self.config.parts:
            rename = partial(rename_into, instance, part)
            for name, behavior in part.behavior_catalog.all.items():
                out[naming.join(instance, name)] = behavior.prefixed(instance, rename)
        return out

    @cached_property
    def own(self) -> dict[str, Named]:
        """This configuration's own behaviors, parsed and resolved (errors name the behavior)."""
        for name in self.config.behaviors:
            self._resolve_own(name)
        return {name: self._own[name] for name in self.config.behaviors}

    @cached_property
    def all(self) -> dict[str, Named]:
        return self.own | self.inherited

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.all)

    def get(self, name: str) -> Named:
        """A behavior by name, or an error that lists the names that exist."""
        if name in self.all:
            return self.all[name]
        close = difflib.get_close_matches(name, list(self.all), n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        inherited = (
            f" (and {len(self.inherited)} of its parts', e.g. {', '.join(list(self.inherited)[:3])}: `modcad show` lists them)"
            if self.inherited
            else ""
        )
        own = choices(self.own) if self.own else "none of its own"
        raise BehaviorError(f"'{self.config.name}' has no behavior '{name}'{hint}; its behaviors are {own}{inherited}")

    # --- resolution ---------------------------------------------------
    def _resolve_own(self, name: str) -> Named:
        if name in self._own:
            return self._own[name]
        if name in KEYWORDS:
            raise BehaviorError(f"'{name}' is a word of the language and cannot name a behavior", behavior=name)
        if name in self._resolving:
            cycle = " -> ".join(self._resolving[self._resolving.index(name) :] + [name])
            raise BehaviorError(f"behavior '{name}' uses itself: {cycle}", behavior=self._resolving[0])
        if len(self._resolving) >= MAX_NAME_DEPTH:
            chain = " -> ".join([*self._resolving[:3], "...", name])
            raise BehaviorError(
                f"behaviors use each other by name more than {MAX_NAME_DEPTH} deep ({chain})", behavior=self._resolving[0]
            )
        self._resolving.append(name)
        try:
            node = build(self.config.behaviors[name], _Resolver(self, name))
        except BehaviorError as exc:
            if exc.behavior is None:
                exc.behavior = name
            raise
        finally:
            self._resolving.pop()
        self._own[name] = Named(name, node)
        return self._own[name]


class _Resolver:
    def __init__(self, catalog: BehaviorCatalog, behavior: str) -> None:
        self.catalog = catalog
        self.name = behavior

    def behavior(self, name: str, line: int, column: int) -> Named:
        config = self.catalog.config
        if name in config.behaviors:
            return self.catalog._resolve_own(name)
        if name in self.catalog.inherited:
            return self.catalog.inherited[name]
        known = list(config.behaviors) + list(self.catalog.inherited)
        close = difflib.get_close_matches(name, known, n=1)
        hint = " (it is a joint: use it in set(), move() or spin())" if name in config.joint_index else ""
        hint += f" (did you mean '{close[0]}'?)" if close and not hint else ""
        raise BehaviorError(f"unknown behavior '{name}'{hint}; behaviors are {choices(known)}", line, column, self.name)

    def module(self, name: str, line: int, column: int) -> str:
        config = self.catalog.config
        if name in config.module_index:
            return name
        close = difflib.get_close_matches(name, list(config.modules), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise BehaviorError(f"unknown module '{name}'{hint}; modules are {choices(config.modules)}", line, column, self.name)

    def joint(self, name: str, line: int, column: int) -> str:
        try:
            self.catalog.config.resolve_joint(name)
        except CompositionError as exc:
            raise BehaviorError(f"unknown joint '{name}': {exc}", line, column, self.name) from None
        return name

"""Names, in one place: how paths of modules, faces, joints, links and actions are made and read.

- A **module path** is the chain of instance names from the top design down (``c1.column.m2``); the
  single module's own design is named by itself.
- A **face** or **joint** path is a module path and the face's or joint's name (``c1.column.m2.front``,
  ``c1.column.m2.tilt``); so is a behavior of a part (``c1.drive``: the part's path and the name).
- A **link** (a body in MJCF, a link in URDF) is named by its module path for the module's first link
  (its body frame) and ``<module path>.<link>`` for the others.
- An **action path** says where an action sits in a behavior: the behavior's name, then one step per
  level down, ``<name>`` for a named behavior and ``<kind>[<index>]`` for a series, parallel or repeat
  item (``walk/repeat[0]/stride/series[3]``).

Nothing here knows about configurations: :func:`rename_into` takes any part with ``name`` and
``is_module``.
"""

from __future__ import annotations

from typing import Protocol

SEPARATOR = "."
ACTION_SEPARATOR = "/"


class Part(Protocol):
    @property
    def name(self) -> str: ...

    @property
    def is_module(self) -> bool: ...


def join(*names: str) -> str:
    """``a``, ``b``, ``c`` → ``a.b.c``."""
    return SEPARATOR.join(names)


def split(path: str) -> tuple[str, str]:
    """``(owner, name)`` of a face, joint or behavior path: ``c1.m2.front`` → ``("c1.m2", "front")``;
    a path without a separator has no owner (``("", path)``)."""
    owner, _, name = path.rpartition(SEPARATOR)
    return owner, name


def owner(path: str) -> str:
    """The module (or part) a face, joint or behavior path belongs to: ``c1.m2.front`` → ``c1.m2``."""
    return split(path)[0]


def leaf(path: str) -> str:
    """The last name of a path: ``c1.m2.front`` → ``front``."""
    return split(path)[1]


def top(path: str) -> str:
    """The first name of a path, the top-level part it lies in: ``c1.m2.front`` → ``c1``."""
    return path.split(SEPARATOR, 1)[0]


def is_within(path: str, prefix: str) -> bool:
    """Whether ``path`` is ``prefix`` or lies inside it (``c1.m2`` is within ``c1``, ``c10`` is not)."""
    return path == prefix or path.startswith(prefix + SEPARATOR)


def replace_prefix(path: str, old: str, new: str) -> str:
    """``path`` with the leading ``old`` (a whole name or path) replaced by ``new``; unchanged if not within it."""
    return new + path[len(old) :] if is_within(path, old) else path


def rename_into(instance: str, part: Part, path: str) -> str:
    """A path inside ``part`` as seen from the design that holds it as ``instance``: prefixed by the
    instance name; for a single module, its own name is replaced by the instance's."""
    if part.is_module:
        if is_within(path, part.name):
            return replace_prefix(path, part.name, instance)
        from modcad.errors import UnknownModuleError

        raise UnknownModuleError(f"'{path}' is not a path of module '{part.name}'")
    return join(instance, path)


def link_name(module: str, link: str, body_link: str) -> str:
    """The MJCF body / URDF link of a module's link: the module path for its body link, else both."""
    return module if link == body_link else join(module, link)


def action_path(parent: str, kind: str, index: int, child_name: str | None) -> str:
    """The path of a child action: ``parent/<child's name>`` for a named behavior, else
    ``parent/<kind>[<index>]``."""
    step = child_name if child_name is not None else f"{kind}[{index}]"
    return f"{parent}{ACTION_SEPARATOR}{step}"


def innermost_behavior(path: str) -> str:
    """The innermost named behavior of an action path: its last step that is a name."""
    names = [step for step in path.split(ACTION_SEPARATOR) if "[" not in step]
    return names[-1] if names else path

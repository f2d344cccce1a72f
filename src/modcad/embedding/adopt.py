"""Adopting a sub's behaviors through its embeddings, and which library designs a design contains.

An adopted behavior is the sub's behavior with every joint, target, speed and condition carried
through the embedding's map (``design joint = sign · q + offset``; a reversed joint turns the other
way and its conditions compare the other way), every module it holds a payload at mapped too, and
the held joints set first. It is named ``<sub>_<image of the sub's root module>_<behavior>`` (dots
as underscores), so a person can tell which embedding it belongs to: ``grasper_a_palm_m2_grasp``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from modcad.behavior.nodes import Action, Carry, Condition, Drop, Named, Node, Operator, Parallel, Series
from modcad.configuration.configuration import Configuration
from modcad.embedding.embedding import Embedding
from modcad.embedding.search import embed

_FLIPPED: dict[Operator, Operator] = {">=": "<=", "<=": ">=", ">": "<", "<": ">"}


@dataclass(frozen=True)
class Contained:
    """A library design found in a design: its name, and each embedding of it."""

    name: str
    embeddings: tuple[Embedding, ...]

    @property
    def count(self) -> int:
        return len(self.embeddings)


def embedding_label(sub: Configuration, embedding: Embedding, number: int = 1) -> str:
    """``<sub>_<image of the sub's root>``: the prefix of the behaviors adopted through it (with
    ``_<number>`` after it from the second embedding on with the same root image)."""
    label = f"{sub.name}_{embedding.modules[sub.root].replace('.', '_')}"
    return label if number == 1 else f"{label}_{number}"


def embedding_labels(sub: Configuration, embeddings: Iterable[Embedding]) -> list[str]:
    """Each embedding's label, told apart where two share the sub root's image."""
    out: list[str] = []
    seen: dict[str, int] = {}
    for embedding in embeddings:
        base = embedding_label(sub, embedding)
        seen[base] = seen.get(base, 0) + 1
        out.append(embedding_label(sub, embedding, seen[base]))
    return out


def adopted_behaviors(sub: Configuration, embedding: Embedding, label: str | None = None) -> dict[str, str]:
    """The sub's own behaviors carried into the design through ``embedding`` (the behaviors of its
    parts that they use are written out in them): new name -> behavior text, named ``<label>_<name>``
    (the label :func:`embedding_label` by default). A behavior that commands or reads a sub joint the
    embedding does not map (a level-3 path holds it) is left out, and so is one that uses it."""
    prefix = label or embedding_label(sub, embedding)
    names = {name: f"{prefix}_{name}" for name in sub.behaviors}
    out: dict[str, str] = {}
    for name in sub.behaviors:
        node = sub.behavior(name).body
        if not node.joints | node.condition_joints <= set(embedding.joints):
            continue
        carried = _carry(node, embedding, names)
        if embedding.held:
            held = Parallel(tuple(Action(joint, target=value) for joint, value in sorted(embedding.held.items())))
            carried = Series((held, carried))
        out[names[name]] = carried.text()
    return out


def _carry(node: Node, embedding: Embedding, names: Mapping[str, str]) -> Node:
    """``node`` with the embedding applied (see the module docstring)."""
    if isinstance(node, Named):
        body = _carry(node.body, embedding, names)
        return Named(names[node.name], body) if node.name in names else body
    if isinstance(node, Action):
        image = embedding.joints[node.joint]
        until = None
        if node.until is not None:
            cond = embedding.joints[node.until.joint]
            op = node.until.op if cond.sign > 0 else _FLIPPED[node.until.op]
            until = Condition(cond.joint, op, cond.sign * node.until.value + cond.offset)
        if node.mode == "velocity":
            return replace(node, joint=image.joint, speed=None if node.speed is None else image.sign * node.speed, until=until)
        target = image.sign * node.target + (0.0 if node.relative else image.offset)
        return replace(node, joint=image.joint, target=target, until=until)
    if isinstance(node, Carry | Drop):
        return replace(node, modules=tuple(embedding.modules[m] for m in node.modules))
    return node.with_children(tuple(_carry(c, embedding, names) for c in node.children()))


def adoptions(sub: Configuration, embeddings: Iterable[Embedding]) -> dict[str, str]:
    """The sub's behaviors adopted through every embedding, each embedding's under its own label."""
    embeddings = list(embeddings)
    out: dict[str, str] = {}
    for embedding, label in zip(embeddings, embedding_labels(sub, embeddings)):
        out.update(adopted_behaviors(sub, embedding, label))
    return out


def adopt(design: Configuration, sub: Configuration, embeddings: Iterable[Embedding]) -> Configuration:
    """``design`` with the sub's behaviors adopted through every embedding, beside its own (a name the
    design already has keeps its own behavior)."""
    behaviors = dict(design.behaviors)
    for name, text in adoptions(sub, embeddings).items():
        behaviors.setdefault(name, text)
    return design.with_behaviors(behaviors)


def contained(design: Configuration, library: Mapping[str, Configuration], *, exact: bool = False) -> tuple[Contained, ...]:
    """Which of ``library``'s designs ``design`` contains (each with one module at least, the bare
    module left out as it is in every design), largest first."""
    out = []
    for name, sub in library.items():
        if sub.is_module or sub.module_count > design.module_count:
            continue
        found = embed(sub, design, exact=exact)
        if found:
            out.append(Contained(name, found))
    out.sort(key=lambda c: (-library[c.name].module_count, c.name))
    return tuple(out)


def contents_text(found: Iterable[Contained]) -> str:
    """``grasper ×2, chain3 ×6``, or ``no library design``."""
    parts = [f"{c.name} ×{c.count}" for c in found]
    return ", ".join(parts) if parts else "no library design"


def adopt_all(design: Configuration, library: Mapping[str, Configuration], found: Iterable[Contained]) -> Configuration:
    """``design`` with the behaviors of every contained library design adopted through each embedding."""
    for c in found:
        design = adopt(design, library[c.name], c.embeddings)
    return design

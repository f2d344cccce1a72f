"""Turn the original tool's files into modcad configurations and behaviors.

- ``.conf`` → a configuration of single modules named as in the file (``Module_3``), built from
  its connections and joint angles only; the recorded module positions are then compared with
  modcad's kinematics (after the best rigid transform of the whole design) as a check.
- ``.struct`` → a configuration whose parts are the ``.conf`` files it names (``Component_1``).
- ``.gait`` → a behavior of the design beside it: groups (labels) become parallel blocks, and a
  group runs after the group its trigger names, so chains of triggers are series; ignored
  joints (``i``) are left out.
- ``.control`` → a behavior of the ``.struct`` beside it: ``s_block`` is series, ``p_block``
  parallel, and each gait runs on its component (module names prefixed with the component id).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from modcad.configuration.configuration import Configuration, compose, module_configuration
from modcad.errors import CompositionError, ModcadError
from modcad.importer.formats import (
    JOINT_ORDER,
    NODE_FACES,
    Conf,
    ControlBlock,
    GaitCommand,
    LegacyConnection,
    LegacyFormatError,
    read_conf,
    read_control,
    read_gait,
    read_struct,
)
from modcad.modules import load_module_type

IMPORTABLE = (".conf", ".struct", ".gait", ".control")
TOLERANCE = 1e-3  # m: recorded positions must be reproduced within this


@dataclass(frozen=True)
class Imported:
    """An imported design, the parts it needs written beside it, and how well positions agree."""

    config: Configuration
    parts: dict[str, Configuration] = field(default_factory=dict)  # file name -> part design (for .struct)
    deviation: float = 0.0  # m, the largest distance between a recorded and a computed module position
    disagreeing: tuple[str, ...] = ()
    behavior: str | None = None

    @property
    def warnings(self) -> list[str]:
        if not self.disagreeing:
            return []
        return [
            f"{len(self.disagreeing)} modules are more than {TOLERANCE * 1000:g} mm from their recorded positions "
            f"(up to {self.deviation * 1000:.1f} mm): {', '.join(self.disagreeing)}"
        ]


def identifier(text: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_]", "_", text)
    return name if re.match(r"^[A-Za-z_]", name) else f"d_{name}"


def _offset(connection: LegacyConnection) -> float:
    return (-connection.angle) % 360.0  # the tool measures the angle the other way round


def conf_configuration(conf: Conf, name: str | None = None, source: str | None = None) -> Configuration:
    module = module_configuration(load_module_type("smores"))
    parts = [(m.name, module) for m in conf.modules]
    connections = [
        (f"{c.module1}.{NODE_FACES[c.node1]}", f"{c.module2}.{NODE_FACES[c.node2]}", _offset(c)) for c in conf.connections
    ]
    state = {
        f"{m.name}.{joint}": value for m in conf.modules for joint, value in zip(JOINT_ORDER, m.joints, strict=True) if value
    }
    try:
        return compose(
            parts,
            connections,
            name=name or identifier(conf.path.stem),
            state=state,
            root=conf.modules[0].name,
            description=f"Imported from {conf.path.name} (the SMORES lab's original design tool).",
            source=source,
        )
    except CompositionError as exc:
        raise LegacyFormatError(f"{conf.path}: {exc}") from None


def position_deviation(config: Configuration, conf: Conf) -> tuple[float, tuple[str, ...], np.ndarray]:
    """Largest distance between recorded and computed module centres after the best rigid transform."""
    fk = config.forward_kinematics(placement="root")
    computed = np.array([fk[m.name][:3, 3] for m in conf.modules])
    recorded = np.array([m.position[:3] for m in conf.modules])
    a, b = computed - computed.mean(axis=0), recorded - recorded.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    flip = np.sign(np.linalg.det(vt.T @ u.T))
    rotation = vt.T @ np.diag([1.0, 1.0, flip]) @ u.T
    distances = np.linalg.norm(a @ rotation.T - b, axis=1)
    bad = tuple(m.name for m, d in zip(conf.modules, distances, strict=True) if d > TOLERANCE)
    return float(distances.max(initial=0.0)), bad, distances


def _number(value: float) -> str:
    return f"{value!r}rad" if value != int(value) else f"{int(value)}rad"


def gait_text(commands: tuple[GaitCommand, ...], path: Path, modules: set[str], prefix: str = "") -> str:
    """The behavior-language text of a gait table.

    A command starts when the group its trigger names has finished (``START``, or no trigger: at
    once); a group finishes when all its commands have. Groups are laid out in layers: layer 1 is
    what starts at once, layer k + 1 what a layer-k group triggers, and the behavior is the series
    of the layers, each the parallel of its groups. That is the table's own order and grouping; a
    command only waits for its whole layer where the table would let it start a little earlier.
    A trigger that names no group is taken as ``START`` (some files of the set do this).
    """
    labels: dict[str, list[GaitCommand]] = {}
    for command in commands:
        if command.module not in modules:
            raise LegacyFormatError(
                f"{path}:{command.line}: module {command.module!r} is not in the design; modules are {', '.join(sorted(modules))}"
            )
        labels.setdefault(command.label, []).append(command)

    def trigger(command: GaitCommand) -> str:
        return command.trigger if command.trigger in labels else "START"

    level: dict[str, int] = {"START": 0}

    def level_of(label: str, seen: tuple[str, ...]) -> int:
        if label in level:
            return level[label]
        if label in seen:
            raise LegacyFormatError(f"{path}: triggers go round in a circle: {' -> '.join(seen + (label,))}")
        level[label] = 1 + max(level_of(trigger(c), seen + (label,)) for c in labels[label])
        return level[label]

    layers: dict[int, dict[tuple[str, str], list[GaitCommand]]] = {}
    for label, members in labels.items():
        for command in members:
            depth = 1 + level_of(trigger(command), (label,)) if trigger(command) != "START" else 1
            layers.setdefault(depth, {}).setdefault((label, trigger(command)), []).append(command)

    def together(items: list[str]) -> str:
        return items[0] if len(items) == 1 else f"parallel({', '.join(items)})"

    def group(members: list[GaitCommand]) -> str:
        sets = [
            f"set({prefix}{m.module}.{joint}, {_number(value)})"
            for m in members
            for joint, value in zip(JOINT_ORDER, m.values, strict=True)
            if value is not None
        ]
        return together(sets or ["wait(0s)"])

    steps = [together([group(members) for members in layers[depth].values()]) for depth in sorted(layers)]
    return steps[0] if len(steps) == 1 else f"series({', '.join(steps)})"


def _single(folder: Path, suffix: str, for_file: Path) -> Path:
    found = sorted(folder.glob(f"*{suffix}"))
    if len(found) != 1:
        listed = ", ".join(p.name for p in found) or "none"
        raise LegacyFormatError(f"{for_file}: needs exactly one {suffix} file beside it to apply to; found {listed}")
    return found[0]


def import_file(path: Path) -> Imported:
    """Import one file of the original tool; raises one clear error naming the file and the element."""
    path = Path(path)
    if not path.is_file():
        raise LegacyFormatError(f"{path}: no such file")
    suffix = path.suffix
    if suffix == ".conf":
        conf = read_conf(path)
        config = conf_configuration(conf)
        deviation, bad, _ = position_deviation(config, conf)
        return Imported(config, deviation=deviation, disagreeing=bad)
    if suffix == ".struct":
        return _import_struct(path)
    if suffix == ".gait":
        design = import_file(_single(path.parent, ".conf", path))
        name = identifier(path.name.removesuffix(".gait"))
        text = gait_text(read_gait(path), path, set(design.config.modules))
        return _finish(design, name, text)
    if suffix == ".control":
        design = _import_struct(_single(path.parent, ".struct", path))
        name = identifier(path.name.removesuffix(".control"))
        return _finish(design, name, _control_text(read_control(path), design.config, path))
    raise ModcadError(f"{path}: cannot import {suffix!r} files; the original tool's files are {', '.join(IMPORTABLE)}")


def _finish(design: Imported, name: str, text: str) -> Imported:
    try:
        config = design.config.with_behaviors({**design.config.behaviors, name: text})
        config.behavior_catalog.own  # noqa: B018 - parse now: a bad gait is reported here
    except ModcadError as exc:
        raise LegacyFormatError(f"behavior {name}: {exc}") from None
    return Imported(config, design.parts, design.deviation, design.disagreeing, name)


def _import_struct(path: Path) -> Imported:
    struct = read_struct(path)
    parts: list[tuple[str, Configuration]] = []
    files: dict[str, Configuration] = {}
    worst, bad = 0.0, []
    for component, conf_path in struct.components.items():
        conf = read_conf(conf_path)
        part = conf_configuration(conf, identifier(conf_path.stem), source=f"{identifier(conf_path.stem)}.yaml")
        deviation, disagreeing, _ = position_deviation(part, conf)
        worst = max(worst, deviation)
        bad += [f"{component}.{m}" for m in disagreeing]
        files[f"{identifier(conf_path.stem)}.yaml"] = part
        parts.append((component, part))
    connections = [
        (
            f"{link.component1}.{link.connection.module1}.{NODE_FACES[link.connection.node1]}",
            f"{link.component2}.{link.connection.module2}.{NODE_FACES[link.connection.node2]}",
            _offset(link.connection),
        )
        for link in struct.links
    ]
    try:
        config = compose(
            parts,
            connections,
            name=identifier(path.stem),
            description=f"Imported from {path.name} (the SMORES lab's original design tool).",
        )
    except CompositionError as exc:
        raise LegacyFormatError(f"{path}: {exc}") from None
    return Imported(config, files, worst, tuple(bad))


def _control_text(block: ControlBlock, config: Configuration, path: Path) -> str:
    if block.kind == "gait":
        if block.component not in config.part_names:
            raise LegacyFormatError(
                f"{path}: gait block names unknown component {block.component!r}; components are {', '.join(config.part_names)}"
            )
        assert block.gait is not None
        part = config.part(block.component)
        return gait_text(read_gait(block.gait), block.gait, set(part.modules), prefix=f"{block.component}.")
    inner = ", ".join(_control_text(child, config, path) for child in block.children)
    return f"{block.kind}({inner})"

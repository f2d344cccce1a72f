"""Objects around a design in simulation: tables to put things on, boxes to pick up.

A scene file is YAML::

    props:
      - {name: table, size: [0.05, 0.05, 0.42], position: [0.0, 0.25, 0.21], fixed: true}
      - {name: box, size: [0.08, 0.06, 0.06], position: [0.0, 0.25, 0.45], mass: 0.05}

Sizes are a box's full extents and positions its centre, in metres, in the frame the design is
placed in (its root over the origin, standing on the ground at z = 0). A fixed prop is part of the
world; any other has a mass in kilograms and moves freely. Friction defaults to the module body's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from modcad.errors import ModcadError

DEFAULT_FRICTION = 0.35


@dataclass(frozen=True)
class Prop:
    name: str
    size: tuple[float, float, float]  # m, full extents of a box
    position: tuple[float, float, float]  # m, its centre
    mass: float | None = None  # kg; None: fixed to the world
    friction: float = DEFAULT_FRICTION
    rgba: tuple[float, float, float, float] = (0.85, 0.55, 0.2, 1.0)

    @property
    def fixed(self) -> bool:
        return self.mass is None


def load_scene(path: Path) -> tuple[Prop, ...]:
    """The props of a scene file; a broken file gets one message naming the file and the entry."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ModcadError(f"scene '{path}': no such file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ModcadError(f"scene '{path}': cannot be read ({error})") from None
    except yaml.YAMLError as error:
        raise ModcadError(f"scene '{path}': not valid YAML ({str(error).splitlines()[0]})") from None
    return parse_scene(data, str(path))


def parse_scene(data: Any, source: str = "scene") -> tuple[Prop, ...]:
    if not isinstance(data, dict) or not isinstance(data.get("props"), list) or set(data) - {"props"}:
        raise ModcadError(f"{source}: expected a mapping with one key 'props', a list of objects")
    props: list[Prop] = []
    for index, entry in enumerate(data["props"]):
        where = f"{source}: props[{index}]"
        if not isinstance(entry, dict):
            raise ModcadError(f"{where}: expected a mapping with name, size, position and mass or fixed")
        unknown = set(entry) - {"name", "size", "position", "mass", "fixed", "friction", "rgba"}
        if unknown:
            raise ModcadError(
                f"{where}: unknown key(s) {', '.join(sorted(map(str, unknown)))}; "
                "valid keys are name, size, position, mass, fixed, friction, rgba"
            )
        name = entry.get("name")
        if not isinstance(name, str) or not name.isidentifier():
            raise ModcadError(f"{where}: 'name' must be a word of letters, digits and _, got {name!r}")
        if any(p.name == name for p in props):
            raise ModcadError(f"{where}: the name '{name}' is used twice")
        size = _vector(entry.get("size"), f"{where}: 'size'", positive=True)
        position = _vector(entry.get("position"), f"{where}: 'position'")
        fixed = entry.get("fixed", False)
        if not isinstance(fixed, bool):
            raise ModcadError(f"{where}: 'fixed' must be true or false")
        mass = entry.get("mass")
        if fixed == (mass is not None):
            raise ModcadError(f"{where}: give either 'fixed: true' or a 'mass' in kg, not {'both' if fixed else 'neither'}")
        if mass is not None and not (_number(mass) and 0 < mass < 1000):
            raise ModcadError(f"{where}: 'mass' must be a number of kilograms above 0, got {mass!r}")
        friction = entry.get("friction", DEFAULT_FRICTION)
        if not (_number(friction) and 0 <= friction <= 10):
            raise ModcadError(f"{where}: 'friction' must be a number from 0 to 10, got {friction!r}")
        rgba = entry.get("rgba", Prop.rgba)
        if not (isinstance(rgba, (list, tuple)) and len(rgba) == 4 and all(_number(v) and 0 <= v <= 1 for v in rgba)):
            raise ModcadError(f"{where}: 'rgba' must be four numbers from 0 to 1")
        props.append(Prop(name, size, position, None if fixed else float(mass), float(friction), tuple(map(float, rgba))))  # type: ignore[arg-type]
    return tuple(props)


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _vector(value: Any, what: str, positive: bool = False) -> tuple[float, float, float]:
    if not (isinstance(value, (list, tuple)) and len(value) == 3 and all(_number(v) for v in value)):
        raise ModcadError(f"{what} must be three numbers in metres [x, y, z], got {value!r}")
    if positive and not all(v > 0 for v in value):
        raise ModcadError(f"{what} must be three positive lengths in metres, got {value!r}")
    return (float(value[0]), float(value[1]), float(value[2]))

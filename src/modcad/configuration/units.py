"""Angles and other quantities written with units in design files (``45deg``, ``0.5rad``)."""

from __future__ import annotations

import math
import re

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_ANGLE = re.compile(rf"^\s*({_NUMBER})\s*(deg|rad)?\s*$")


def parse_angle(value: object, default_unit: str = "rad") -> float:
    """An angle in radians from a number (in ``default_unit``) or a string with ``deg``/``rad``.

    Raises ``ValueError`` with a message saying what was expected.
    """
    if isinstance(value, bool):
        raise ValueError(f"expected an angle such as 45deg or 0.5rad, got {value!r}")
    if isinstance(value, int | float):
        number, unit = float(value), default_unit
    elif isinstance(value, str) and (match := _ANGLE.match(value)):
        number, unit = float(match.group(1)), match.group(2) or default_unit
    else:
        raise ValueError(f"expected an angle such as 45deg or 0.5rad, got {value!r}")
    if not math.isfinite(number):
        raise ValueError(f"expected a finite angle, got {value!r}")
    return math.radians(number) if unit == "deg" else number


def format_angle(radians: float) -> str | float:
    """The shortest exact spelling of an angle: ``'45deg'`` when that is exact, else radians."""
    degrees = round(math.degrees(radians), 9)
    if math.radians(degrees) == radians:
        return f"{degrees:g}deg" if abs(degrees - round(degrees, 6)) < 1e-12 else f"{degrees!r}deg"
    return radians

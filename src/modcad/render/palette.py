"""The colours of a design's top-level parts, shared by pictures, timelines and videos."""

from __future__ import annotations

from collections.abc import Sequence

PALETTE = ["#4C78A8", "#F58518", "#54A24B", "#B279A2", "#E45756", "#72B7B2", "#EECA3B", "#9D755D", "#FF9DA6"]


def part_colours(names: Sequence[str]) -> dict[str, str]:
    """A colour for each name, in order, repeating after :data:`PALETTE`'s nine."""
    return {name: PALETTE[i % len(PALETTE)] for i, name in enumerate(names)}


def rgb(colour: str) -> tuple[float, float, float]:
    """``#RRGGBB`` as three floats in [0, 1]."""
    return tuple(int(colour[k : k + 2], 16) / 255 for k in (1, 3, 5))  # type: ignore[return-value]

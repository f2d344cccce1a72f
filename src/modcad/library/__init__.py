"""The standard library: design files shipped with modcad (the paper's Fig. 7 and more)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

LIBRARY_DIR = Path(str(resources.files("modcad.library")))


def library_names() -> tuple[str, ...]:
    """Every library design name, in the order of increasing order then name."""
    return tuple(sorted(p.stem for p in LIBRARY_DIR.glob("*.yaml")))


def library_path(name: str) -> Path:
    return LIBRARY_DIR / f"{name}.yaml"

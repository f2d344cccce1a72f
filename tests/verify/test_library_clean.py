"""The whole standard library verifies clean: every design and every behavior, no error finding."""

from __future__ import annotations

import pytest

import modcad.loading as loading
from modcad.library import library_names
from modcad.verify import verify

# The long behaviors of the big designs take seconds each, a lone module's rolling on its wheels most of a
# second: these run with the slow tests; the rest (module forward among them) stay quick.
SLOW = {
    ("backhoe", "corner_scan"),
    ("backhoe", "drive"),
    ("backhoe", "patrol"),
    ("backhoe", "square"),
    ("car", "square"),
    ("centaur", "pick_and_carry"),
    ("centaur", "pick_up"),
    ("centaur", "put_down"),
    ("centaur", "reach"),
    ("centaur", "walk"),
    ("module", "backward"),
    ("module", "drive"),
    ("module", "turn_left"),
    ("module", "turn_right"),
    ("walkbot", "walk"),
}
CASES = [(name, None) for name in library_names()] + [
    pytest.param(name, behavior, marks=[pytest.mark.slow] if (name, behavior) in SLOW else [])
    for name in library_names()
    for behavior in loading.load(name).behaviors
]


@pytest.mark.parametrize(("design", "behavior"), CASES)
def test_no_errors(design: str, behavior: str | None) -> None:
    report = verify(loading.load(design), behavior)
    assert report.errors == (), [f.message for f in report.errors]

"""The whole standard library verifies clean: every design and every behavior, no error finding."""

from __future__ import annotations

import pytest

import modcad.loading as loading
from modcad.library import library_names
from modcad.verify import verify

CASES = [(name, None) for name in library_names()] + [
    (name, behavior) for name in library_names() for behavior in loading.load(name).behaviors
]


@pytest.mark.parametrize(("design", "behavior"), CASES)
def test_no_errors(design: str, behavior: str | None) -> None:
    report = verify(loading.load(design), behavior)
    assert report.errors == (), [f.message for f in report.errors]

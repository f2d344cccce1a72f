"""The loads kernel's dense solve (:func:`modcad.verify.kernels._solve_symmetric`) is Cholesky's, taken
rows side by side: bit for bit the one-row-at-a-time factors and substitutions it stands for, at every
size (every remainder of its blocks), and Gaussian elimination on the whole matrix when a pivot fails."""

from __future__ import annotations

import numpy as np
import pytest

from modcad.verify.kernels import _solve_symmetric


def _one_row_at_a_time(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cholesky's factors and both substitutions, each entry's subtractions in order of the column."""
    n = len(b)
    low, x = np.zeros((n, n)), b.copy()
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        low[j, j] = np.sqrt(d)
        for i in range(j + 1, n):
            v = a[i, j]
            for k in range(j):
                v -= low[i, k] * low[j, k]
            low[i, j] = v / low[j, j]
    for i in range(n):
        v = x[i]
        for k in range(i):
            v -= low[i, k] * x[k]
        x[i] = v / low[i, i]
    for i in range(n - 1, -1, -1):
        v = x[i]
        for k in range(i + 1, n):
            v -= low[k, i] * x[k]
        x[i] = v / low[i, i]
    return x


@pytest.mark.parametrize("size", range(1, 14))
def test_the_same_bits_as_one_row_at_a_time(size: int) -> None:
    rng = np.random.default_rng(size)
    spread = rng.normal(size=(size, size))
    a = spread @ spread.T + size * np.eye(size)
    b = rng.normal(size=size)
    solved, spare = b.copy(), np.empty((size, size))
    _solve_symmetric(a.copy(), solved, spare)
    assert solved.tobytes() == _one_row_at_a_time(a, b).tobytes()


@pytest.mark.parametrize("size", [5, 8, 9])
def test_an_indefinite_system_is_solved_whole(size: int) -> None:
    rng = np.random.default_rng(100 + size)
    spread = rng.normal(size=(size, size))
    a = spread + spread.T  # symmetric, with negative eigenvalues: some pivot is not positive
    b = rng.normal(size=size)
    solved = b.copy()
    _solve_symmetric(a.copy(), solved, np.empty((size, size)))
    np.testing.assert_allclose(a @ solved, b, rtol=0, atol=1e-9)

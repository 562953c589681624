"""A small dense linear solve for the compiled kernels (numba): Gaussian elimination with
partial pivoting, in place (no allocation: it sits in the numeric IK's innermost loop and in the
squeeze simplex's certificate)."""

from __future__ import annotations

import numba as nb
import numpy as np


@nb.njit(cache=True, nogil=True)
def solve_in_place(A: np.ndarray, x: np.ndarray, rtol: float) -> bool:
    """Overwrite x (n,) with the solution of A y = x, A (n, n) overwritten by its elimination;
    False (x then meaningless) when a pivot is not above ``rtol`` times A's largest entry."""
    n = A.shape[0]
    top = 0.0
    for i in range(n):
        for j in range(n):
            top = max(top, abs(A[i, j]))
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[p, c]):
                p = r
        if not abs(A[p, c]) > rtol * top:
            return False
        if p != c:
            for j in range(n):
                A[c, j], A[p, j] = A[p, j], A[c, j]
            x[c], x[p] = x[p], x[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            if f != 0.0:
                for j in range(c, n):
                    A[r, j] -= f * A[c, j]
                x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        s = x[c]
        for j in range(c + 1, n):
            s -= A[c, j] * x[j]
        x[c] = s / A[c, c]
    return True

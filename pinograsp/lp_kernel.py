"""A dense simplex for the squeeze's small linear programme, compiled (numba).

The squeeze's phase-1 programme (:func:`pinograsp.plan.squeeze_shortfall`) has ~10 variables
once its equalities are eliminated and ~320 inequality rows, and it is solved for every
force-closure candidate of a run. HiGHS solves it in ~1 ms, nearly all of it the cost of a call
(model set-up, factorisation, Python); this kernel solves it in tens of microseconds.

The programme here is

    min  x[n-1]   subject to   M x <= h,   x in R^n free,

where the last row of M is -e_{n-1} (the shortfall is non-negative). It is solved through its
dual in standard form, min h . y subject to M^T y = -e_{n-1}, y >= 0 (n equality rows, one column
a row of M), by the full-tableau primal simplex: the last row's column alone is a feasible dual
basis (y = e_{m-1}), completed by artificial columns at zero that are pivoted out before the
search starts, so no phase 1 is needed. Dantzig's rule, and Bland's after 50 degenerate pivots
in a row (no cycling). The optimum is then re-derived from a fresh factorisation of its basis
and accepted only if it is primal and dual feasible to 1e-9 (relative); an unbounded dual (no
x satisfies M x <= h) only with its Farkas certificate checked the same way. Anything else is
reported as ``FAILED``, and the caller solves that programme with HiGHS instead.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .dense_kernel import solve_in_place

#: status of :func:`solve_shortfall_lp`
OPTIMAL, INFEASIBLE, FAILED = 0, 1, 2

_PIVOT_TOL = 1e-9  # smallest tableau entry a ratio test pivots on
_COST_TOL = 1e-10  # a reduced cost below -_COST_TOL * (1 + |h|max) improves the objective
_CHECK_TOL = 1e-9  # relative feasibility of the re-derived optimum / certificate
_BLAND_AFTER = 50  # degenerate pivots in a row before Bland's rule
_MAX_PIVOTS = 5000


@nb.njit(cache=True, nogil=True)
def _pivot(T: np.ndarray, row: int, col: int) -> None:
    """Gauss-Jordan pivot of the tableau T (rows + cost row, columns + rhs) on (row, col)."""
    p = T[row, col]
    nr, nc = T.shape
    for c in range(nc):
        T[row, c] /= p
    for r in range(nr):
        if r == row:
            continue
        factor = T[r, col]
        if factor != 0.0:
            for c in range(nc):
                T[r, c] -= factor * T[row, c]
        T[r, col] = 0.0
    T[row, col] = 1.0


@nb.njit(cache=True, nogil=True)
def _basis_matrix(A: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """(n, n) the basis columns of A (n, m); an artificial (-1) of row i is e_i."""
    n = A.shape[0]
    B = np.zeros((n, n))
    for i in range(n):
        if basis[i] >= 0:
            B[:, i] = A[:, basis[i]]
        else:
            B[i, i] = 1.0
    return B


@nb.njit(cache=True, nogil=True)
def _solve(B: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray, bool]:
    """x with B x = rhs (n, n) by Gaussian elimination with partial pivoting, and whether B was
    clearly non-singular (every pivot above 1e-13 of B's largest entry)."""
    x = rhs.copy()
    return x, solve_in_place(B.copy(), x, 1e-13)


@nb.njit(cache=True, nogil=True)
def solve_shortfall_lp(M: np.ndarray, h: np.ndarray) -> tuple[int, float, int]:
    """min x[n-1] subject to M x <= h (module docstring).

    Args:
        M: (m, n) rows; the last row must be -e_{n-1} (x[n-1] >= 0).
        h: (m,) right-hand sides; the last must be 0.

    Returns:
        (status, x[n-1] at the optimum (nan unless OPTIMAL), pivots made).
    """
    m, n = M.shape
    scale = 1.0
    for j in range(m):
        scale = max(scale, abs(h[j]))
    # tableau of the dual: rows B^-1 [M^T | -e_{n-1}], cost row [reduced costs | -objective]
    T = np.zeros((n + 1, m + 1))
    for i in range(n):
        for j in range(m):
            T[i, j] = M[j, i]
    for j in range(m):
        T[n - 1, j] = -T[n - 1, j]  # B0 = diag(1, ..., 1, -1): its inverse is itself
        T[n, j] = h[j]  # c_B = (0, ..., 0, h[m-1] = 0): the reduced costs are h, objective 0
    T[n - 1, m] = 1.0
    basis = np.full(n, -1)
    basis[n - 1] = m - 1
    is_basic = np.zeros(m, dtype=np.bool_)
    is_basic[m - 1] = True
    redundant = np.zeros(n, dtype=np.bool_)
    pivots = 0
    # the artificials sit at zero (their rhs is 0): any non-zero entry pivots them out
    for i in range(n - 1):
        best, col = 0.0, -1
        for j in range(m):
            if not is_basic[j] and abs(T[i, j]) > best:
                best, col = abs(T[i, j]), j
        if best <= _PIVOT_TOL:
            redundant[i] = True  # no row of M involves this direction: it stays artificial
            continue
        _pivot(T, i, col)
        is_basic[col] = True
        basis[i] = col
        pivots += 1
    cost_tol = _COST_TOL * scale
    degenerate, bland = 0, False
    status = FAILED
    entering = -1
    while pivots < _MAX_PIVOTS:
        entering = -1
        most = -cost_tol
        for j in range(m):
            if not is_basic[j] and T[n, j] < most:
                entering = j
                if bland:
                    break
                most = T[n, j]
        if entering < 0:
            status = OPTIMAL
            break
        leaving, ratio, size = -1, np.inf, 0.0
        for i in range(n):
            a = T[i, entering]
            if redundant[i] or a <= _PIVOT_TOL:
                continue
            r = T[i, m] / a
            if r < ratio - 1e-12 or (
                r <= ratio + 1e-12
                and (basis[i] < basis[leaving] if bland else a > size)
            ):
                leaving, ratio, size = i, min(r, ratio), a
        if leaving < 0:
            status = INFEASIBLE  # the dual is unbounded along this column
            break
        degenerate = degenerate + 1 if ratio <= 1e-12 else 0
        if degenerate > _BLAND_AFTER:
            bland = True
        is_basic[basis[leaving]] = False
        _pivot(T, leaving, entering)
        is_basic[entering] = True
        basis[leaving] = entering
        pivots += 1
    if status == FAILED:
        return FAILED, np.nan, pivots
    # re-derive the answer from a fresh factorisation of the basis and check it
    A = np.ascontiguousarray(M.T)
    B = _basis_matrix(A, basis)
    b = np.zeros(n)
    b[n - 1] = -1.0
    if status == OPTIMAL:
        cB = np.zeros(n)
        for i in range(n):
            if basis[i] >= 0:
                cB[i] = h[basis[i]]
        y, ok_y = _solve(B, b)
        x, ok_x = _solve(np.ascontiguousarray(B.T), cB)
        if not (ok_y and ok_x):
            return FAILED, np.nan, pivots
        for i in range(n):
            if y[i] < -_CHECK_TOL:
                return FAILED, np.nan, pivots
        for j in range(m):
            lhs = 0.0
            size = 0.0
            for k in range(n):
                lhs += M[j, k] * x[k]
                size += abs(M[j, k] * x[k])
            if lhs - h[j] > _CHECK_TOL * (1.0 + size + abs(h[j])):
                return FAILED, np.nan, pivots
        return OPTIMAL, x[n - 1], pivots
    # Farkas: r >= 0 with M^T r = 0 and h . r < 0 proves that no x satisfies M x <= h
    col, ok = _solve(B, np.ascontiguousarray(A[:, entering]))
    if not ok:
        return FAILED, np.nan, pivots
    r = np.zeros(m)
    r[entering] = 1.0
    for i in range(n):
        if basis[i] >= 0:
            if col[i] > _CHECK_TOL:
                return FAILED, np.nan, pivots
            r[basis[i]] = max(-col[i], 0.0)
    hr = 0.0
    hsize = 0.0
    for j in range(m):
        hr += h[j] * r[j]
        hsize += abs(h[j] * r[j])
    residual = 0.0
    size = 0.0
    for k in range(n):
        s = 0.0
        a = 0.0
        for j in range(m):
            s += M[j, k] * r[j]
            a += abs(M[j, k] * r[j])
        residual = max(residual, abs(s))
        size = max(size, a)
    if residual <= _CHECK_TOL * (1.0 + size) and hr < -_CHECK_TOL * (1.0 + hsize):
        return INFEASIBLE, np.nan, pivots
    return FAILED, np.nan, pivots

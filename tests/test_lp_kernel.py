"""The compiled simplex of the squeeze's programme (min s subject to M x <= h, s = x[-1] >= 0):
optima known by hand, infeasible programmes certified, degenerate and random programmes against
scipy's linprog."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from pinograsp.lp_kernel import FAILED, INFEASIBLE, OPTIMAL, solve_shortfall_lp


def _with_sign_row(M: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Append the row -s <= 0 that the kernel expects last."""
    last = np.zeros((1, M.shape[1]))
    last[0, -1] = -1.0
    return np.ascontiguousarray(np.vstack([M, last])), np.append(h, 0.0)


def test_a_programme_solved_by_hand():
    """s >= x + 1 and s >= 3 - x: the least s is 2, at x = 1."""
    M, h = _with_sign_row(np.array([[1.0, -1.0], [-1.0, -1.0]]), np.array([-1.0, -3.0]))
    status, s, _ = solve_shortfall_lp(M, h)
    assert status == OPTIMAL
    assert s == pytest.approx(2.0, abs=1e-12)


def test_the_sign_row_binds():
    """s >= x - 5 and s >= -x - 5 allow s < 0: s >= 0 decides (s = 0)."""
    M, h = _with_sign_row(np.array([[1.0, -1.0], [-1.0, -1.0]]), np.array([5.0, 5.0]))
    status, s, _ = solve_shortfall_lp(M, h)
    assert status == OPTIMAL
    assert s == pytest.approx(0.0, abs=1e-12)


def test_contradictory_rows_are_certified_infeasible():
    """x <= -1 and x >= 1 (rows without s): no x at all."""
    M, h = _with_sign_row(np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([-1.0, -1.0]))
    status, s, _ = solve_shortfall_lp(M, h)
    assert status == INFEASIBLE and np.isnan(s)


def test_a_direction_no_row_involves_is_left_free():
    """x1 appears in no row (a redundant row of the dual): the optimum of the others stands."""
    M, h = _with_sign_row(np.array([[1.0, 0.0, -1.0], [-1.0, 0.0, -1.0]]), np.array([-1.0, -3.0]))
    status, s, _ = solve_shortfall_lp(M, h)
    assert status == OPTIMAL
    assert s == pytest.approx(2.0, abs=1e-12)


def test_a_highly_degenerate_programme_terminates():
    """Fifty copies of every face of a cone through one vertex (the squeeze's cone rows meet at
    f = 0 the same way): Dantzig's rule alone may cycle there; the answer is still exact."""
    rng = np.random.default_rng(3)
    base = rng.normal(size=(8, 4))
    base[:, -1] = -1.0  # rows a . z - s <= 0 : s >= max a . z
    rows = np.vstack([base] * 50 + [np.array([[1.0, 0.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0]])])
    h = np.concatenate([np.zeros(400), [-1.0, 2.0]])  # -2 <= z0 <= -1
    M, h = _with_sign_row(rows, h)
    status, s, pivots = solve_shortfall_lp(M, h)
    ref = linprog(np.eye(4)[-1], A_ub=M, b_ub=h, bounds=[(None, None)] * 4, method="highs")
    assert status == OPTIMAL and ref.status == 0
    assert s == pytest.approx(ref.fun, abs=1e-9)
    assert pivots < 1000


@pytest.mark.parametrize("seed", range(4))
def test_random_programmes_match_linprog(seed):
    """Random programmes of the squeeze's shape (10 variables, 300 rows, a third with s), some
    infeasible: the same status, the same optimum to 1e-9."""
    rng = np.random.default_rng(seed)
    statuses = []
    for _ in range(60):
        m, n = 300, 10
        M = rng.normal(size=(m, n))
        M[:, -1] = np.where(rng.random(m) < 0.33, -1.0, 0.0)
        # rows that a random point meets with a margin, minus a random cut (infeasible some)
        h = M @ rng.normal(size=n) + rng.uniform(0.0, 1.0, size=m) - rng.uniform(0.0, 0.25)
        M, h = _with_sign_row(M, h)
        status, s, _ = solve_shortfall_lp(M, h)
        ref = linprog(np.eye(n)[-1], A_ub=M, b_ub=h, bounds=[(None, None)] * n, method="highs")
        assert ref.status in (0, 2)
        assert status == (OPTIMAL if ref.status == 0 else INFEASIBLE)
        if status == OPTIMAL:
            assert s == pytest.approx(ref.fun, abs=1e-9 * (1 + abs(ref.fun)))
        statuses.append(status)
    assert statuses.count(OPTIMAL) >= 5 and statuses.count(INFEASIBLE) >= 5


def test_badly_scaled_programmes_are_answered_right_or_handed_back():
    """Rows scaled by 10^-4 ... 10^4: the tableau loses accuracy on some programmes, and the
    kernel must then say FAILED (the caller asks HiGHS) rather than answer wrongly."""
    outcomes = []
    for seed in range(60):
        rng = np.random.default_rng(seed)
        M = rng.normal(size=(60, 6))
        M[:, -1] = np.where(rng.random(60) < 0.33, -1.0, 0.0)
        h = M @ rng.normal(size=6) + rng.uniform(0.0, 1.0, size=60) - rng.uniform(0.0, 0.25)
        scale = 10.0 ** rng.uniform(-4, 4, size=60)
        M, h = _with_sign_row(M * scale[:, None], h * scale)
        status, s, _ = solve_shortfall_lp(M, h)
        ref = linprog(np.eye(6)[-1], A_ub=M, b_ub=h, bounds=[(None, None)] * 6, method="highs")
        outcomes.append(status)
        if status == OPTIMAL:
            assert ref.status == 0 and s == pytest.approx(ref.fun, abs=1e-6 * (1 + abs(ref.fun)))
        elif status == INFEASIBLE:
            assert ref.status == 2
    assert outcomes.count(FAILED) >= 1 and outcomes.count(OPTIMAL) >= 10

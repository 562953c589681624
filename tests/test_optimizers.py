"""PSO: the update rule, exact budgets, determinism, the seed particle, Ctrl-C."""

from __future__ import annotations

import numpy as np
import pytest

from pinograsp.errors import ConfigError
from pinograsp.optimizers import PSOSettings, inertia, pso_move, pso_velocity, run_pso


def sphere(X):
    return -np.sum((X - 0.3) ** 2, axis=1)


def test_velocity_update_by_hand():
    class FixedRng:
        def random(self, shape):
            return np.full(shape, 0.5)

    v = np.array([[1.0, -1.0]])
    x = np.array([[0.0, 0.0]])
    p = np.array([[1.0, 1.0]])
    g = np.array([2.0, -2.0])
    new = pso_velocity(
        v, x, p, g, w=0.9, c1=0.5, c2=0.5, rng=FixedRng(), v_max=np.array([10.0, 0.5])
    )
    # 0.9 v + 0.5*0.5*(p - x) + 0.5*0.5*(g - x) = (0.9+0.25+0.5, -0.9+0.25-0.5), clamped on y
    np.testing.assert_allclose(new, [[1.65, -0.5]])


def test_velocity_update_tells_the_bests_and_the_random_draws_apart():
    """c1 != c2 and distinct draws r1 (first) and r2 (second): swapping the personal and the
    global best, or reusing r1 for r2, changes the answer."""

    class TwoDraws:
        def __init__(self):
            self.draws = iter([0.2, 0.7])

        def random(self, shape):
            return np.full(shape, next(self.draws))

    v = np.array([[0.1, 0.0]])
    x = np.array([[0.0, 1.0]])
    p = np.array([[1.0, 3.0]])
    g = np.array([-2.0, 2.0])
    new = pso_velocity(
        v, x, p, g, w=0.5, c1=0.3, c2=0.8, rng=TwoDraws(), v_max=np.array([10.0, 10.0])
    )
    # 0.5 v + 0.3 * 0.2 (p - x) + 0.8 * 0.7 (g - x)
    expected = 0.5 * v + 0.06 * (p - x) + 0.56 * (g - x)
    np.testing.assert_allclose(new, expected)
    np.testing.assert_allclose(new, [[0.05 + 0.06 - 1.12, 0.12 + 0.56]])


def test_a_particle_stops_at_the_wall_it_hits():
    x = np.array([[0.9, 0.5], [0.1, 0.5]])
    v = np.array([[0.3, 0.2], [-0.05, -0.7]])
    x_new, v_new = pso_move(x, v, np.zeros(2), np.ones(2))
    np.testing.assert_allclose(x_new, [[1.0, 0.7], [0.05, 0.0]])
    np.testing.assert_allclose(v_new, [[0.0, 0.2], [-0.05, 0.0]])  # stopped along that axis only


def test_inertia_falls_linearly():
    s = PSOSettings(max_evaluations=1000)
    assert inertia(0, s) == pytest.approx(0.9)
    assert inertia(500, s) == pytest.approx(0.65)
    assert inertia(1000, s) == pytest.approx(0.4)
    assert inertia(5000, s) == pytest.approx(0.4)


def test_finds_the_optimum_with_an_exact_budget():
    counted = []

    def f(X):
        counted.append(len(X))
        return sphere(X)

    s = PSOSettings(max_evaluations=4003)  # not a multiple of 42: the last iteration is partial
    r = run_pso(f, -np.ones(4), np.ones(4), s, np.random.default_rng(0))
    assert sum(counted) == r.evaluations == 4003
    np.testing.assert_allclose(r.x, 0.3, atol=1e-4)
    assert r.status == "completed"
    best = [h.best_quality for h in r.history]
    assert all(a <= b for a, b in zip(best, best[1:], strict=False))
    assert r.history[-1].evaluations == 4003


def test_same_seed_same_run():
    s = PSOSettings(max_evaluations=500)
    a = run_pso(sphere, -np.ones(3), np.ones(3), s, np.random.default_rng(7))
    b = run_pso(sphere, -np.ones(3), np.ones(3), s, np.random.default_rng(7))
    c = run_pso(sphere, -np.ones(3), np.ones(3), s, np.random.default_rng(8))
    assert np.array_equal(a.x, b.x) and a.quality == b.quality
    assert not np.array_equal(a.x, c.x)


def test_seed_particle_is_kept():
    seed = np.full(3, 0.3)  # the optimum itself
    s = PSOSettings(swarm_size=5, max_evaluations=5)
    r = run_pso(sphere, -np.ones(3), np.ones(3), s, np.random.default_rng(0), seeds=seed[None])
    assert r.quality == 0.0
    np.testing.assert_array_equal(r.x, seed)


def test_positions_stay_in_the_box():
    seen = []

    def f(X):
        seen.append(X.copy())
        return -np.sum((X - 5.0) ** 2, axis=1)  # optimum outside the box

    s = PSOSettings(max_evaluations=840)
    r = run_pso(f, -np.ones(2), np.ones(2), s, np.random.default_rng(1))
    allx = np.vstack(seen)
    assert allx.min() >= -1 and allx.max() <= 1
    np.testing.assert_allclose(r.x, [1.0, 1.0])


def test_ctrl_c_returns_what_was_found():
    calls = []

    def f(X):
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return sphere(X)

    r = run_pso(f, -np.ones(2), np.ones(2), PSOSettings(), np.random.default_rng(0))
    assert r.status == "interrupted"
    assert r.evaluations == 3 * 42
    assert len(r.history) == 3 and np.isfinite(r.quality)


def test_settings_are_checked():
    with pytest.raises(ConfigError, match="swarm_size"):
        PSOSettings(swarm_size=1)
    with pytest.raises(ConfigError, match="max_evaluations"):
        PSOSettings(swarm_size=42, max_evaluations=10)


def test_pswarm_polls_within_the_budget():
    from pinograsp.optimizers import PatternSearchSettings

    counted = []

    def f(X):
        counted.append(len(X))
        return sphere(X)

    ps = PatternSearchSettings()
    r = run_pso(
        f,
        -np.ones(3),
        np.ones(3),
        PSOSettings(max_evaluations=1000),
        np.random.default_rng(0),
        pattern_search=ps,
    )
    assert r.method == "pswarm" and sum(counted) == r.evaluations == 1000
    assert r.info["polls"] > 0 and 6 in counted  # polls evaluate 2n = 6 points


def test_pswarm_poll_contracts_at_the_optimum_and_expands_on_success():
    from pinograsp.optimizers import PatternSearchSettings

    seed = np.full((42, 2), 0.3)  # every particle at the optimum: polls can only fail
    r = run_pso(
        sphere,
        -np.ones(2),
        np.ones(2),
        PSOSettings(max_evaluations=300),
        np.random.default_rng(0),
        seeds=seed,
        pattern_search=PatternSearchSettings(alpha_start=0.1),
    )
    assert r.info["successful_polls"] == 0 and r.info["alpha"] < 0.1
    # a stalled swarm (no velocity, every particle at one point) on a slope: the poll succeeds
    r = run_pso(
        lambda X: X.sum(axis=1),
        -np.ones(2),
        np.ones(2),
        PSOSettings(swarm_size=2, max_evaluations=40, initial_velocity=0.0),
        np.random.default_rng(0),
        seeds=np.zeros((2, 2)),
        pattern_search=PatternSearchSettings(alpha_start=0.01),
    )
    assert r.info["successful_polls"] >= 1 and r.info["alpha"] > 0.01
    assert r.quality > 0


def test_memetic_local_search_on_stalls_within_the_budget():
    counted, calls = [], []

    def f(X):
        counted.append(len(X))
        return sphere(X)

    def local(x):  # a perfect local search: jumps to the optimum, spends 4 evaluations
        calls.append(sum(counted))
        counted.append(4)
        return np.full(3, 0.3), 0.0, 4

    r = run_pso(
        f,
        -np.ones(3),
        np.ones(3),
        PSOSettings(max_evaluations=1000),
        np.random.default_rng(0),
        local_search=local,
        local_interval=200,
        local_cost=4,
    )
    assert r.method == "memetic" and sum(counted) == r.evaluations == 1000
    assert r.info["local_searches"] == len(calls) >= 1
    assert r.info["successful_local_searches"] == 1  # after the jump nothing is better than 0
    assert r.quality == 0.0 and np.allclose(r.x, 0.3)
    assert all(b - a >= 200 for a, b in zip(calls, calls[1:], strict=False))  # the interval

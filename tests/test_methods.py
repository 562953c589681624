"""The method registry: names, the one dispatch point, the budget rules, the box problem."""

import numpy as np
import pytest

from pinograsp.config import OptimizerConfig
from pinograsp.errors import ConfigError, PinograspError, UnknownNameError
from pinograsp.methods import METHODS, BoxProblem, check_budget, get_method, run_method
from pinograsp.optimizers import PSOSettings, run_pso


def sphere(X):
    return -np.sum(np.atleast_2d(X) ** 2, axis=1)


def test_registry_lists_the_methods():
    assert set(METHODS) == {
        "pso", "pswarm", "hybrid", "pswarm_hybrid", "memetic", "cmaes", "cmaes_hybrid", "cmaes_race"
    }
    with pytest.raises(UnknownNameError, match="cmaes, cmaes_hybrid, cmaes_race, hybrid, memetic, pso, pswarm, pswarm_hybrid"):
        get_method("annealing")
    assert {n for n, m in METHODS.items() if m.refines} == {
        "hybrid", "pswarm_hybrid", "memetic", "cmaes_hybrid"
    }


def test_budget_rules_in_one_place():
    check_budget(OptimizerConfig(max_evaluations=42))
    with pytest.raises(ConfigError, match="at least swarm_size \\(42\\)$"):
        check_budget(OptimizerConfig.model_construct(method="pso", max_evaluations=41,
                                                     swarm_size=42))
    hybrid = OptimizerConfig(method="hybrid", max_evaluations=54)  # 42 + 3 x (3 + 1)
    assert get_method("hybrid").reserve(hybrid) == 12
    with pytest.raises(ValueError, match="swarm_size \\(42\\) \\+ 12"):
        OptimizerConfig(method="hybrid", max_evaluations=53)


def test_dispatch_runs_the_paper_pso_unchanged():
    """run_method('pso') on a box problem is run_pso with the same settings, draw for draw."""
    settings = OptimizerConfig(max_evaluations=500, swarm_size=10)
    lower, upper = -np.ones(3), np.ones(3)
    problem = BoxProblem(lower, upper, sphere, budget=500, seeds=np.full((1, 3), 0.5))
    a = run_method(problem, settings, np.random.default_rng(3))
    b = run_pso(
        sphere, lower, upper, PSOSettings(swarm_size=10, max_evaluations=500),
        np.random.default_rng(3), seeds=np.full((1, 3), 0.5),
    )
    assert np.array_equal(a.x, b.x) and a.quality == b.quality and a.evaluations == 500
    assert a.method == "pso"
    p = run_method(problem, settings.model_copy(update={"method": "pswarm"}),
                   np.random.default_rng(3))
    assert p.method == "pswarm" and p.evaluations == 500 and "polls" in p.info


def test_refining_methods_need_the_grasp_evaluator():
    problem = BoxProblem(-np.ones(2), np.ones(2), sphere, budget=200)
    with pytest.raises(PinograspError, match="grasp evaluator"):
        run_method(problem, OptimizerConfig(method="hybrid", max_evaluations=200,
                                            swarm_size=10), np.random.default_rng(0))


def test_box_problem_checks_its_bounds():
    with pytest.raises(PinograspError, match="lower < upper"):
        BoxProblem(np.ones(2), np.ones(2), sphere, budget=10)
    with pytest.raises(PinograspError, match="at least 1"):
        BoxProblem(-np.ones(2), np.ones(2), sphere, budget=0)


def _shifted_sphere(X):
    return -np.sum((np.atleast_2d(X) - 0.3) ** 2, axis=1)


def test_cmaes_finds_the_optimum_within_the_exact_budget_and_the_box():
    calls = []

    def f(X):
        calls.append(np.array(X))
        return _shifted_sphere(X)

    settings = OptimizerConfig(method="cmaes", max_evaluations=3001, swarm_size=12, cma_sigma=0.2)
    problem = BoxProblem(-np.ones(4), np.ones(4), f, budget=3001, seeds=np.zeros((1, 4)))
    r = run_method(problem, settings, np.random.default_rng(0))
    seen = np.vstack(calls)
    assert len(seen) == r.evaluations == 3001  # the last generation cut to the budget
    assert seen.min() >= -1 and seen.max() <= 1
    np.testing.assert_allclose(r.x, 0.3, atol=1e-4)
    assert r.quality == pytest.approx(_shifted_sphere(r.x)[0]) and r.method == "cmaes"
    assert r.info["restarts"] >= 1  # converged long before the budget: IPOP restarts
    assert r.info["final_popsize"] == 12 * 2 ** r.info["restarts"]
    best = [h.best_quality for h in r.history]
    assert all(a <= b for a, b in zip(best, best[1:], strict=False))


def _bounded_cma_reference(f, lower, upper, start, sigma, popsize, budget, rng):
    """The search as ``cma`` runs it with ``bounds=[0, 1]`` (its own bound transform, candidate
    by candidate), IPOP restarts and the cut last generation: every batch of candidates."""
    import cma

    span, u = upper - lower, (start - lower) / (upper - lower)
    best_q, best_u, evaluations, batches = -np.inf, np.clip(u, 0, 1), 0, []
    while evaluations < budget:
        es = cma.CMAEvolutionStrategy(best_u, sigma, {
            "bounds": [0.0, 1.0], "popsize": popsize, "verbose": -9,
            "seed": int(rng.integers(1, 2**31 - 1)), "maxfevals": budget - evaluations})
        while evaluations < budget and not es.stop():
            U = np.array(es.ask())[: budget - evaluations]
            X = lower + np.clip(U, 0, 1) * span
            q = f(X)
            evaluations += len(U)
            batches.append(X)
            k = int(np.argmax(q))
            if q[k] > best_q:
                best_q, best_u = q[k], np.clip(U[k], 0, 1)
            if len(U) == es.popsize:
                es.tell(list(U), list(-q))
        if es.stop() and evaluations < budget:
            popsize *= 2
    return batches


def test_cmaes_candidates_are_cmas_own_bounded_ones_to_the_last_bit():
    """The search runs cma unbounded and maps whole generations into the box itself
    (UnitBoxTransform); every candidate equals the one cma's own bound handling gives, through
    restarts, with the optimum inside the transform's quadratic margin and steps far outside."""
    from pinograsp.methods.cmaes import UnitBoxTransform

    def f(X):
        return -np.sum((np.atleast_2d(X) - 0.97) ** 2, axis=1)

    lower, upper = -np.ones(4), np.ones(4)
    seen = []

    def recorded(X):
        seen.append(np.array(X))
        return f(X)

    settings = OptimizerConfig(method="cmaes", max_evaluations=3001, swarm_size=12, cma_sigma=0.4)
    problem = BoxProblem(lower, upper, recorded, budget=3001, seeds=np.zeros((1, 4)))
    r = run_method(problem, settings, np.random.default_rng(0))
    assert r.info["restarts"] >= 1
    reference = _bounded_cma_reference(f, lower, upper, np.zeros(4), 0.4, 12, 3001,
                                       np.random.default_rng(0))
    assert len(seen) == len(reference)
    for a, b in zip(seen, reference, strict=True):
        np.testing.assert_array_equal(a, b)
    # the transform itself, row by row against cma's, on every branch (shift, mirror, margins)
    import cma

    rng = np.random.default_rng(1)
    Y = np.vstack([rng.normal(0.5, s, size=(50, 6)) for s in (0.01, 0.3, 3.0, 300.0)])
    handler = cma.boundary_handler.BoundTransform([0.0, 1.0])
    expected = np.array([handler.repair(y) for y in Y])
    np.testing.assert_array_equal(UnitBoxTransform(6)(Y), expected)
    assert np.all((expected >= 0) & (expected <= 1))


def test_cmaes_is_deterministic_under_a_seed_and_starts_at_the_seed_grasp():
    settings = OptimizerConfig(method="cmaes", max_evaluations=300, swarm_size=10)
    first = []

    def f(X):
        if not first:
            first.append(np.array(X))
        return _shifted_sphere(X)

    problem = BoxProblem(-np.ones(3), np.ones(3), f, budget=300, seeds=np.full((1, 3), -0.8))
    a = run_method(problem, settings, np.random.default_rng(5))
    b = run_method(problem, settings, np.random.default_rng(5))
    c = run_method(problem, settings, np.random.default_rng(6))
    assert np.array_equal(a.x, b.x) and a.quality == b.quality
    assert not np.array_equal(a.x, c.x)
    # sigma 0.02 of the box around the seed: the first generation stays near it
    assert np.abs(first[0] - (-0.8)).max() < 0.02 * 2 * 6


def test_cmaes_ctrl_c_returns_the_best_so_far():
    calls = []

    def f(X):
        calls.append(1)
        if len(calls) == 5:
            raise KeyboardInterrupt
        return _shifted_sphere(X)

    settings = OptimizerConfig(method="cmaes", max_evaluations=1000, swarm_size=8)
    problem = BoxProblem(-np.ones(2), np.ones(2), f, budget=1000)
    r = run_method(problem, settings, np.random.default_rng(0))
    assert r.status == "interrupted" and r.evaluations == 32 and np.isfinite(r.quality)


def test_cmaes_keeps_its_best_candidates_for_a_refinement_within_its_budget():
    """run_cmaes on a budget below the problem's stops there (cmaes_hybrid gives the rest to
    IPOPT) and returns the best candidates it scored, best first, the best being its result."""
    from pinograsp.methods.cmaes import ARCHIVE_SIZE, run_cmaes

    calls = []

    def f(X):
        calls.append(len(X))
        return _shifted_sphere(X)

    settings = OptimizerConfig(method="cmaes", max_evaluations=400, swarm_size=10)
    problem = BoxProblem(-np.ones(3), np.ones(3), f, budget=400, seeds=np.zeros((1, 3)))
    r = run_cmaes(problem, settings, np.random.default_rng(2), 250, "cmaes_hybrid")
    assert sum(calls) == r.evaluations == 250 and r.method == "cmaes_hybrid"
    assert r.swarm_x.shape == (ARCHIVE_SIZE, 3)
    assert np.all(np.diff(r.swarm_quality) <= 0)
    np.testing.assert_allclose(_shifted_sphere(r.swarm_x), r.swarm_quality)
    assert r.swarm_quality[0] == r.quality and np.allclose(r.swarm_x[0], r.x)


def _cliff(X):
    """Feasible (Q >= 0) only where x_0 >= 0.5; a flat infeasible plateau elsewhere."""
    X = np.atleast_2d(X)
    return np.where(X[:, 0] >= 0.5, 1.0 - np.sum((X - 0.7) ** 2, axis=1), -2.0)


def test_cmaes_falls_back_to_the_second_seed_when_nothing_is_feasible():
    from types import SimpleNamespace

    settings = OptimizerConfig(method="cmaes", max_evaluations=600, swarm_size=10,
                               fallback_after=200)
    calls = []

    def f(X):
        calls.append(np.array(X))
        return _cliff(X)

    evaluator = SimpleNamespace(floor=0.0)  # what the fallback reads: feasible means Q >= floor
    seeds = np.array([[-0.8, 0.0, 0.0], [0.6, 0.1, 0.1]])  # a hopeless start, a feasible one
    problem = BoxProblem(-np.ones(3), np.ones(3), f, budget=600, seeds=seeds, evaluator=evaluator)
    result = run_method(problem, settings, np.random.default_rng(5))
    assert result.info["fell_back"] and result.quality > 0.9 and result.evaluations == 600
    spent = np.cumsum([0] + [len(X) for X in calls])[:-1]  # evaluations before each call
    k = int(np.argmax(spent >= 200))  # the first generation from 200 evaluations on
    before, first_after = np.vstack(calls[:k]), calls[k]
    assert len(before) >= 200 and np.all(before[:, 0] < 0.5)  # nothing feasible from seed 1
    assert np.abs(first_after - seeds[1]).max() < 0.02 * 2 * 6  # a new run around the fallback
    assert len(first_after) == 10  # with the first population again

    # from a start that finds feasible grasps, the fallback changes nothing, bit for bit
    good = np.array([[0.55, 0.0, 0.0], [0.6, 0.1, 0.1]])
    with_fallback = run_method(
        BoxProblem(-np.ones(3), np.ones(3), _cliff, budget=600, seeds=good, evaluator=evaluator),
        settings, np.random.default_rng(5),
    )
    alone = run_method(
        BoxProblem(-np.ones(3), np.ones(3), _cliff, budget=600, seeds=good[:1], evaluator=evaluator),
        settings, np.random.default_rng(5),
    )
    assert not with_fallback.info["fell_back"]
    assert np.array_equal(with_fallback.x, alone.x)
    assert [h.best_quality for h in with_fallback.history] == [h.best_quality for h in alone.history]


def test_cmaes_tries_its_fallback_seeds_in_order_until_one_finds_a_feasible_grasp():
    from types import SimpleNamespace

    settings = OptimizerConfig(method="cmaes", max_evaluations=900, swarm_size=10,
                               fallback_after=200)
    calls = []

    def f(X):
        calls.append(np.array(X))
        return _cliff(X)

    evaluator = SimpleNamespace(floor=0.0)
    # two hopeless starts, then a feasible one, then one never reached
    seeds = np.array([[-0.8, 0.0, 0.0], [-0.6, 0.5, 0.0], [0.6, 0.1, 0.1], [0.9, -0.9, 0.9]])
    problem = BoxProblem(-np.ones(3), np.ones(3), f, budget=900, seeds=seeds, evaluator=evaluator)
    result = run_method(problem, settings, np.random.default_rng(5))
    assert result.info["fallbacks_used"] == 2 and result.quality > 0.9
    assert result.evaluations == 900
    spent = np.cumsum([0] + [len(X) for X in calls])[:-1]
    for used, (start, end) in enumerate([(0, 200), (200, 400)]):
        inside = np.vstack([X for X, n in zip(calls, spent, strict=True) if start <= n < end])
        assert np.all(inside[:, 0] < 0.5), f"seed {used + 1} found something feasible"
        first = calls[int(np.argmax(spent >= start))]
        assert np.abs(first - seeds[used]).max() < 0.02 * 2 * 6, f"run {used + 1} not at its seed"
    third = calls[int(np.argmax(spent >= 400))]
    assert np.abs(third - seeds[2]).max() < 0.02 * 2 * 6  # the feasible seed's run
    later = np.vstack([X for X, n in zip(calls, spent, strict=True) if n >= 600])
    assert np.abs(later - seeds[3]).max(axis=1).min() > 0.2  # the last seed never started

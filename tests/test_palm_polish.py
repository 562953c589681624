"""The palm polish (pinograsp/methods/palm_polish.py): the last evaluations of a cmaes run move
the best grasp's palm pose alone, its contacts kept, on a problem whose optimum is known."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from pinograsp.config import OptimizerConfig
from pinograsp.methods import BoxProblem, run_method

N = 10  # 4 "contact" entries, then the 6 of the palm (the candidate vector's last six)
PALM_OPTIMUM = np.array([0.3, -0.2, 0.1, 0.4, -0.4, 0.2])


def _objective(X):
    """Feasible (>= 0) everywhere; the contacts' term is steep, the palm's one tenth of it."""
    X = np.atleast_2d(X)
    return 2.0 - np.sum((X[:, :4] - 0.5) ** 2, axis=1) - 0.1 * np.sum(
        (X[:, 4:] - PALM_OPTIMUM) ** 2, axis=1)


def _run(budget, polish, objective, seed=4, floor=0.0):
    calls = []

    def counted(X):
        calls.append(np.array(X))
        return objective(X)

    settings = OptimizerConfig(method="cmaes", max_evaluations=budget, swarm_size=12,
                               cma_sigma=0.05, palm_polish=polish)
    start = np.concatenate([np.full(4, 0.45), np.full(6, -0.6)])
    problem = BoxProblem(-np.ones(N), np.ones(N), counted, budget=budget, seeds=start[None],
                         evaluator=SimpleNamespace(floor=floor))
    return run_method(problem, settings, np.random.default_rng(seed)), calls


def test_the_last_evaluations_move_the_palm_alone_and_only_raise_the_best():
    result, calls = _run(1500, 600, _objective)
    spent = np.cumsum([len(X) for X in calls])
    assert result.evaluations == 1500 == spent[-1]
    polished = np.vstack([X for X, n in zip(calls, spent, strict=True) if n > 900])
    searched = np.vstack([X for X, n in zip(calls, spent, strict=True) if n <= 900])
    assert len(polished) == 600
    best_searched = searched[np.argmax(_objective(searched))]
    assert np.all(polished[:, :4] == best_searched[:4])  # the contacts kept, bit for bit
    info = result.info["palm_polish"]
    assert info["evaluations"] == 600
    assert info["gain"] == pytest.approx(result.quality - _objective(best_searched)[0], abs=1e-12)
    assert info["gain"] > 0 and np.array_equal(result.x[:4], best_searched[:4])
    assert result.quality == pytest.approx(_objective(result.x)[0], abs=1e-12)
    assert np.abs(result.x[4:] - PALM_OPTIMUM).max() < np.abs(best_searched[4:] - PALM_OPTIMUM).max()
    assert [h.evaluations for h in result.history][-1] == 1500
    assert result.quality == np.max(_objective(np.vstack(calls)))  # the best of all it scored
    again, _ = _run(1500, 600, _objective)
    assert np.array_equal(again.x, result.x)


def test_with_nothing_feasible_the_search_goes_on():
    result, calls = _run(900, 300, _objective, floor=10.0)  # every score below the floor
    assert "palm_polish" not in result.info and result.evaluations == 900
    X = np.vstack(calls)
    assert len(np.unique(X[:, :4], axis=0)) > 100  # the contacts kept moving to the end


def test_no_polish_is_the_plain_search():
    with_zero, _ = _run(600, 0, _objective)
    settings = OptimizerConfig(method="cmaes", max_evaluations=600, swarm_size=12, cma_sigma=0.05)
    start = np.concatenate([np.full(4, 0.45), np.full(6, -0.6)])
    plain = run_method(BoxProblem(-np.ones(N), np.ones(N), _objective, budget=600,
                                  seeds=start[None], evaluator=SimpleNamespace(floor=0.0)),
                       settings, np.random.default_rng(4))
    assert np.array_equal(with_zero.x, plain.x) and "palm_polish" not in with_zero.info


def test_a_converged_polish_starts_again_until_its_budget_is_spent():
    """Where the palm does not matter, cma stops on flat fitness after a few generations; the
    polish starts again from the best palm until its evaluations are spent."""
    def contacts_only(X):
        return 2.0 - np.sum((np.atleast_2d(X)[:, :4] - 0.5) ** 2, axis=1)

    result, calls = _run(900, 500, contacts_only)
    assert result.evaluations == 900 == sum(len(X) for X in calls)
    assert result.info["palm_polish"] == {"evaluations": 500, "gain": 0.0}


def test_an_interrupted_polish_keeps_what_it_found():
    seen = []

    def stops_in_the_polish(X):
        seen.append(len(X))
        if sum(seen) > 1200:
            raise KeyboardInterrupt
        return _objective(X)

    result, _ = _run(1500, 600, stops_in_the_polish)
    assert result.status == "interrupted"
    assert 900 < result.evaluations <= 1200 and result.info["palm_polish"]["gain"] > 0

"""The palm repair (pinograsp/methods/palm_repair.py): an infeasible start's palm pose searched
alone, its contacts kept, until the grasp is feasible; then the cmaes search from there."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from pinograsp.config import OptimizerConfig
from pinograsp.methods import BoxProblem, run_method
from pinograsp.methods.palm_repair import REPAIR_POPSIZE, repair_palm

N = 10  # 4 "contact" entries, then the 6 of the palm (the candidate vector's last six)
PALM_REGION = np.array([0.3, -0.2, 0.1, 0.4, -0.4, 0.2])  # feasible within 0.15 of it (max norm)
START = np.concatenate([np.full(4, 0.45), np.full(6, -0.6)])


def _palm_gated(X):
    """Feasible (>= 0) only with the palm near PALM_REGION; infeasible scores graded by the
    palm's distance from it (like the evaluator's violation grading)."""
    X = np.atleast_2d(X)
    outside = np.max(np.abs(X[:, 4:] - PALM_REGION), axis=1) - 0.15
    feasible = 1.0 - np.sum((X[:, :4] - 0.5) ** 2, axis=1)
    return np.where(outside <= 0, feasible, -1.0 - outside)


def _contact_gated(X):
    """Feasible only with the first contact entry above 0.55: no palm pose repairs the start."""
    X = np.atleast_2d(X)
    return np.where(X[:, 0] > 0.55, 1.0 - 0.1 * np.sum((X[:, 4:] - 0.2) ** 2, axis=1),
                    -(0.55 - X[:, 0]) - 1e-3)


def _run(objective, repair, budget=900, seeds=START[None], seed=3):
    calls = []

    def counted(X):
        calls.append(np.array(X))
        return objective(X)

    settings = OptimizerConfig(method="cmaes", max_evaluations=budget, swarm_size=12,
                               cma_sigma=0.02, palm_repair=repair, fallback_after=400)
    problem = BoxProblem(-np.ones(N), np.ones(N), counted, budget=budget, seeds=seeds,
                         evaluator=SimpleNamespace(floor=0.0))
    return run_method(problem, settings, np.random.default_rng(seed)), calls


def _repair_calls(calls):
    """The calls up to and including the first with a feasible candidate."""
    for i, X in enumerate(calls):
        if np.max(_palm_gated(X)) >= 0:
            return calls[: i + 1]
    raise AssertionError("nothing feasible")


def test_an_infeasible_start_is_repaired_by_the_palm_alone_and_the_search_goes_on_from_it():
    result, calls = _run(_palm_gated, 600)
    assert len(calls[0]) == 1 and np.allclose(calls[0][0], START, rtol=0, atol=1e-12)
    repaired = _repair_calls(calls)  # the start scored first, then the palm alone:
    X = np.vstack(repaired)
    assert np.all(X[:, :4] == calls[0][0][:4])  # the contacts kept, bit for bit
    assert all(len(c) <= REPAIR_POPSIZE for c in repaired)
    spent = sum(len(c) for c in repaired)
    assert result.info["palm_repairs"] == [{"evaluations": spent, "feasible": True}]
    assert spent < 600  # it stopped at the first feasible generation
    after = np.vstack(calls[len(repaired):])
    assert len(np.unique(after[:, :4], axis=0)) > 100  # then the contacts move too
    assert result.evaluations == 900 == sum(len(c) for c in calls)
    assert result.quality == np.max(_palm_gated(np.vstack(calls))) > 0.99
    again, _ = _run(_palm_gated, 600)
    assert np.array_equal(again.x, result.x)  # deterministic under the seed


def test_a_feasible_start_costs_one_evaluation_and_no_random_draw():
    feasible_start = START.copy()
    feasible_start[4:] = PALM_REGION
    result, calls = _run(_palm_gated, 600, seeds=feasible_start[None])
    plain, plain_calls = _run(_palm_gated, 0, seeds=feasible_start[None])
    assert len(calls[0]) == 1 and np.allclose(calls[0][0], feasible_start, rtol=0, atol=1e-12)
    assert result.info["palm_repairs"] == [{"evaluations": 1, "feasible": True}]
    for mine, theirs in zip(calls[1:5], plain_calls[:4], strict=True):  # the same search
        assert np.array_equal(mine, theirs)
    assert plain.info["palm_repairs"] == [] and result.evaluations == 900


def test_a_repair_that_cannot_succeed_spends_its_budget_and_the_search_moves_the_contacts():
    result, calls = _run(_contact_gated, 300, budget=1500)
    assert result.info["palm_repairs"] == [{"evaluations": 300, "feasible": False}]
    spent = np.cumsum([len(c) for c in calls])
    repair = np.vstack([c for c, n in zip(calls, spent, strict=True) if n <= 300])
    assert len(repair) == 300 and np.all(repair[:, :4] == calls[0][0][:4])
    assert result.quality >= 0 and result.x[0] > 0.55


def test_every_fallback_seed_is_repaired_before_its_search():
    first, second = START.copy(), START.copy()
    first[:4] = -0.8  # far from feasible: not reached in the 400 evaluations before the fallback
    second[:4] = 0.9  # contacts feasible at any palm

    def flat_gated(X):  # feasible with every contact entry above 0.55; graded away from it
        X = np.atleast_2d(X)
        return np.where(X[:, :4].min(axis=1) > 0.55, 1.0, -1.0 - 1e-3 * np.sum(X[:, :4] ** 2, 1))

    result, calls = _run(flat_gated, 200, budget=900, seeds=np.stack([first, second]))
    assert result.info["fallbacks_used"] == 1
    spent = np.cumsum([len(c) for c in calls])
    k = next(i for i, c in enumerate(calls) if len(c) == 1 and c[0, 0] == pytest.approx(0.9))
    assert np.all(flat_gated(np.vstack(calls[:k])) < 0)
    assert 600 <= spent[k - 1] < 612  # the first search had its 400, the repair's 200 aside
    assert result.info["palm_repairs"][0] == {"evaluations": 200, "feasible": False}
    assert result.info["palm_repairs"][1]["feasible"] and result.quality >= 0


def test_no_repair_is_the_plain_search():
    with_zero, calls = _run(_palm_gated, 0)
    settings = OptimizerConfig(method="cmaes", max_evaluations=900, swarm_size=12,
                               cma_sigma=0.02, fallback_after=400)
    plain = run_method(BoxProblem(-np.ones(N), np.ones(N), _palm_gated, budget=900,
                                  seeds=START[None], evaluator=SimpleNamespace(floor=0.0)),
                       settings, np.random.default_rng(3))
    assert np.array_equal(with_zero.x, plain.x) and with_zero.info["palm_repairs"] == []
    assert len(calls[0]) == 12  # no lone start scored first


def test_repair_palm_restarts_a_converged_cma_and_keeps_to_its_budget():
    """Where the palm does not matter at all, cma stops on flat fitness within a few
    generations; the repair starts again until its budget is spent."""
    scored = []

    def flat(U):
        scored.append(len(U))
        return np.full(len(U), -1.0)

    u = np.full(N, 0.5)
    best, q, spent = repair_palm(flat, u, 250, 0.0, np.random.default_rng(0))
    assert spent == 250 == sum(scored) and scored[0] == 1
    assert q == -1.0 and np.array_equal(best, u)
    assert repair_palm(flat, u, 0, 0.0, np.random.default_rng(0))[2] == 0


@pytest.mark.parametrize("budget", [1, 13])
def test_repair_palm_counts_the_start_against_its_budget(budget):
    seen = []

    def infeasible(U):
        seen.append(len(U))
        return -np.ones(len(U))

    _, _, spent = repair_palm(infeasible, np.full(N, 0.5), budget, 0.0, np.random.default_rng(1))
    assert spent == budget == sum(seen)


def test_a_fallback_search_starts_where_its_repair_ended_even_below_the_best_so_far():
    """Two seeds nothing repairs; the first's palm is the best possible, so nothing the second's
    repair finds beats it, yet the second search starts from the repair's best point."""

    def graded(X):  # never feasible; graded by the palm's distance from 0.2
        return -1.0 - 0.1 * np.sum((np.atleast_2d(X)[:, 4:] - 0.2) ** 2, axis=1)

    first, second = START.copy(), START.copy()
    first[4:] = 0.2
    second[0] = -0.7
    result, calls = _run(graded, 200, budget=900, seeds=np.stack([first, second]))
    assert result.info["fallbacks_used"] == 1 and result.quality == pytest.approx(-1.0)
    start = next(i for i, c in enumerate(calls) if len(c) == 1 and c[0, 0] == pytest.approx(-0.7))
    spent = 0
    for end in range(start, len(calls)):
        spent += len(calls[end])
        if spent == 200:
            break
    repair = np.vstack(calls[start: end + 1])
    assert np.all(repair[:, :4] == calls[start][0, :4])
    repaired = repair[np.argmax(graded(repair))]
    assert graded(repaired)[0] > graded(calls[start])[0] + 0.05  # the repair moved the palm
    search = calls[end + 1]  # the second search's first generation, around the repaired point
    assert np.abs(search.mean(axis=0)[4:] - repaired[4:]).max() < 0.1


def _chain_objective(X):
    """Feasible with the first entry positive and the palm near PALM_REGION (Q 0.5 + 0.5 x_1);
    with the first entry negative no palm helps."""
    X = np.atleast_2d(X)
    outside = np.max(np.abs(X[:, 4:] - PALM_REGION), axis=1) - 0.15
    feasible = (X[:, 0] > 0) & (outside <= 0)
    infeasible = -1.0 - np.maximum(outside, 0) - (X[:, 0] < 0) + 0.1 * X[:, 1]
    return np.where(feasible, 0.5 + 0.5 * X[:, 1], infeasible)


def _chain(*rows):
    seeds = np.tile(START, (len(rows), 1))
    for seed, (x0, x1, palm_in_region) in zip(seeds, rows, strict=True):
        seed[0], seed[1] = x0, x1
        if palm_in_region:
            seed[4:] = PALM_REGION
    return seeds


def _run_all(seeds, repair_all, budget=900):
    calls = []

    def counted(X):
        calls.append(np.array(X))
        return _chain_objective(X)

    settings = OptimizerConfig(method="cmaes", max_evaluations=budget, swarm_size=12,
                               cma_sigma=0.01, palm_repair=300, palm_repair_all=repair_all,
                               fallback_after=200)
    problem = BoxProblem(-np.ones(N), np.ones(N), counted, budget=budget, seeds=seeds,
                         evaluator=SimpleNamespace(floor=0.0))
    return run_method(problem, settings, np.random.default_rng(5)), calls


def test_repair_all_starts_from_the_best_repaired_alternative():
    # the start no palm repairs, two alternatives the repair makes feasible (Q 0.8 and 0.95),
    # the approach seed (feasible, Q 0.1) last
    seeds = _chain((-0.5, 0.0, False), (0.5, 0.6, False), (0.5, 0.9, False), (0.5, -0.8, True))
    result, calls = _run_all(seeds, True)
    repairs = result.info["palm_repairs"]
    assert [r["feasible"] for r in repairs] == [False, True, True]  # the approach seed not raced
    assert repairs[0]["evaluations"] == 300 and result.info["fallbacks_used"] == 0
    spent = np.cumsum([len(c) for c in calls])
    raced = sum(r["evaluations"] for r in repairs)
    search = next(c for c, n in zip(calls, spent, strict=True) if n > raced)
    assert np.allclose(search[:, 1], 0.9, atol=0.05)  # around the best repaired alternative
    assert result.quality >= 0.95 - 1e-3
    plain, _ = _run_all(seeds, False)  # without: the search from the start, then fallbacks
    assert len(plain.info["palm_repairs"]) == 1 + plain.info["fallbacks_used"]
    assert plain.info["palm_repairs"][0] == repairs[0]


def test_repair_all_with_nothing_repaired_falls_back_without_repairing_again():
    # the repaired alternative scores better than anything the start's repair finds, yet the
    # search starts from the start's repaired point, and falls back to the alternative's
    seeds = _chain((-0.5, 0.0, False), (-0.5, 0.3, False), (0.5, -0.8, True))
    result, calls = _run_all(seeds, True, budget=1500)
    repairs = result.info["palm_repairs"]
    assert [r["feasible"] for r in repairs] == [False, False]  # each alternative repaired once
    begins = np.cumsum([0] + [len(c) for c in calls[:-1]])  # evaluations before each call
    first = next(c for c, n in zip(calls, begins, strict=True) if n >= 600)
    assert np.allclose(first.mean(axis=0)[:2], [-0.5, 0.0], atol=0.03)
    fallen = next(c for c, n in zip(calls, begins, strict=True) if n >= 800)
    assert np.allclose(fallen.mean(axis=0)[:2], [-0.5, 0.3], atol=0.03)
    assert np.all(np.abs(fallen[:, 4:] - PALM_REGION) < 0.3)  # its repaired palm, not -0.6
    assert result.info["fallbacks_used"] == 2  # the alternative, then the approach seed
    assert result.quality >= 0.5 + 0.5 * -0.8 - 1e-9

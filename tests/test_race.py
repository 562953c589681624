"""Races of CMA-ES searches (pinograsp.methods.race): cmaes with a rival start."""

import numpy as np
import pytest

from pinograsp.config import OptimizerConfig
from pinograsp.errors import PinograspError
from pinograsp.methods import BoxProblem, run_method

LOW, HIGH = np.array([-0.5, -0.5]), np.array([0.5, 0.5])


def two_peaks(X):
    """A low peak (0.5) at LOW and a high one (1.0) at HIGH, each a narrow bowl: a search
    with a small step stays in the basin it starts in."""
    X = np.atleast_2d(X)
    low = 0.5 - 20 * np.sum((X - LOW) ** 2, axis=1)
    high = 1.0 - 20 * np.sum((X - HIGH) ** 2, axis=1)
    return np.maximum(low, high)


SETTINGS = OptimizerConfig(method="cmaes", max_evaluations=1000, swarm_size=10, cma_sigma=0.02,
                           race_share=0.6)


def _race(start, rival, seed=0, objective=two_peaks, budget=1000):
    calls = []

    def f(X):
        calls.append(len(X))
        return objective(X)

    problem = BoxProblem(-np.ones(2), np.ones(2), f, budget=budget, seeds=np.array([start]),
                         rival=np.array(rival))
    return run_method(problem, SETTINGS, np.random.default_rng(seed)), calls


@pytest.mark.parametrize("start, rival, leader", [(LOW + 0.05, HIGH + 0.05, 1),
                                                  (HIGH + 0.05, LOW + 0.05, 0)])
def test_the_better_search_after_its_share_gets_the_rest_of_the_budget(start, rival, leader):
    r, calls = _race(start, rival)
    share = int(0.6 * 1000) // 2
    race = r.info["race"]
    assert race["leader"] == leader
    assert race["search_evaluations"][1 - leader] == share  # the loser stops at its share
    assert race["search_evaluations"][leader] == 1000 - share
    assert sum(calls) == r.evaluations == 1000  # every evaluation of both counted, no more
    assert race["first_phase_best"][leader] > race["first_phase_best"][1 - leader]
    np.testing.assert_allclose(r.x, HIGH, atol=1e-3)  # the high peak, whichever start had it
    assert r.quality == pytest.approx(two_peaks(r.x)[0]) and r.method == "cmaes"
    evaluations = [h.evaluations for h in r.history]
    best = [h.best_quality for h in r.history]
    assert evaluations[-1] == 1000 and all(np.diff(evaluations) > 0)
    assert all(a <= b for a, b in zip(best, best[1:], strict=False))


def test_the_race_is_deterministic_under_a_seed_and_starts_at_both_starts():
    a, _ = _race(LOW + 0.05, HIGH + 0.05, seed=4)
    b, _ = _race(LOW + 0.05, HIGH + 0.05, seed=4)
    c, _ = _race(LOW + 0.05, HIGH + 0.05, seed=5)
    def path(r):
        return [(h.evaluations, h.best_quality) for h in r.history]

    assert np.array_equal(a.x, b.x) and path(a) == path(b)
    assert path(a) != path(c)
    firsts = []

    def record(X):
        firsts.append(np.array(X))
        return two_peaks(X)

    _race(LOW + 0.05, HIGH + 0.05, objective=record)
    share = int(0.6 * 1000) // 2
    spent = np.cumsum([len(X) for X in firsts])
    rival_first = firsts[int(np.argmax(spent > share))]  # the rival's first generation
    assert np.abs(firsts[0] - (LOW + 0.05)).max() < 0.02 * 2 * 6
    assert np.abs(rival_first - (HIGH + 0.05)).max() < 0.02 * 2 * 6


def test_a_tie_keeps_the_seeds_search():
    flat = lambda X: np.zeros(len(np.atleast_2d(X)))  # noqa: E731
    r, _ = _race(LOW, HIGH, objective=flat)
    assert r.info["race"]["leader"] == 0


def test_ctrl_c_in_the_race_returns_the_best_so_far():
    calls = []

    def f(X):
        calls.append(1)
        if len(calls) == 40:  # in the rival's share (30 generations of 10 are the first's)
            raise KeyboardInterrupt
        return two_peaks(X)

    problem = BoxProblem(-np.ones(2), np.ones(2), f, budget=1000, seeds=np.array([LOW]),
                         rival=np.array(HIGH))
    r = run_method(problem, SETTINGS, np.random.default_rng(0))
    assert r.status == "interrupted" and r.evaluations == 390 and r.info["race"]["leader"] is None
    assert r.quality == pytest.approx(two_peaks(r.x)[0]) and r.quality > 0.9  # the rival's best


def test_a_rival_with_palm_polish_is_refused():
    settings = OptimizerConfig(method="cmaes", max_evaluations=1000, swarm_size=10,
                               palm_polish=100)
    problem = BoxProblem(-np.ones(2), np.ones(2), two_peaks, budget=1000,
                         seeds=np.array([LOW]), rival=np.array(HIGH))
    with pytest.raises(PinograspError, match="rival start and optimizer.palm_polish"):
        run_method(problem, settings, np.random.default_rng(0))


def test_every_rival_gets_an_equal_share_and_the_best_gets_the_rest():
    """Two rivals ((2, n), seed_grasp.rival_sets): three searches of int(0.6 * 1000) // 3
    evaluations each, then the best (the second rival's, on the high peak) to the end."""
    calls = []

    def f(X):
        calls.append(len(X))
        return two_peaks(X)

    problem = BoxProblem(-np.ones(2), np.ones(2), f, budget=1000, seeds=np.array([LOW + 0.05]),
                         rival=np.array([LOW - 0.05, HIGH + 0.05]))
    r = run_method(problem, SETTINGS, np.random.default_rng(0))
    race = r.info["race"]
    share = int(0.6 * 1000) // 3
    assert race["leader"] == 2 and len(race["first_phase_best"]) == 3
    assert race["search_evaluations"] == [share, share, 1000 - 2 * share]
    assert sum(calls) == r.evaluations == 1000
    np.testing.assert_allclose(r.x, HIGH, atol=1e-3)

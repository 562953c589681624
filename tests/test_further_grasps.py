"""Further distinct grasps searched from the seed stage's other candidates (output.grasp_search)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinograsp.further_grasps as further
from pinograsp.archive import DistinctArchive
from pinograsp.config import load_run_config
from pinograsp.optimizers import OptimizationResult
from pinograsp.seed import approach_seed_grasp

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
THRESHOLD = DistinctArchive.THRESHOLD


@pytest.fixture(scope="module")
def optimizer():
    config, _ = load_run_config(CONFIGS / "default.yaml", [])
    return config.optimizer


@pytest.fixture(scope="module")
def grasps(box):
    """Four feasible grasps more than the threshold apart: approach seed grasps of four random
    generators (a kept grasp and a pool)."""
    chosen = []
    span = box.upper - box.lower
    for seed in range(12):
        x = approach_seed_grasp(box, np.random.default_rng(seed), 200).x
        if box.evaluate(x).feasible and further.distinct(x, chosen, span, THRESHOLD):
            chosen.append(x)
        if len(chosen) == 4:
            return np.stack(chosen)
    raise AssertionError("too few distinct feasible approach seed grasps for the tests")


def test_the_searches_bring_the_kept_grasps_to_k_feasible_distinct_and_deterministic(
    box, optimizer, grasps
):
    kept, pool = [grasps[0]], grasps[1:]
    result = further.searched_grasps(box, optimizer, pool, kept, 3, 84, seed=7,
                                     threshold=THRESHOLD)
    found = result.grasps
    assert len(found) == 2 and len(kept) == 1  # the caller's list is left as it was
    assert (result.searches, result.evaluations) == (2, 168)
    span = box.upper - box.lower
    xs = [grasps[0]]
    for g in found:
        assert g.evaluations == 84
        assert box.evaluate(g.x).feasible
        assert further.distinct(g.x, xs, span, THRESHOLD)
        xs.append(g.x)
    assert [g.start for g in found] == [0, 1]  # pool rows in order
    again = further.searched_grasps(box, optimizer, pool, kept, 3, 84, seed=7,
                                    threshold=THRESHOLD).grasps
    assert all(np.array_equal(a.x, b.x) for a, b in zip(found, again, strict=True))
    other = further.searched_grasps(box, optimizer, pool, kept, 3, 84, seed=8,
                                    threshold=THRESHOLD).grasps
    assert not np.array_equal(found[0].x, other[0].x)  # the run's seed draws the searches


def test_nothing_is_searched_without_a_pool_or_a_budget_or_once_k_are_kept(box, optimizer, grasps):
    kept, none = [grasps[0]], further.FurtherGrasps([], 0, 0)
    assert further.searched_grasps(box, optimizer, None, kept, 3, 84, 0, THRESHOLD) == none
    assert further.searched_grasps(box, optimizer, grasps[1:], kept, 3, 0, 0, THRESHOLD) == none
    assert further.searched_grasps(box, optimizer, grasps[1:], kept, 1, 84, 0, THRESHOLD) == none


def test_a_start_near_a_kept_grasp_is_skipped_and_a_result_not_distinct_or_infeasible_is_not_kept(
    box, optimizer, grasps, monkeypatch
):
    """Pool row 0 lies within the threshold of the kept grasp (not searched); the search from
    row 1 returns the kept grasp itself and the one from row 2 an infeasible candidate (neither
    kept); row 3's result is kept."""
    kept = [grasps[0]]
    span = box.upper - box.lower
    near = grasps[0] + 0.5 * THRESHOLD * span
    infeasible = box.lower.copy()
    assert not box.evaluate(infeasible).feasible
    pool = np.stack([near, grasps[1], grasps[2], grasps[3]])
    returned = {1: grasps[0], 2: infeasible, 3: grasps[3]}
    started = []

    def fake_run(problem, settings, rng):
        i = next(i for i in range(len(pool)) if np.array_equal(problem.seeds[0], pool[i]))
        started.append(i)
        assert settings.max_evaluations == 84 and settings.palm_polish == 0
        return OptimizationResult(x=returned[i], quality=0.0, evaluations=84, wall_time_s=0.0,
                                  status="completed", history=[], method="cmaes")

    monkeypatch.setattr(further, "run_method", fake_run)
    polished = optimizer.model_copy(update={"palm_polish": 500})  # the search runs without it
    result = further.searched_grasps(box, polished, pool, kept, 3, 84, 0, THRESHOLD)
    found = result.grasps
    assert started == [1, 2, 3] and (result.searches, result.evaluations) == (3, 252)
    assert [g.start for g in found] == [3] and np.array_equal(found[0].x, grasps[3])


def test_at_most_twice_as_many_searches_as_grasps_missing(box, optimizer, grasps, monkeypatch):
    """Every search ends infeasible: two grasps missing, four searches, then it stops."""
    infeasible = box.lower.copy()
    started = []

    def fake_run(problem, settings, rng):
        started.append(problem.seeds[0])
        return OptimizationResult(x=infeasible, quality=-1.0, evaluations=84, wall_time_s=0.0,
                                  status="completed", history=[], method="cmaes")

    monkeypatch.setattr(further, "run_method", fake_run)
    pool = np.concatenate([grasps[1:], grasps[1:] + 0.1 * (box.upper - box.lower)])
    result = further.searched_grasps(box, optimizer, pool, [grasps[0]], 3, 84, 0, THRESHOLD)
    assert result == further.FurtherGrasps([], 4, 4 * 84)
    assert len(started) == 2 * further.TRIES_PER_GRASP == 4

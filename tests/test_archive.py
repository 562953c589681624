"""The archive of the best distinct feasible candidates."""

from __future__ import annotations

import numpy as np

from pinograsp.archive import DistinctArchive, distinct


def test_keeps_the_best_distinct_feasible_candidates():
    a = DistinctArchive(np.zeros(2), np.ones(2), size=2, threshold=0.1)
    X = np.array([[0.5, 0.5], [0.55, 0.5], [0.9, 0.9], [0.1, 0.1], [0.2, 0.9]])
    q = np.array([1.0, 2.0, 0.5, 3.0, 9.0])
    feasible = np.array([True, True, True, True, False])
    a.update(X, q, feasible)
    best = a.best()
    # [0.55, 0.5] replaced its near neighbour [0.5, 0.5]; the infeasible 9.0 is not kept;
    # of the three distinct ones the two best remain, best first
    assert [b[1] for b in best] == [3.0, 2.0]
    assert np.allclose(best[1][0], [0.55, 0.5])
    a.update(np.array([[0.12, 0.1]]), np.array([4.0]), np.array([True]))
    assert [b[1] for b in a.best()] == [4.0, 2.0] and np.allclose(a.best()[0][0], [0.12, 0.1])
    # entries stay pairwise distinct
    xs = np.array([b[0] for b in a.best()])
    assert np.abs(xs[0] - xs[1]).max() > 0.1


def test_distinct_is_more_than_the_threshold_of_the_box_in_some_coordinate():
    span = np.array([1.0, 10.0])
    kept = [np.zeros(2)]
    assert not distinct(np.array([0.02, 0.2]), kept, span, 0.02)  # on the threshold
    assert distinct(np.array([0.021, 0.0]), kept, span, 0.02)
    assert distinct(np.array([0.0, 0.21]), kept, span, 0.02)
    assert distinct(np.array([5.0, 5.0]), [], span, 0.02)

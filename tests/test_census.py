"""The census start: nearest-point contacts of the mid-range fingertips, the best hand-free epsilon."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_close
from scipy.spatial.transform import Rotation

from pinograsp.census import census_start
from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.quality import ferrari_canny
from pinograsp.seed import approach_seed_grasp, census_seed_grasp


def _by_hand(ev, seed: int, poses: int, removed_face: int | None = None):
    """The census written out pose by pose (scipy's qhull epsilon, one pose at a time):
    (the best epsilon, its (t, R, contact points), the number of candidate poses)."""
    hand, obj = ev.hand, ev.object
    tips = hand.tip_jacobians(hand.neutral()[None])[0][0]
    rng = np.random.default_rng(seed)
    R = Rotation.random(poses, random_state=rng).as_matrix()
    t = -R @ tips.mean(axis=0) + rng.uniform(-0.5, 0.5, (poses, 3)) * obj.max_radius
    best, candidates = (-1.0, None), 0
    for k in range(poses):
        surface, _ = obj.closest_points(t[k] + tips @ R[k].T)
        if obj.signed_distance(t[k][None])[0] < 0 or np.any(surface.faces == removed_face):
            continue
        candidates += 1
        eps = ferrari_canny(surface.points, surface.normals, 0.4, 8, None)  # own radius
        if eps > best[0]:
            best = (eps, (t[k], R[k], surface.points))
    return (*best, candidates)


def test_the_start_is_the_best_hand_free_grasp_of_its_poses(box):
    start = census_start(box, np.random.default_rng(3), 200)
    eps, (t, R, points), candidates = _by_hand(box, 3, 200)
    assert start.poses == 200 and start.candidates == candidates
    assert start.epsilon == pytest.approx(eps, abs=1e-9)
    surface, positions, rotations = box.decode(start.x[None])
    assert_close(positions[0], t, 1e-12, "the chosen pose's palm position")
    assert_close(rotations[0], R, 1e-9, "the chosen pose's palm rotation")
    assert_close(surface.points, points, 1e-9, "contacts: the points nearest the fingertips")
    assert np.all(start.x >= box.lower) and np.all(start.x <= box.upper)


def test_the_census_is_deterministic_and_its_filters_hold(box):
    a = census_start(box, np.random.default_rng(5), 200)
    b = census_start(box, np.random.default_rng(5), 200)
    assert np.array_equal(a.x, b.x) and a.epsilon == b.epsilon and a.epsilon > 0
    assert census_start(box, np.random.default_rng(5), 200, max_palm_offset=1e-9) is None
    bounded = census_start(box, np.random.default_rng(5), 200, max_palm_offset=0.01)
    assert bounded is not None and bounded.candidates < a.candidates
    from pinograsp.methods.coordinates import GraspCentredCoordinates

    z = GraspCentredCoordinates(box, 1.0).coordinates(bounded.x[None])[0]
    assert np.abs(z[-6:-3]).max() <= 0.01 + 1e-12


def test_a_palm_inside_the_object_is_no_candidate(dlr):
    obj = load_object("parallelepiped", scale=4.0)  # as large as the hand: palms land inside
    ev = GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted"))
    try:
        start = census_start(ev, np.random.default_rng(1), 100)
        eps, _, candidates = _by_hand(ev, 1, 100)
        assert start.candidates == candidates < 100
        assert start.epsilon == pytest.approx(eps, abs=1e-9)
    finally:
        ev.close()


def test_a_disc_chart_start_keeps_off_the_removed_face(dlr):
    obj = load_object("parallelepiped")
    chart = make_chart("disc", obj)
    ev = GraspEvaluator(dlr, obj, chart, Objective("weighted"))
    try:
        start = census_start(ev, np.random.default_rng(0), 300)
        surface, _, _ = ev.decode(start.x[None])
        assert not np.any(surface.faces == chart.removed_face)
        _, _, candidates = _by_hand(ev, 0, 300, chart.removed_face)
        _, _, outside = _by_hand(ev, 0, 300)
        assert start.candidates == candidates < outside  # poses touching it are not candidates
    finally:
        ev.close()


def test_the_census_seed_carries_the_approach_seed_as_its_fallback(box):
    seed = census_seed_grasp(box, np.random.default_rng(2), max_poses=600, census_poses=300)
    approach = approach_seed_grasp(box, np.random.default_rng(2), 600)
    assert np.array_equal(seed.fallback, approach.x)
    assert seed.evaluations == approach.evaluations + 1
    assert seed.result.quality == box.evaluate(seed.x).quality
    assert not np.array_equal(seed.x, approach.x)

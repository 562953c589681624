"""Shared fixtures and tolerance helpers."""

from __future__ import annotations

import numpy as np
import pytest

import pinograsp as pg


def assert_close(actual, expected, atol: float, what: str = "") -> None:
    """Elementwise |actual - expected| <= atol, with the worst error in the message."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    err = np.abs(actual - expected).max() if actual.size else 0.0
    assert err <= atol, f"{what}: max error {err:.3e} > {atol:.1e}"


@pytest.fixture(scope="session")
def dlr():
    return pg.load_hand("dlr_hit2")


@pytest.fixture(scope="session")
def allegro_right():
    return pg.load_hand("allegro_right")


@pytest.fixture(scope="session")
def allegro_left():
    return pg.load_hand("allegro_left")


# the session-16 palm fits (no brief fits, no fingertip samples) for default-configuration runs
# whose test is about the search, not the start: each keeps the start it was written with
SESSION16_FITS = ["seed_grasp.fit_prefits=null", "seed_grasp.fit_tips=false"]
# a small seed stage (a small hand-free search, the session-14 default's 4 assignments with fits
# of 500, the session-16 palm fits) for default-configuration runs whose test is not about the
# contacts-first start (it is most of a short run's time): ``--set`` assignments
QUICK_SEED_STAGE = ["seed_grasp.hand_free_samples=100", "seed_grasp.hand_free_climbs=4",
                    "seed_grasp.hand_free_evaluations=300", "seed_grasp.assignments=4",
                    "seed_grasp.fit_evaluations=500", *SESSION16_FITS]


def contact_set_through(evaluator, points: np.ndarray):
    """The hand-free contact set (:class:`pinograsp.hand_free.ContactSet`) at the surface points
    nearest ``points`` (F, 3) [m], scored by the evaluator's hand-free epsilon."""
    from pinograsp.hand_free import contact_set_at, hand_free_epsilons

    near, _ = evaluator.object.closest_points(np.asarray(points, float))
    coords = evaluator.chart.inverse(near.points, near.faces)
    return contact_set_at(evaluator, coords, hand_free_epsilons(evaluator, coords.reshape(1, -1))[0])


def disc_evaluator(hand, name: str, point: np.ndarray):
    """The hand's evaluator on a paper object with a disc chart whose removed triangle is the
    one nearest ``point`` (3,) [m] (the weighted objective, the defaults otherwise); and that
    triangle's index."""
    from pinograsp.charts import make_chart
    from pinograsp.evaluation import GraspEvaluator
    from pinograsp.objectives import Objective
    from pinograsp.objects import load_object

    obj = load_object(name)
    near, _ = obj.closest_points(np.asarray(point, float)[None])
    removed = int(near.faces[0])
    chart = make_chart("disc", obj, removed_face=removed)
    return GraspEvaluator(hand, obj, chart, Objective("weighted")), removed


def _paper_evaluator(hand, name: str):
    """The hand's evaluator on a paper object: direction chart, weighted objective, the
    defaults otherwise."""
    from pinograsp.charts import make_chart
    from pinograsp.evaluation import GraspEvaluator
    from pinograsp.objectives import Objective
    from pinograsp.objects import load_object

    obj = load_object(name)
    return GraspEvaluator(hand, obj, make_chart("direction", obj), Objective("weighted"))


@pytest.fixture(scope="module")
def box(dlr):
    """The DLR/HIT II's evaluator on the paper's parallelepiped: direction chart, weighted
    objective, the defaults otherwise (one per test module; a module may define its own
    ``box``, as tests/test_tools_contracted_start.py does)."""
    ev = _paper_evaluator(dlr, "parallelepiped")
    yield ev
    ev.close()


@pytest.fixture(scope="module")
def duck(dlr):
    """The DLR/HIT II's evaluator on the paper's duck, as ``box`` (a module may define its own
    ``duck``)."""
    ev = _paper_evaluator(dlr, "duck")
    yield ev
    ev.close()


@pytest.fixture(scope="session", params=["dlr_hit2", "allegro_right", "allegro_left"])
def any_hand(request):
    return pg.load_hand(request.param)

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

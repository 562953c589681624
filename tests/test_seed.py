"""The approach-and-close seed grasp: the closing motion read off the hand, fingertips that touch,
and a feasible seed in a few hundred evaluations for the DLR/HIT II and the Allegro hand."""

from __future__ import annotations

import numpy as np
import pytest

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.seed import approach_and_close, approach_seed_grasp, closing_motion, find_seed_grasp


@pytest.mark.parametrize("name", ["dlr_hit2", "allegro_right"])
def test_closing_motion_curls_every_finger_and_holds_the_abductions(name, request):
    hand = request.getfixturevalue("dlr" if name == "dlr_hit2" else "allegro_right")
    m = closing_motion(hand)
    open_tips, _ = hand.tip_jacobians(m.q_open[None])
    closed_tips, _ = hand.tip_jacobians(m.q_closed[None])
    # every fingertip ends nearer the palm than it starts: the hand closes
    assert np.all(np.linalg.norm(closed_tips[0], axis=1) < np.linalg.norm(open_tips[0], axis=1))
    moving = m.q_open != m.q_closed
    for f in hand.fingers:
        assert moving[f.q_indices].any()  # each finger has a closing joint
    assert np.all((m.q_open >= hand.lower) & (m.q_open <= hand.upper))
    assert np.all((m.q_closed >= hand.lower) & (m.q_closed <= hand.upper))
    if name == "dlr_hit2":  # the first joint of each DLR finger is its abduction: it holds
        for f in hand.fingers:
            assert not moving[f.q_indices[0]] and moving[f.q_indices[1:]].all()
    assert np.isclose(np.linalg.norm(m.axis_P), 1.0)


@pytest.fixture(scope="module")
def box_evaluator(dlr):
    obj = load_object("parallelepiped")
    ev = GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted"))
    yield ev
    ev.close()


def test_an_approach_puts_every_fingertip_on_the_surface(box_evaluator):
    """Where an approach returns a candidate, its fingertip targets touch the object (the tip
    sphere's centre at distance r), and the palm clears it."""
    ev, obj = box_evaluator, box_evaluator.object
    m = closing_motion(ev.hand)
    rng = np.random.default_rng(0)
    found = 0
    for _ in range(60):
        face = int(rng.integers(len(obj.faces)))
        point = obj.vertices[obj.faces[face]].mean(axis=0)
        x = approach_and_close(ev, m, point, obj.face_normals[face], float(rng.uniform(-3, 3)))
        if x is None:
            continue
        found += 1
        surface, positions, rotations = ev.decode(x)
        centres = surface.points + ev.hand.fingertip_radius * surface.normals
        gaps = obj.signed_distance(centres) - ev.hand.fingertip_radius
        assert np.abs(gaps).max() < 2e-4  # the tip spheres rest on the surface
    assert found >= 5


def test_the_hull_bound_changes_no_approach(box_evaluator, monkeypatch):
    """The approach computes exact distances only where the convex hull's planes cannot
    certify a gap; without that bound (every distance exact) every approach is the same."""
    ev, obj = box_evaluator, box_evaluator.object
    m = closing_motion(ev.hand)
    rng = np.random.default_rng(2)
    cases = []
    for _ in range(40):
        face = int(rng.integers(len(obj.faces)))
        point = obj.vertices[obj.faces[face]].mean(axis=0)
        cases.append((point, obj.face_normals[face], float(rng.uniform(-3, 3))))
    bounded = [approach_and_close(ev, m, *c) for c in cases]
    monkeypatch.setattr(obj, "distance_lower_bound", lambda p: np.full(len(p), -np.inf))
    exact = [approach_and_close(ev, m, *c) for c in cases]
    assert sum(x is not None for x in exact) >= 5
    for a, b in zip(bounded, exact, strict=True):
        assert (a is None and b is None) or np.array_equal(a, b)


def test_approach_seed_is_quick_and_deterministic(box_evaluator):
    spent = []
    for seed in range(3):
        a = approach_seed_grasp(box_evaluator, np.random.default_rng(seed), max_poses=400)
        assert a.result.feasible
        spent.append(a.evaluations)
    assert max(spent) <= 600  # (the random method: thousands; docs/evaluation.md)
    b = approach_seed_grasp(box_evaluator, np.random.default_rng(2), max_poses=400)
    np.testing.assert_array_equal(b.x, approach_seed_grasp(box_evaluator, np.random.default_rng(2), max_poses=400).x)
    with pytest.raises(Exception, match="unknown seed grasp method 'lucky'"):
        find_seed_grasp(box_evaluator, np.random.default_rng(0), method="lucky")


def test_the_allegro_hand_gets_a_seed_grasp(allegro_right):
    """The four-fingered Allegro hand (numeric IK, URDF collision boxes) through the evaluator and
    the seed search (the random method found none in 15 minutes)."""
    obj = load_object("parallelepiped")
    with GraspEvaluator(allegro_right, obj, make_chart("direction", obj), Objective()) as ev:
        seed = approach_seed_grasp(ev, np.random.default_rng(0), max_poses=400)
        assert seed.result.feasible and seed.result.epsilon > 0
        assert seed.evaluations < 2000
        assert len(seed.result.contacts) == 4


def test_a_closing_blocked_by_its_links_is_no_approach():
    """GraspIt!-like closing: a finger that crosses another or pushes a link into the object
    has not closed onto its contact. 300 approaches on the duck: with the check, few returned
    candidates show finger collisions or link penetration once evaluated (the evaluator's IK
    may pick another branch); without it, half of them do."""
    from pinograsp.config import validate_run_config
    from pinograsp.setup import build_setup

    ev = build_setup(validate_run_config({"object": {"name": "duck"}})).evaluator
    obj, motion = ev.object, closing_motion(ev.hand)
    share = {}
    for blocked in (True, False):
        rng = np.random.default_rng(0)
        returned = bad = 0
        for _ in range(300):
            face = int(rng.integers(len(obj.faces)))
            point = obj.vertices[obj.faces[face]].mean(axis=0)
            roll = float(rng.uniform(-3, 3))
            x = approach_and_close(
                ev, motion, point, obj.face_normals[face], roll, blocked_by_links=blocked
            )
            if x is None:
                continue
            returned += 1
            kinds = {v.kind for v in ev.evaluate(np.clip(x, ev.lower, ev.upper)).violations}
            bad += bool(kinds & {"finger_collision", "penetration"})
        share[blocked] = bad / returned
    assert share[True] <= 0.15 and share[False] >= 0.3, share


def test_surface_samples_leave_out_the_faces_the_chart_cannot_hold():
    """surface_samples on a disc chart: no sample on its removed triangle (whose points the
    chart's inverse refuses), so fewer than asked; every other sample's coordinates map back
    to it."""
    from types import SimpleNamespace

    from pinograsp.seed import surface_samples

    obj = load_object("parallelepiped")
    chart = make_chart("disc", obj, removed_face=0)
    n = 20000  # the box has 1,880 triangles of equal area: about 11 samples on the removed one
    coords = surface_samples(SimpleNamespace(object=obj, chart=chart), np.random.default_rng(2), n)
    assert n - 40 < len(coords) < n
    faces = chart.map(coords).faces
    assert not np.any(faces == 0) and np.all(chart.holds(faces))


def test_an_approach_touching_a_disc_charts_removed_face_is_no_approach(box_evaluator, dlr):
    """The same approach on a disc chart whose removed triangle one of its fingertips touches
    returns nothing (the chart cannot hold that contact); on a disc that removes a triangle
    none touches it returns the same contacts."""
    from conftest import disc_evaluator

    ev, obj = box_evaluator, box_evaluator.object
    m = closing_motion(ev.hand)
    rng = np.random.default_rng(0)
    for _ in range(60):
        face = int(rng.integers(len(obj.faces)))
        args = (obj.vertices[obj.faces[face]].mean(axis=0), obj.face_normals[face],
                float(rng.uniform(-3, 3)))
        x = approach_and_close(ev, m, *args)
        if x is not None:
            break
    assert x is not None
    touched, _, _ = ev.decode(x)
    for removed_at, expected in ((touched.points[0], None), (-touched.points[0], touched)):
        disc, removed = disc_evaluator(dlr, "parallelepiped", removed_at)
        try:
            assert (removed in touched.faces) == (expected is None)
            y = approach_and_close(disc, m, *args)
            if expected is None:
                assert y is None
            else:
                np.testing.assert_allclose(disc.decode(y)[0].points, touched.points, atol=1e-9)
        finally:
            disc.close()

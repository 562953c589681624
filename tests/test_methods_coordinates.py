"""Grasp-centred palm coordinates (pinograsp/methods/coordinates.py) and CMA-ES searching in them."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_close

from pinograsp.charts import make_chart
from pinograsp.config import OptimizerConfig
from pinograsp.errors import PinograspError
from pinograsp.evaluation import GraspEvaluator
from pinograsp.methods import BoxProblem, run_method
from pinograsp.methods.coordinates import GraspCentredCoordinates, search_coordinates
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.seed import find_seed_grasp
from pinograsp.spatial import PalmPose


@pytest.fixture(scope="module")
def box(dlr):
    obj = load_object("parallelepiped")
    ev = GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted"), threads=1)
    seed = find_seed_grasp(ev, np.random.default_rng(4), max_poses=600)
    yield ev, seed
    ev.close()


def _random_z(coords: GraspCentredCoordinates, rng, n: int, offset: float = 0.02) -> np.ndarray:
    """z vectors inside the box, with palm offsets of at most ``offset`` [m]."""
    lo, hi = coords.lower.copy(), coords.upper.copy()
    lo[-6:-3], hi[-6:-3] = -offset, offset
    lo[-3:], hi[-3:] = -1.0, 1.0  # rotation vectors away from the pi wrap
    return lo + rng.random((n, len(lo))) * (hi - lo)


def _mid_range_tip_centroid(hand, x: np.ndarray, ev) -> np.ndarray:
    """(3,) the hand's mid-range fingertip centroid in the object frame, by forward kinematics
    at the palm pose of candidate x."""
    _, positions, rotations = ev.decode(x)
    palm = PalmPose(positions[0], rotations[0])
    return hand.tip_positions(hand.neutral(), palm).mean(axis=0)


def _target_centroid(ev, x: np.ndarray) -> np.ndarray:
    """(3,) the mean fingertip-centre target p + r n of candidate x's contacts."""
    surface, _, _ = ev.decode(x)
    return (surface.points + ev.hand.fingertip_radius * surface.normals).mean(axis=0)


def test_the_map_is_invertible_and_keeps_contacts_and_rotation(box):
    ev, _ = box
    coords = GraspCentredCoordinates(ev, 0.1)
    Z = _random_z(coords, np.random.default_rng(0), 50)
    X = coords.candidates(Z)
    assert_close(coords.coordinates(X), Z, 1e-12, "z -> x -> z")
    assert np.array_equal(X[:, :-6], Z[:, :-6]) and np.array_equal(X[:, -3:], Z[:, -3:])
    assert not np.allclose(X[:, -6:-3], Z[:, -6:-3])  # the palm position is what changes
    assert coords.lower[-6:-3].tolist() == [-0.1] * 3 and coords.upper[-6:-3].tolist() == [0.1] * 3
    assert np.array_equal(coords.lower[:-6], ev.lower[:-6])


def test_at_zero_offset_the_hand_is_centred_on_its_contacts(box, dlr):
    """d = 0: forward kinematics puts the hand's mid-range fingertip centroid on the centroid of
    the contacts' fingertip targets, whatever the rotation."""
    ev, _ = box
    coords = GraspCentredCoordinates(ev, 0.1)
    Z = _random_z(coords, np.random.default_rng(1), 6)
    Z[:, -6:-3] = 0.0
    for x in coords.candidates(Z):
        assert_close(_mid_range_tip_centroid(dlr, x, ev), _target_centroid(ev, x), 1e-12, "centred")


def test_a_rotation_step_turns_the_hand_about_its_fingertips(box, dlr):
    """Two rotations with the same contacts and offset: in grasp-centred coordinates the hand's
    mid-range fingertip centroid does not move (it is offset d from the contacts' one); in the
    object frame the same step swings it by |R1 m - R2 m|, centimetres for the DLR hand."""
    ev, seed = box
    coords = GraspCentredCoordinates(ev, 0.1)
    z = coords.coordinates(seed.x)[0]
    turned = z.copy()
    turned[-3:] += np.array([0.12, -0.05, 0.08])  # about 8 degrees
    a, b = coords.candidates(np.vstack([z, turned]))
    d = z[-6:-3]
    assert_close(_mid_range_tip_centroid(dlr, a, ev), _target_centroid(ev, a) + d, 1e-12, "a")
    assert_close(_mid_range_tip_centroid(dlr, b, ev), _target_centroid(ev, b) + d, 1e-12, "b")
    in_object_frame = seed.x.copy()
    in_object_frame[-3:] = turned[-3:]
    swing = np.linalg.norm(
        _mid_range_tip_centroid(dlr, in_object_frame, ev) - _mid_range_tip_centroid(dlr, seed.x, ev)
    )
    assert swing > 0.005


def test_the_palm_stays_in_the_candidate_box(box):
    ev, _ = box
    coords = GraspCentredCoordinates(ev, 0.5)
    Z = _random_z(coords, np.random.default_rng(2), 20, offset=0.5)
    Z[0, -6:-3] = 0.5  # beyond the evaluator's palm cube from any centre on the box
    X = coords.candidates(Z)
    assert np.all(X >= ev.lower) and np.all(X <= ev.upper)
    assert np.array_equal(X[0, -6:-3], ev.upper[-6:-3])


def test_the_coordinates_are_chosen_by_the_settings(box):
    ev, _ = box
    problem = BoxProblem(ev.lower, ev.upper, ev.evaluate_batch, budget=100, evaluator=ev)
    assert search_coordinates(problem, OptimizerConfig(method="cmaes")) is None
    chosen = search_coordinates(
        problem, OptimizerConfig(method="cmaes", palm_coordinates="grasp_centre",
                                 palm_offset_range=0.05)
    )
    assert isinstance(chosen, GraspCentredCoordinates) and chosen.upper[-4] == 0.05
    plain = BoxProblem(ev.lower, ev.upper, ev.evaluate_batch, budget=100)
    with pytest.raises(PinograspError, match="need the problem's grasp evaluator"):
        search_coordinates(plain, OptimizerConfig(method="cmaes", palm_coordinates="grasp_centre"))
    with pytest.raises(PinograspError, match="positive"):
        GraspCentredCoordinates(ev, 0.0)


def test_cmaes_in_grasp_centred_coordinates_scores_candidates_of_the_box(box):
    """The search starts at the seed grasp, scores the problem's own candidates (inside its box)
    within the exact budget, returns the best of them, and is deterministic under a seed."""
    ev, seed = box
    seen = []

    def objective(X):
        seen.append(np.array(X))
        return ev.evaluate_batch(X).quality

    settings = OptimizerConfig(method="cmaes", max_evaluations=120, swarm_size=12,
                               palm_coordinates="grasp_centre")
    problem = BoxProblem(ev.lower, ev.upper, objective, budget=120, seeds=seed.x[None],
                         evaluator=ev)
    a = run_method(problem, settings, np.random.default_rng(3))
    X = np.vstack(seen)
    assert len(X) == a.evaluations == 120
    assert np.all(X >= ev.lower) and np.all(X <= ev.upper)
    assert a.quality == pytest.approx(ev.evaluate(a.x).quality, abs=1e-12)
    assert a.quality == ev.evaluate_batch(X).quality.max()  # the best it scored
    assert any(np.array_equal(a.x, x) for x in X)  # a candidate it scored, not its z vector
    assert a.info["palm_coordinates"] == "grasp_centre"
    # the first generation is sigma 0.02 of the z box around the seed grasp: the palm follows
    # the sampled contacts, so its position moves by more than the offset's step alone
    assert np.abs(X[:12, :-6] - seed.x[:-6]).max() < 0.02 * 6 * (ev.upper - ev.lower)[:-6].max()
    seen.clear()
    b = run_method(problem, settings, np.random.default_rng(3))
    assert np.array_equal(a.x, b.x) and a.quality == b.quality
    seen.clear()
    object_frame = run_method(
        problem, settings.model_copy(update={"palm_coordinates": "object"}),
        np.random.default_rng(3),
    )
    assert not np.array_equal(a.x, object_frame.x)


def test_a_start_outside_the_offset_cube_is_refused_with_the_size_it_needs(box):
    """The seed grasp's palm sits about 5 cm from the grasp-centred position: a 1 cm cube
    cannot start the search there, and the error says what to set."""
    ev, seed = box
    coords = GraspCentredCoordinates(ev, 0.1)
    z = coords.coordinates(seed.x)[0]
    d = z[-6:-3]
    assert 0.01 < np.abs(d).max() < 0.1
    coords.require_inside(z)  # inside the default cube: no error
    settings = OptimizerConfig(method="cmaes", max_evaluations=100, swarm_size=10,
                               palm_coordinates="grasp_centre", palm_offset_range=0.01)
    problem = BoxProblem(ev.lower, ev.upper, lambda X: ev.evaluate_batch(X).quality, budget=100,
                         seeds=seed.x[None], evaluator=ev)
    need = f"{np.abs(d).max():.3f}"
    with pytest.raises(PinograspError, match=f"palm_offset_range = 0.01 m; set it to at least {need}"):
        run_method(problem, settings, np.random.default_rng(0))

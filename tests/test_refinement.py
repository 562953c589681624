"""IPOPT refinement: never worse, the surrogate's gradient, the surrogate tracks Q, fallbacks."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from _drum_case import build_drum_case, contact_spacing

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.refinement import GraspRefiner, RefinementSettings
from pinograsp.seed import find_seed_grasp


@pytest.fixture(scope="module")
def setup(dlr):
    obj = load_object("parallelepiped")
    ev = GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted"))
    seed = find_seed_grasp(ev, np.random.default_rng(4), max_poses=600, method="random")
    yield ev, seed, GraspRefiner(ev)
    ev.close()


def test_refinement_never_returns_worse_or_infeasible(setup):
    ev, seed, refiner = setup
    out = refiner.refine(seed.x)
    assert out.result.feasible
    assert out.result.quality >= seed.result.quality
    again = ev.evaluate(out.x)  # the reported grasp is what the exact evaluator says
    assert again.quality == pytest.approx(out.result.quality, rel=1e-12)
    assert out.ipopt_status and out.exact_evaluations >= 2
    assert out.improved  # on this seed grasp IPOPT does find a better one


def test_infeasible_input_is_returned_unchanged(setup):
    ev, seed, refiner = setup
    x = seed.x.copy()
    x[-6] += 0.2  # out of reach
    out = refiner.refine(x)
    assert not out.improved and np.array_equal(out.x, x)
    assert out.ipopt_status == ["skipped: the input grasp is infeasible"]


def test_surrogate_gradient_matches_finite_differences(setup):
    _, seed, refiner = setup
    nlp = refiner.build(seed.result)
    f = nlp.surrogate
    grad = ca.Function("grad", [nlp.z], [ca.gradient(f(nlp.z), nlp.z)])
    z0 = nlp.data.z0
    g = np.asarray(grad(z0)).ravel()
    h = 1e-5  # the facet planes' 6 x 6 solves make the surrogate noisy at 1e-12 (relative 3e-10)
    fd = np.array(
        [(float(f(z0 + h * e)) - float(f(z0 - h * e))) / (2 * h) for e in np.eye(len(z0))]
    )
    np.testing.assert_allclose(g, fd, rtol=1e-4, atol=1e-6 * np.abs(g).max())


def test_surrogate_tracks_exact_quality(setup):
    """Around a grasp, the surrogate and the exact Q rank perturbed feasible grasps alike."""
    _, seed, refiner = setup
    rho, feasible = refiner.tracking(seed.result, samples=200)
    assert feasible >= 30
    assert rho > 0.8, rho  # 0.89 (0.77 with the first formulation's settings)


def test_curved_model_tracks_quality_on_the_duck(dlr):
    obj = load_object("duck")
    with GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted")) as ev:
        seed = find_seed_grasp(ev, np.random.default_rng(5), max_poses=600, method="random")
        curved, _ = GraspRefiner(ev).tracking(seed.result, samples=150)
        plane = RefinementSettings(surface_model="plane")
        flat, _ = GraspRefiner(ev, plane).tracking(seed.result, samples=150)
    assert curved > 0.5 and curved > flat + 0.1, (curved, flat)  # 0.59 against 0.33 here


def test_ipopt_failure_keeps_the_input(setup, monkeypatch):
    ev, seed, refiner = setup

    def broken(*args, **kwargs):
        raise RuntimeError("simulated IPOPT failure")

    monkeypatch.setattr(ca, "nlpsol", broken)
    out = GraspRefiner(ev, RefinementSettings(rounds=2)).refine(seed.x)
    assert not out.improved and out.result.quality == seed.result.quality
    assert out.ipopt_status[0].startswith("error: simulated IPOPT failure")


# ---------------------------------------------------------------- a case with a known optimum
@pytest.fixture(scope="module")
def drum_grasp(tmp_path_factory):
    """Three planar fingers on a drum's side (tests/_drum_case.py): epsilon is largest at equal
    spacing, a kink; it falls by about 1 % for a 1-degree move of any one contact (checked in the
    test on the mesh itself; a grid search over the two free angles on the exact circle finds no
    better spacing)."""
    ev, grasp_at = build_drum_case(tmp_path_factory.mktemp("drum"))
    yield ev, grasp_at
    ev.close()


def test_refinement_reaches_the_symmetric_optimum(drum_grasp):
    ev, grasp_at = drum_grasp
    optimum = ev.evaluate(grasp_at([0.0, 120.0, 240.0]))
    for move in ([1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]):  # the optimum is a kink on the mesh too
        assert ev.evaluate(grasp_at(np.array([0.0, 120.0, 240.0]) + move)).epsilon < (
            0.995 * optimum.epsilon
        )
    start = ev.evaluate(grasp_at([0.0, 100.0, 230.0]))
    assert start.feasible and start.epsilon < 0.85 * optimum.epsilon
    settings = RefinementSettings(rounds=12, palm_step=0.0, rotation_step=0.0)
    out = GraspRefiner(ev, settings).refine(grasp_at([0.0, 100.0, 230.0]))
    assert out.result.feasible
    assert out.result.epsilon >= 0.995 * optimum.epsilon, (out.result.epsilon, out.steps)
    np.testing.assert_allclose(contact_spacing(out.result), 120.0, atol=1.0)


def test_facet_planes_merge_the_joggled_pieces_of_a_symmetric_hull():
    from scipy.spatial import ConvexHull

    from pinograsp.contact import primitive_wrenches
    from pinograsp.quality import epsilon_of_wrenches, facet_member_sets

    th = np.radians([0.0, 120.0, 240.0])  # a degenerate (symmetric, planar) wrench set
    n = np.column_stack([np.cos(th), np.sin(th), np.zeros(3)])
    W = primitive_wrenches(0.04 * n, n, 0.4, 8, 0.04)
    hull = ConvexHull(W, qhull_options="QJ")
    sets = facet_member_sets(W, hull, 10_000)
    assert len(sets) < len(hull.equations)  # qhull's simplices of one facet are merged
    distances = []
    for idx in sets:
        a = np.linalg.lstsq(W[idx], np.ones(len(idx)), rcond=None)[0]
        assert np.abs(W[idx] @ a - 1).max() < 1e-9  # the members are coplanar
        assert (W @ a).max() < 1 + 1e-9  # and the plane supports the hull
        distances.append(1 / np.linalg.norm(a))
    assert min(distances) == pytest.approx(epsilon_of_wrenches(W), rel=1e-9)


def test_epsilon_surrogate_equals_epsilon_at_the_start(setup):
    _, seed, refiner = setup
    nlp = refiner.build(seed.result)
    value = float(nlp.epsilon_surrogate(nlp.data.z0))
    assert value == pytest.approx(seed.result.epsilon, rel=5e-3)  # the soft-min's bias only
    assert value <= seed.result.epsilon * (1 + 1e-9)

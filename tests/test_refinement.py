"""IPOPT refinement: never worse, the surrogate's gradient, the surrogate tracks Q, fallbacks."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.stats import spearmanr

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.objects import load_object
from pinograsp.quality import Objective
from pinograsp.refinement import GraspRefiner, RefinementSettings
from pinograsp.seed import find_seed_grasp


@pytest.fixture(scope="module")
def setup(dlr):
    obj = load_object("parallelepiped")
    ev = GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted"))
    seed = find_seed_grasp(ev, np.random.default_rng(4), max_poses=600)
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
    f = nlp["surrogate"]
    grad = ca.Function("grad", [nlp["z"]], [ca.gradient(f(nlp["z"]), nlp["z"])])
    z0 = nlp["z0"]
    g = np.asarray(grad(z0)).ravel()
    h = 1e-7
    fd = np.array(
        [(float(f(z0 + h * e)) - float(f(z0 - h * e))) / (2 * h) for e in np.eye(len(z0))]
    )
    np.testing.assert_allclose(g, fd, rtol=1e-4, atol=1e-6 * np.abs(g).max())


def test_surrogate_tracks_exact_quality(setup):
    """Around a grasp, the surrogate and the exact Q rank perturbed feasible grasps alike."""
    ev, seed, refiner = setup
    nlp = refiner.build(seed.result)
    rng = np.random.default_rng(0)
    nq = ev.hand.nq
    sur, exact = [], []
    for _ in range(200):
        z = nlp["z0"].copy()
        z[:nq] = np.clip(z[:nq] + rng.normal(scale=0.01, size=nq), ev.hand.lower, ev.hand.upper)
        z = refiner.lift(nlp, z)  # the contacts where these fingertips touch the local surfaces
        x = refiner._candidate(nlp, z)
        r = ev.evaluate(np.clip(x, ev.lower, ev.upper))
        if r.feasible:
            sur.append(float(nlp["surrogate"](z)))
            exact.append(r.quality)
    assert len(sur) >= 30
    rho = spearmanr(sur, exact).statistic
    assert rho > 0.6, rho


def test_ipopt_failure_keeps_the_input(setup, monkeypatch):
    ev, seed, refiner = setup

    def broken(*args, **kwargs):
        raise RuntimeError("simulated IPOPT failure")

    monkeypatch.setattr(ca, "nlpsol", broken)
    out = GraspRefiner(ev, RefinementSettings(rounds=2)).refine(seed.x)
    assert not out.improved and out.result.quality == seed.result.quality
    assert out.ipopt_status[0].startswith("error: simulated IPOPT failure")

"""The expanding polytope's epsilon against analytic answers and against qhull's full hull."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from pinograsp import closest_facet as cf
from pinograsp.charts import make_chart
from pinograsp.contact import primitive_wrenches
from pinograsp.objects import load_object
from pinograsp.quality import epsilon_of_wrenches, force_closure_epsilon


def _plain_hull_epsilon(W: np.ndarray) -> float | None:
    """epsilon from qhull without the joggle (exact facets), or None where qhull refuses."""
    try:
        worst = float(ConvexHull(W).equations[:, -1].max())
    except Exception:
        return None
    return -worst if worst < 0 else 0.0


def test_the_cross_polytope_and_the_cube_have_their_known_epsilon():
    cross = np.vstack([np.eye(6), -np.eye(6)])  # facets at 1 / sqrt(6) from the origin
    cube = np.array(list(itertools.product([-1.0, 1.0], repeat=6)))  # facets at 1
    eps = cf.epsilons(np.stack([cross, cross[::-1] * 2.0]))
    np.testing.assert_allclose(eps, [1 / np.sqrt(6), 2 / np.sqrt(6)], rtol=1e-12)
    assert cf.epsilons(cube[None])[0] == pytest.approx(1.0, rel=1e-12)
    shifted = cube + 0.25  # the nearest facets move 0.25 closer
    assert cf.epsilons(shifted[None])[0] == pytest.approx(0.75, rel=1e-12)
    assert cf.epsilons((cube + 1.5)[None])[0] == 0.0  # the origin outside


def test_the_certificate_holds_and_the_facet_passes_through_its_six_wrenches():
    rng = np.random.default_rng(3)
    W = rng.normal(size=(200, 40, 6))
    status, offsets, normals, verts = cf.closest_facets(W)
    assert (status == cf.CERTIFIED).all()
    scale = np.linalg.norm(W, axis=2).max(axis=1)
    support = np.einsum("bnj,bj->bn", W, normals).max(axis=1) + offsets
    assert (support <= cf.CERTIFICATE_RTOL * scale + 1e-15).all()  # every wrench inside
    on_plane = np.einsum("bkj,bj->bk", np.take_along_axis(W, verts[:, :, None], 1), normals)
    np.testing.assert_allclose(on_plane + offsets[:, None], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, rtol=1e-12)


def _grasp_wrench_sets(name: str, count: int, seed: int) -> np.ndarray:
    obj = load_object(name)
    chart = make_chart("direction", obj)
    rng = np.random.default_rng(seed)
    sets = []
    for _ in range(count):
        s = chart.map(chart.sample(rng, 5))
        sets.append(primitive_wrenches(s.points, s.normals, 0.4, 8, obj.torque_scale))
    return np.array(sets)


@pytest.mark.parametrize("name", ["parallelepiped", "duck"])
def test_grasp_wrench_sets_match_the_full_hull(name):
    """Random five-contact grasps (about half force closure): the same epsilon as qhull's exact
    hull to round-off, as its joggled hull (the reference until now) to the joggle's 1e-9, and the
    same force-closure verdicts."""
    W = _grasp_wrench_sets(name, 600, seed=11)
    eps = cf.epsilons(W)
    joggled = np.array([epsilon_of_wrenches(w) for w in W])
    np.testing.assert_allclose(eps, joggled, rtol=0, atol=1e-9)
    exact = [(e, _plain_hull_epsilon(w)) for e, w in zip(eps[:150], W[:150], strict=True)]
    checked = [(e, x) for e, x in exact if x is not None]
    assert len(checked) > 100
    np.testing.assert_allclose(*zip(*checked, strict=True), rtol=0, atol=1e-13)
    fc_new = [force_closure_epsilon(w) > 0 for w in W]  # the rule, through qhull
    assert 0.2 < np.mean(fc_new) < 0.8  # both kinds are in the sample
    from pinograsp.quality import clears_force_closure

    assert [clears_force_closure(e, w) for e, w in zip(eps, W, strict=True)] == fc_new


def test_degenerate_sets_give_what_the_full_hull_gives():
    rng = np.random.default_rng(5)
    planar = rng.normal(size=(40, 6))
    planar[:, 5] = 0.0  # rank 5: epsilon 0
    flat = rng.normal(size=(40, 6))
    flat[:, 5] = 1.0  # rank 6 but on a hyperplane away from the origin: epsilon 0
    half = np.abs(rng.normal(size=(40, 6)))  # a cone: the origin on the boundary at best
    few = rng.normal(size=(6, 6))  # fewer than 7 wrenches cannot surround the origin
    base = rng.normal(size=(20, 6))
    repeated = np.vstack([base, base, base[:4]])  # duplicated wrenches (two equal contacts)
    for W in (planar, flat, half, few):
        assert cf.epsilons(W[None])[0] == 0.0
        assert force_closure_epsilon(W) == 0.0
    assert cf.epsilons(repeated[None])[0] == pytest.approx(epsilon_of_wrenches(base), abs=1e-9)
    box = load_object("parallelepiped")  # two contacts on each of two opposite faces: coplanar
    p = np.array([[0.0, 0.02, 0.01], [0.0, -0.02, -0.01], [0.05, 0.0, 0.0]])
    p[:2, 0] = box.mesh.bounds[1, 0]
    p[2, 0] = box.mesh.bounds[0, 0]
    n = np.array([[-1.0, 0, 0], [-1.0, 0, 0], [1.0, 0, 0]])
    W = primitive_wrenches(p, n, 0.4, 8, box.torque_scale)
    assert cf.epsilons(W[None])[0] == pytest.approx(epsilon_of_wrenches(W), abs=1e-9)


def test_more_wrenches_than_the_compiled_path_takes_go_to_qhull(monkeypatch):
    from pinograsp import closest_facet_kernel as kernel

    assert cf.MAX_WRENCHES == kernel.MAX_POINTS
    too_many = np.random.default_rng(2).normal(size=(1, kernel.MAX_POINTS + 1, 6))
    status, *_ = cf.closest_facets(too_many)  # refused before any work
    assert (status == cf.FAILED).all()
    monkeypatch.setattr(cf, "MAX_WRENCHES", 40)  # epsilons sends larger sets to qhull
    W = np.random.default_rng(2).normal(size=(2, 56, 6))
    np.testing.assert_allclose(cf.epsilons(W), [epsilon_of_wrenches(w) for w in W], atol=1e-9)


def test_sets_of_more_than_64_wrenches_stay_on_the_compiled_path():
    """Ridges are keyed by their point indices, not by 64-bit masks: 200 wrenches are certified
    and equal qhull's epsilon."""
    W = np.random.default_rng(5).normal(size=(3, 200, 6)) + 0.1
    status, *_ = cf.closest_facets(W)
    assert (status == cf.CERTIFIED).all()
    np.testing.assert_allclose(cf.epsilons(W), [epsilon_of_wrenches(w) for w in W], atol=1e-9)


def test_the_answer_does_not_depend_on_the_number_of_threads():
    W = np.random.default_rng(8).normal(size=(97, 40, 6))
    one = cf.closest_facets(W, threads=1)
    two = cf.closest_facets(W, threads=2)
    for a, b in zip(one, two, strict=True):
        np.testing.assert_array_equal(a, b)


def test_bad_wrench_sets_get_a_clear_error():
    from pinograsp.errors import QualityInputError

    with pytest.raises(QualityInputError, match="shape \\(B, n, 6\\)"):
        cf.epsilons(np.zeros((3, 40, 5)))
    bad = np.random.default_rng(0).normal(size=(2, 40, 6))
    bad[1, 3, 2] = np.nan
    with pytest.raises(QualityInputError, match="NaN or infinity"):
        cf.epsilons(bad)

"""The grasp evaluator and the seed grasp: feasibility, geometry, grading, Jacobians."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import assert_close

from pinograsp.charts import make_chart
from pinograsp.contact_models.point import PointContact
from pinograsp.evaluation import GraspEvaluator, Tolerances
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.quality import ferrari_canny, origin_distance_to_hull
from pinograsp.seed import NoFeasibleGraspError, find_seed_grasp


@pytest.fixture(scope="module")
def box_setup(dlr):
    obj = load_object("parallelepiped")
    ev = GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted"))
    seed = find_seed_grasp(ev, np.random.default_rng(4), max_poses=600)
    yield ev, seed
    ev.close()


def test_seed_grasp_is_feasible_and_geometrically_right(box_setup, dlr):
    ev, seed = box_setup
    r = seed.result
    assert r.feasible and r.epsilon > 0 and np.isfinite(r.condition_number)
    assert r.violations == ()
    points = np.array([c.point for c in r.contacts])
    normals = np.array([c.normal for c in r.contacts])
    assert_close(ev.object.signed_distance(points), np.zeros(5), 1e-9, "contacts on the surface")
    assert np.all(r.q >= dlr.lower) and np.all(r.q <= dlr.upper)
    tips = dlr.tip_positions(r.q, r.palm)
    assert_close(
        tips, points + dlr.fingertip_radius * normals, 1e-9, "fingertips where FK puts them"
    )
    eps = ferrari_canny(points, normals, 0.4, 8, ev.object.max_radius)
    assert r.epsilon == pytest.approx(eps, abs=1e-9)  # qhull's joggle: ~1e-10
    assert r.quality == pytest.approx(r.epsilon + 0.1 / r.condition_number, rel=1e-12)


def test_batch_equals_single_and_stop_early_keeps_feasibility(box_setup):
    ev, seed = box_setup
    rng = np.random.default_rng(1)
    X = seed.x + rng.normal(size=(12, len(seed.x))) * 0.01 * (ev.upper - ev.lower)
    X = np.clip(np.vstack([seed.x, X]), ev.lower, ev.upper)
    batch = ev.evaluate_batch(X)
    single = np.array([ev.evaluate(x).quality for x in X])
    assert_close(batch.quality, single, 1e-12, "batch == single")
    assert np.array_equal(ev.evaluate_batch(X, stop_early=True).feasible, batch.feasible)
    assert batch.feasible[0]


def test_infeasible_scores_below_floor_and_fall_with_violation(box_setup):
    ev, seed = box_setup
    scores = []
    for shift in (0.02, 0.05, 0.1, 0.2):  # move the palm away: the fingers can no longer reach
        x = seed.x.copy()
        x[-6] += shift
        r = ev.evaluate(x)
        assert not r.feasible and r.quality < ev.floor
        assert any(v.kind == "unreachable" for v in r.violations)
        scores.append(r.quality)
    assert all(a > b for a, b in zip(scores, scores[1:], strict=False))


def test_check_unreachable_adds_every_other_check_and_leaves_feasible_scores_alone(box_setup, dlr):
    ev, seed = box_setup
    full = GraspEvaluator(
        dlr, ev.object, ev.chart, Objective("weighted"), tolerances=Tolerances(check_unreachable=True)
    )
    try:
        x = seed.x.copy()
        palm = seed.result.palm
        # the palm 2 cm towards the COM: thumb and index out of reach, links into the object
        x[-6:-3] = palm.position - 0.02 * palm.position / np.linalg.norm(palm.position)
        short, every = ev.evaluate(x), full.evaluate(x)
        assert {v.kind for v in short.violations} == {"unreachable"}
        kinds = {v.kind for v in every.violations}
        assert "unreachable" in kinds and "penetration" in kinds
        reach = [v for v in every.violations if v.kind == "unreachable"]
        assert_close(
            np.array([v.size for v in reach]),
            np.array([v.size for v in short.violations]),
            1e-12,
            "the reach shortfall is the same",
        )
        assert every.quality == pytest.approx(
            ev.floor - 1.0 - 1000.0 * sum(v.size for v in every.violations), rel=1e-12
        )
        assert every.quality < short.quality
        rng = np.random.default_rng(1)
        X = seed.x + rng.normal(size=(40, len(seed.x))) * 0.01 * (ev.upper - ev.lower)
        X = np.clip(np.vstack([seed.x, X]), ev.lower, ev.upper)
        a, b = ev.evaluate_batch(X), full.evaluate_batch(X)
        assert np.array_equal(a.feasible, b.feasible) and a.feasible.sum() >= 1
        assert np.array_equal(a.quality[a.feasible], b.quality[b.feasible])
        assert np.all(b.quality <= a.quality)
    finally:
        full.close()


def test_grade_force_closure_lowers_infeasible_scores_by_the_hull_distance(box_setup, dlr):
    ev, seed = box_setup
    graded = GraspEvaluator(
        dlr, ev.object, ev.chart, Objective("weighted"), tolerances=Tolerances(grade_force_closure=True)
    )
    try:
        rng = np.random.default_rng(1)  # contacts moved far (palm kept): many lose force closure
        X = seed.x + rng.normal(size=(60, len(seed.x))) * 0.1 * (ev.upper - ev.lower)
        X[:, -6:] = seed.x[-6:]
        X = np.clip(np.vstack([seed.x, X]), ev.lower, ev.upper)
        a, b = ev.evaluate_batch(X), graded.evaluate_batch(X)
        surface, _, _ = ev.decode(X)
        W = ev.contact_model.wrenches(surface.points, surface.normals, ev.torque_scale)
        distance = np.array([origin_distance_to_hull(w) for w in W.reshape(len(X), -1, 6)])
        assert np.array_equal(a.feasible, b.feasible) and a.feasible[0]
        assert np.array_equal(a.quality[a.feasible], b.quality[b.feasible])
        infeasible = ~a.feasible
        assert_close(b.quality[infeasible], a.quality[infeasible] - distance[infeasible], 1e-12,
                     "graded = ungraded - the origin's distance to the hull")
    finally:
        graded.close()
    # five frictionless contacts are never force closure: near the seed grasp every candidate
    # that passes the kinematic checks lacks only that, and scores floor - 1 unless graded
    frictionless = PointContact(mu=0.0, num_edges=1)
    plain, graded = (
        GraspEvaluator(dlr, ev.object, ev.chart, Objective("weighted"), contact_model=frictionless,
                       tolerances=Tolerances(grade_force_closure=g))
        for g in (False, True)
    )
    try:
        X = np.clip(seed.x + rng.normal(size=(20, len(seed.x))) * 0.002 * (ev.upper - ev.lower),
                    ev.lower, ev.upper)
        only_fc = [k for k, r in enumerate(plain.evaluate_many(X))
                   if {v.kind for v in r.violations} == {"force_closure"}]
        assert len(only_fc) >= 5
        a, b = plain.evaluate_batch(X[only_fc]), graded.evaluate_batch(X[only_fc])
        assert np.all(a.quality == ev.floor - 1.0)
        surface, _, _ = ev.decode(X[only_fc])
        W = frictionless.wrenches(surface.points, surface.normals, ev.torque_scale)
        distance = np.array([origin_distance_to_hull(w) for w in W.reshape(len(only_fc), -1, 6)])
        assert_close(b.quality, ev.floor - 1.0 - distance, 1e-12, "floor - 1 - the distance")
        assert (distance > 1e-3).sum() >= 3  # apart, where ungraded they all tie
    finally:
        plain.close()
        graded.close()


def test_penetration_is_detected(box_setup):
    ev, seed = box_setup
    x = seed.x.copy()
    palm = seed.result.palm
    # push the palm 3 cm towards the object's COM: links and palm go into the object
    x[-6:-3] = palm.position - 0.03 * palm.position / np.linalg.norm(palm.position)
    r = ev.evaluate(x)
    kinds = {v.kind for v in r.violations}
    assert not r.feasible and kinds & {"penetration", "unreachable", "contact"}


def test_contact_jacobian_matches_finite_differences(box_setup, dlr):
    """H's rows are the velocities of a point fixed on the distal link at the contact."""
    ev, seed = box_setup
    r = seed.result
    q0 = r.q
    model, data = dlr.model, dlr.model.createData()
    J = np.zeros((5, 3, dlr.nq))
    normals_P = np.array([c.normal for c in r.contacts]) @ r.palm.rotation
    ev._check(q0, r.palm.position, r.palm.rotation, np.array([c.normal for c in r.contacts]), J)
    pin.framesForwardKinematics(model, data, q0)
    local = [
        data.oMf[f.tip_frame_id].actInv(
            data.oMf[f.tip_frame_id].translation - dlr.fingertip_radius * n
        )
        for f, n in zip(dlr.fingers, normals_P, strict=True)
    ]

    def contact_points(q):
        pin.framesForwardKinematics(model, data, q)
        return np.array(
            [data.oMf[f.tip_frame_id].act(p) for f, p in zip(dlr.fingers, local, strict=True)]
        )

    h = 1e-6
    fd = np.zeros_like(J)
    for j in range(dlr.nq):
        dq = np.zeros(dlr.nq)
        dq[j] = h
        fd[:, :, j] = (contact_points(q0 + dq) - contact_points(q0 - dq)) / (2 * h)
    assert_close(J, fd, 1e-8, "contact-point Jacobians")


def test_no_grasp_for_an_object_too_large(tmp_path, dlr):
    import trimesh

    path = tmp_path / "crate.stl"
    trimesh.creation.box(extents=(0.4, 0.4, 0.4)).export(path)
    obj = load_object(path)
    with GraspEvaluator(dlr, obj, make_chart("auto", obj)) as ev:
        with pytest.raises(
            NoFeasibleGraspError,
            match="no feasible grasp of crate with dlr_hit2 after 5 palm poses.* too large or too small",
        ):
            find_seed_grasp(ev, np.random.default_rng(0), max_poses=5)


def test_the_epsilon_solvers_give_the_same_evaluations(box_setup, dlr):
    """The expanding polytope (default) against qhull's full hull on candidates around a seed
    grasp (feasible, not force closure, colliding, unreachable): the same verdicts, epsilon and
    quality to the joggle's 1e-9, n_c identical."""
    ev, seed = box_setup
    assert ev.epsilon_solver == "expanding_polytope"
    reference = GraspEvaluator(
        dlr, ev.object, ev.chart, Objective("weighted"), epsilon_solver="qhull"
    )
    rng = np.random.default_rng(0)
    span = ev.upper - ev.lower
    X = np.clip(seed.x + rng.normal(size=(600, ev.n_variables)) * 0.002 * span, ev.lower, ev.upper)
    a, b = ev.evaluate_batch(X), reference.evaluate_batch(X)
    reference.close()
    assert 50 < a.feasible.sum() < 550  # both kinds are in the sample
    np.testing.assert_array_equal(a.feasible, b.feasible)
    np.testing.assert_array_equal(a.condition_number, b.condition_number)
    np.testing.assert_allclose(a.epsilon, b.epsilon, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.quality, b.quality, rtol=0, atol=1e-8)


def test_a_mesh_shape_bounding_radius_is_about_its_own_origin():
    """The broad phases place a shape's bounding sphere at its frame's origin: for a mesh whose
    vertices lie away from that origin the radius must reach the farthest vertex."""
    import coal

    from pinograsp.evaluation import _bounding_radius

    vertices = np.array(
        [[0.1, 0, 0], [0.12, 0, 0], [0.1, 0.02, 0], [0.1, 0, 0.02]], dtype=float
    )  # a small tetrahedron 10 cm from the origin
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(2, 4)
    mesh.addTriangle(vertices[0], vertices[1], vertices[2])
    mesh.addTriangle(vertices[0], vertices[1], vertices[3])
    mesh.endModel()
    assert _bounding_radius(mesh) >= np.linalg.norm(vertices, axis=1).max() - 1e-12


def _random_rotation(rng):
    from scipy.spatial.transform import Rotation

    return Rotation.random(random_state=rng).as_matrix()


def test_capsule_and_sphere_pair_distances_equal_coal():
    """The closed-form pair distances of the finger-collision check against coal, on capsules
    and spheres apart and overlapping, parallel and crossed axes included."""
    import coal

    from pinograsp.evaluation import segment_distances

    rng = np.random.default_rng(4)
    ours, theirs = [], []
    for k in range(600):
        shapes, ends = [], []
        for _ in range(2):
            radius = rng.uniform(0.002, 0.01)
            half = 0.0 if rng.random() < 0.25 else rng.uniform(0.0, 0.03)
            shapes.append(coal.Sphere(radius) if half == 0.0 else coal.Capsule(radius, 2 * half))
            ends.append((radius, half))
        R1, R2 = _random_rotation(rng), _random_rotation(rng)
        if k % 5 == 0:
            R2 = R1  # parallel axes
        t1, t2 = rng.normal(size=3) * 0.012, rng.normal(size=3) * 0.012
        d = coal.distance(
            shapes[0], coal.Transform3s(R1, t1), shapes[1], coal.Transform3s(R2, t2),
            coal.DistanceRequest(), coal.DistanceResult(),
        )
        (r1, h1), (r2, h2) = ends
        a0, a1 = t1 - R1[:, 2] * h1, t1 + R1[:, 2] * h1
        b0, b1 = t2 - R2[:, 2] * h2, t2 + R2[:, 2] * h2
        ours.append(segment_distances(a0[None], a1[None], b0[None], b1[None])[0] - r1 - r2)
        theirs.append(d)
    ours, theirs = np.array(ours), np.array(theirs)
    assert (ours < 0).sum() > 50 and (ours > 0).sum() > 50
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", ["parallelepiped", "duck"])
def test_the_fast_path_equals_the_reference_path(name):
    """The shipped evaluator (compiled closest points, checks, closed-form IK and squeeze
    programme, expanding polytope) and the reference one (coal point queries, the numpy/coal checks, numpy's
    closed form, scipy's linprog, qhull) agree on 252 candidates around the seed grasp: the
    same feasibility and violations (kind and where; sizes to 1e-12 m), epsilon and Q to 1e-9,
    n_c to 1e-9 of itself (``tools/evaluator_equality.py`` runs 10,000)."""
    from pinograsp.config import validate_run_config
    from pinograsp.seed import find_seed_grasp
    from pinograsp.setup import build_setup

    fast = build_setup(validate_run_config({"object": {"name": name}})).evaluator
    ref = build_setup(
        validate_run_config({"object": {"name": name}, "objective": {"epsilon_solver": "qhull"}})
    ).evaluator
    ref.object.closest_point_backend = "coal"
    ref.planner.lp_solver = "scipy"
    ref.check_backend = "python"
    ref.hand.ik_backend = "numpy"
    assert ref.hand is not fast.hand
    # around the approach seed grasp: the best-known grasps sit on the fingers' reach, where
    # nearly every perturbation is unreachable and the squeeze and epsilon are not reached
    x0 = find_seed_grasp(fast, np.random.default_rng(0)).x
    rng = np.random.default_rng(1)
    span = fast.upper - fast.lower
    scales = 10.0 ** rng.uniform(-4, -2, size=(252, 1))
    X = np.clip(x0 + rng.normal(size=(252, len(x0))) * scales * span, fast.lower, fast.upper)
    a, b = fast.evaluate_many(X), ref.evaluate_many(X)
    assert sum(r.feasible for r in a) >= 20  # the squeeze and epsilon are reached
    assert sum(not r.feasible for r in a) >= 20
    for u, v in zip(a, b, strict=True):
        assert u.feasible == v.feasible
        mine = sorted((w.kind, w.where, w.size) for w in u.violations)
        theirs = sorted((w.kind, w.where, w.size) for w in v.violations)
        assert [m[:2] for m in mine] == [t[:2] for t in theirs]
        # sizes to rounding: coal's and the tree's closest points differ by ~1e-17 m
        assert all(abs(m[2] - t[2]) < 1e-12 for m, t in zip(mine, theirs, strict=True))
        assert abs(u.epsilon - v.epsilon) < 1e-9 and abs(u.quality - v.quality) < 1e-9
        assert u.condition_number == pytest.approx(v.condition_number, rel=1e-9)
    fast.close()
    ref.close()


def test_unknown_backends_are_refused():
    from pinograsp.errors import InvalidInputError, PinograspError
    from pinograsp.plan import squeeze_shortfall

    with pytest.raises(PinograspError, match="unknown LP solver 'glpk'; available: highspy, scipy"):
        squeeze_shortfall(None, "glpk")
    obj = load_object("parallelepiped")
    obj.closest_point_backend = "bvh"
    with pytest.raises(InvalidInputError, match="unknown closest-point backend 'bvh'"):
        obj.closest_points(np.zeros((1, 3)))

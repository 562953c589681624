"""The squeeze (forces that balance, inside the cones, resisting the test loads) and the
pre-grasp, on cases computed by hand: a Cartesian two-finger pinch of a sphere."""

from __future__ import annotations

import numpy as np
import pytest
from _sim_hands import cartesian_hand, sphere_object

from pinograsp.contact import grasp_matrix
from pinograsp.plan import (
    GraspPlanner,
    SqueezeSettings,
    contact_jacobians,
    load_responses,
    pyramid_faces,
    validation_wrenches,
)
from pinograsp.spatial import PalmPose

R_OBJ, R_TIP, K = 0.03, 0.01, 2000.0
X = np.array([[1.0, 0, 0], [-1.0, 0, 0]])  # the pinch: contacts at +-x


@pytest.fixture(scope="module")
def pinch(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("plan")
    hand = cartesian_hand(tmp, 0.07 * X, radius=R_TIP)
    obj = sphere_object(tmp, R_OBJ)
    q = ((R_OBJ + R_TIP - 0.07) * X).ravel()
    return hand, obj, q


def _planner(hand, obj, **kw):
    return GraspPlanner(hand, obj, 0.4, np.full(hand.nq, K), SqueezeSettings(**kw))


def test_pinch_squeeze_without_loads_is_the_least_normal_force(pinch):
    hand, obj, q = pinch
    out = _planner(hand, obj, normal_force=2.0, test_force=0.0).squeeze(
        q, PalmPose.identity(), R_OBJ * X, X
    )
    squeeze, forces, torques = out
    # G f = 0 with f_i parallel to p_i forces f = 2 N along each inward normal, nothing else
    assert np.allclose(forces, -2.0 * X, atol=1e-9)
    assert np.allclose(torques, forces.ravel(), atol=1e-9)  # J = I for Cartesian fingers
    assert np.allclose(squeeze - q, forces.ravel() / K, atol=1e-12)


def test_load_responses_of_a_pinch(pinch):
    """Equal springs k I at both contacts: a force w moves the object by -w / (2 k) and each
    contact takes -w / 2."""
    hand, obj, q = pinch
    J = contact_jacobians(hand, q, PalmPose.identity(), X)
    assert np.allclose(J.reshape(6, -1)[:, :6], np.eye(6))
    df, u = load_responses(R_OBJ * X, J, np.full(hand.nq, K), validation_wrenches(9.81))
    for w, d, uk in zip(validation_wrenches(9.81), df, u, strict=True):
        assert np.allclose(d, np.tile(-w[:3] / 2, (2, 1)), atol=1e-9)
        assert np.allclose(uk[:3], -w[:3] / (2 * K), atol=1e-12)
    # a torque about the pinch axis is not restrained by the fingers' stiffness
    torque = np.zeros((1, 6))
    torque[0, 3] = 0.1
    assert load_responses(R_OBJ * X, J, np.full(hand.nq, K), torque) is None


def test_squeeze_resists_the_test_loads_inside_the_cones(pinch):
    """With the loads, f + df stays in the pyramids of mu (1 - margin): a y-push of 9.81 N
    needs 4.905 N of friction per finger, so a normal force of at least 4.905 / (0.3 c) where
    c = cos(pi/8) is the pyramid's inscribed radius in the push's direction."""
    hand, obj, q = pinch
    planner = _planner(hand, obj, normal_force=2.0, test_force=9.81, cone_margin=0.25)
    squeeze, forces, _ = planner.squeeze(q, PalmPose.identity(), R_OBJ * X, X)
    assert np.abs(grasp_matrix(R_OBJ * X) @ forces.ravel()).max() < 1e-8
    J = contact_jacobians(hand, q, PalmPose.identity(), X)
    df, _ = load_responses(R_OBJ * X, J, planner.stiffness, validation_wrenches(9.81))
    faces = pyramid_faces(X, 0.3, 8)
    for d in [np.zeros_like(forces), *df]:
        total = forces + d
        assert np.einsum("fmj,fj->fm", faces, total).min() >= -1e-7
    normal = -np.einsum("fj,fj->f", forces, X)
    lower_bound = 4.905 / 0.3  # the friction a y or z push needs, before the pyramid
    assert normal.min() >= lower_bound - 1e-6
    assert normal.min() <= 4.905 / (0.3 * np.cos(np.pi / 8)) + 1e-6  # least normal force


def test_no_squeeze_when_the_joint_limits_forbid_pressing(pinch, tmp_path):
    hand, obj, _ = pinch
    # fingers at the inner end of their travel: pressing further needs a target beyond it
    tight = cartesian_hand(tmp_path, 0.07 * X, radius=R_TIP, travel=0.07 - R_OBJ - R_TIP)
    q = ((R_OBJ + R_TIP - 0.07) * X).ravel()
    planner = GraspPlanner(tight, obj, 0.4, np.full(6, K), SqueezeSettings(test_force=0.0))
    assert planner.squeeze(q, PalmPose.identity(), R_OBJ * X, X) is None
    J = contact_jacobians(tight, q, PalmPose.identity(), X)
    assert planner.shortfall(q, R_OBJ * X, X, J) == np.inf
    # the same grasp with room to press has a squeeze (shortfall 0)
    free = _planner(hand, obj, test_force=0.0)
    assert free.shortfall(q, R_OBJ * X, X, J) == pytest.approx(0.0, abs=1e-9)


def test_shortfall_grows_with_the_load_a_grasp_cannot_take(pinch):
    hand, obj, q = pinch
    J = contact_jacobians(hand, q, PalmPose.identity(), X)
    light = _planner(hand, obj, test_force=9.81)
    assert light.shortfall(q, R_OBJ * X, X, J) == pytest.approx(0.0, abs=1e-9)
    # torque limits of 200 N cap the squeeze: a load that needs more cannot be resisted
    heavy = [_planner(hand, obj, test_force=f).shortfall(q, R_OBJ * X, X, J)
             for f in (200.0, 400.0)]
    assert 0 < heavy[0] < heavy[1]


def test_pregrasp_clears_the_object(pinch):
    hand, obj, q = pinch
    planner = _planner(hand, obj, pregrasp_clearance=0.01)
    pre, clear = planner.pregrasp(q, PalmPose.identity(), X)
    assert clear
    assert planner.finger_clearances(pre, PalmPose.identity()).min() >= 0.01 - 1e-9
    # it opened along the normals: each tip moved outwards along +-x only
    moved = (pre - q).reshape(2, 3)
    assert np.allclose(moved[:, 1:], 0, atol=1e-6)
    assert np.all(np.einsum("fj,fj->f", moved, X) > 0)


def test_closing_dips_measure_how_far_a_closing_path_sweeps_into_the_object(pinch):
    """Finger 0 closes from a pre-grasp 4 cm to the side and 1 cm inside its contact's
    tangent plane: its straight path (Cartesian joints) passes through the sphere, by
    0.04 - min_t |tip(t)| at the sampled fractions; finger 1 retreats along its normal and
    does not dip. The planner's own pre-grasps of the pinch do not dip."""
    from pinograsp.plan import CLOSING_SAMPLES

    hand, obj, q = pinch
    planner = _planner(hand, obj)
    palm = PalmPose.identity()
    pre = q.copy()
    pre[0:3] = [R_OBJ + R_TIP - 0.01 - 0.07, 0.04, 0.0]  # tip at (0.03, 0.04, 0)
    pre[3:6] = q[3:6] + 0.01 * X[1]  # finger 1 moved 1 cm back along its outward normal
    dips = planner.closing_dips(pre, q, palm)
    t = np.array(CLOSING_SAMPLES)
    tips = np.stack([0.03 + 0.01 * t, 0.04 * (1 - t)], axis=1)
    expected = (R_OBJ + R_TIP) - np.linalg.norm(tips, axis=1).min()
    assert expected > 1e-3  # the path goes 1.2 mm deep at t = 0.8
    assert dips[0] == pytest.approx(expected, abs=2e-4)  # the icosphere's facets: 0.1 mm
    assert dips[1] == pytest.approx(0.0, abs=1e-9)
    plan = planner.plan(q, palm, R_OBJ * X, X)
    assert plan.closing_dips.shape == (2,) and np.all(plan.closing_dips < 1e-9)
    # measured against the grasp's own clearance: a grasp 1 mm into the sphere approached
    # along its normal does not dip; a grasp 2 mm short approached by a path that passes within
    # 1 mm of the surface does not either (the path never touches)
    deep, short = q.copy(), q.copy()
    deep[3:6] = q[3:6] - 0.001 * X[1]  # finger 1's tip 1 mm inside
    short[0:3] = q[0:3] + 0.002 * X[0]  # finger 0's tip 2 mm short
    pre = deep.copy()
    pre[3:6] = deep[3:6] + 0.01 * X[1]
    pre[0:3] = [R_OBJ + R_TIP + 0.002 - 0.01 - 0.07, 0.04, 0.0]
    assert planner.finger_clearances(deep, palm)[1] == pytest.approx(-0.001, abs=2e-4)
    dips = planner.closing_dips(pre, np.concatenate([short[0:3], deep[3:6]]), palm)
    assert np.all(dips < 1e-9)


def test_the_upper_joint_limit_binds_too(tmp_path, pinch):
    _, obj, _ = pinch
    # finger 0 free (q = -0.01), finger 1 at the upper end of its travel (q = +0.03)
    bases = np.array([[0.05, 0, 0], [-0.07, 0, 0]])
    hand = cartesian_hand(tmp_path, bases, radius=R_TIP, travel=0.0301, name="upper")
    q = ((R_OBJ + R_TIP) * X - bases).ravel()
    planner = GraspPlanner(hand, obj, 0.4, np.full(6, K), SqueezeSettings(test_force=0.0))
    assert planner.squeeze(q, PalmPose.identity(), R_OBJ * X, X) is None


def test_pyramid_faces_bound_the_friction_pyramid():
    """The H-form of the pyramid: every edge of friction_pyramid satisfies every face and lies on
    exactly two of them (random normals, m = 4 and 8)."""
    from pinograsp.contact import friction_pyramid

    rng = np.random.default_rng(5)
    n = rng.normal(size=(20, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    for m in (4, 8):
        faces = pyramid_faces(n, 0.4, m)  # (F, m, 3)
        edges = friction_pyramid(n, 0.4, m)  # (F, m, 3)
        values = np.einsum("fij,fkj->fik", faces, edges)  # face i at edge k
        assert values.min() >= -1e-12
        assert np.all((np.abs(values) < 1e-12).sum(axis=1) == 2)


def test_the_lp_solver_finds_known_optima_and_reports_failures():
    """_solve_lp (highspy, the shortfall's solver): min x + 2y s.t. x + y >= 1, x - y <= 0.5,
    y <= 3, x, y >= 0 is optimal at (0.75, 0.25) (cost 1.25: y is dearer, so y as small as
    x <= 0.5 + y allows); an infeasible and an unbounded programme give None."""
    from pinograsp.plan import _solve_lp

    A = np.array([[1.0, 1.0], [1.0, -1.0], [0.0, 1.0]])
    x = _solve_lp(
        cost=np.array([1.0, 2.0]),
        A=A,
        row_lower=np.array([1.0, -np.inf, -np.inf]),
        row_upper=np.array([np.inf, 0.5, 3.0]),
        col_lower=np.zeros(2),
    )
    np.testing.assert_allclose(x, [0.75, 0.25], atol=1e-9)
    infeasible = _solve_lp(
        np.array([1.0, 2.0]), A, np.array([1.0, -np.inf, -np.inf]),
        np.array([np.inf, 0.5, -1.0]), np.zeros(2),
    )
    assert infeasible is None
    unbounded = _solve_lp(
        np.array([-1.0, 0.0]), A[:1], np.array([1.0]), np.array([np.inf]), np.zeros(2)
    )
    assert unbounded is None


def test_both_lp_solvers_give_the_same_shortfall(pinch, monkeypatch):
    """The planner's lp_solver 'scipy' (the reference) really calls scipy's linprog and agrees
    with highspy on a grasp with a squeeze and on two without."""
    import pinograsp.plan as plan

    hand, obj, q = pinch
    J = contact_jacobians(hand, q, PalmPose.identity(), X)
    calls = []
    real = plan.linprog
    monkeypatch.setattr(plan, "linprog", lambda *a, **k: calls.append(1) or real(*a, **k))
    for force in (9.81, 200.0, 400.0):
        planner = _planner(hand, obj, test_force=force)
        fast = planner.shortfall(q, R_OBJ * X, X, J)
        planner.lp_solver = "scipy"
        before = len(calls)
        reference = planner.shortfall(q, R_OBJ * X, X, J)
        assert len(calls) == before + 1
        assert fast == pytest.approx(reference, abs=1e-9)

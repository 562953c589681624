"""Objective terms and presets: the registry, the presets' formulas, the floor, the wrench-space
volume by hand and under rotation, and the evaluator / refinement with a term-weighted Q."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_quality import cube_frictionless

from pinograsp.contact import primitive_wrenches
from pinograsp.errors import ConfigError, UnknownNameError
from pinograsp.objectives import TERMS, GraspMeasures, Objective, get_term
from pinograsp.quality import isotropy_index_G, wrench_space_volume


def test_presets_are_their_formulas():
    assert Objective("paper")(0.2, 50.0) == pytest.approx(0.2 - 20.0)
    assert Objective("paper_rescaled")(0.007, 50.0) == pytest.approx(7.0 - 0.02)
    assert Objective("weighted", rho_weight=2.0, isotropy_weight=0.5)(0.2, 4.0) == pytest.approx(
        0.525
    )
    assert Objective("weighted")(0.2, np.inf) == pytest.approx(0.2)  # singular: no isotropy bonus
    assert Objective("paper_rescaled").torque_scale(0.06) == 1.0
    assert Objective("paper").torque_scale(0.06) == 0.06
    # the presets spelled as terms give the same numbers, bit for bit
    rho, nc = np.array([0.1, 0.37, 0.0]), np.array([3.0, 17.0, np.inf])
    for kind in ("paper", "paper_rescaled", "weighted"):
        preset = Objective(kind)
        as_terms = Objective.from_terms(preset.term_weights)
        assert np.array_equal(preset(rho, nc), as_terms(rho, nc))
    with pytest.raises(UnknownNameError, match="unknown objective kind 'best'"):
        Objective("best")


def test_floor_is_the_lowest_q_of_the_terms():
    assert Objective("paper").lower_bound() == -1000.0
    assert Objective("paper_rescaled").lower_bound() == -1.0
    assert Objective("weighted").lower_bound() == 0.0
    assert Objective.from_terms({"epsilon": 1.0, "isotropy": -2.0}).lower_bound() == -2.0
    with pytest.raises(ConfigError, match="'volume' is unbounded"):
        Objective.from_terms({"volume": -1.0})


def test_registry_lists_its_terms():
    with pytest.raises(UnknownNameError, match="epsilon, epsilon_linf, inverse_condition"):
        get_term("grip")
    with pytest.raises(UnknownNameError, match="available: epsilon, epsilon_linf"):
        Objective.from_terms({"grip": 1.0})
    assert {n for n, t in TERMS.items() if t.surrogate} == {"epsilon", "inverse_condition"}


@pytest.mark.parametrize("c", [0.25, 0.5, 0.8])
def test_volume_of_a_frictionless_box_grasp_by_hand(c):
    """12 frictionless contacts on a cube (test_quality.cube_frictionless): conv(W) is the free sum
    of three rectangles [-1, 1] x [-c/L, c/L] in orthogonal planes, so its volume is
    (2! 2! 2! / 6!) (4 c / L)^3 (vol(K + L) = k! l! / (k + l)! vol K vol L for a free sum)."""
    for L in (1.0, 0.5):
        p, n = cube_frictionless(c)
        W = primitive_wrenches(p, n, 0.0, 1, L)
        expected = 8 / 720 * (4 * c / L) ** 3
        assert wrench_space_volume(W) == pytest.approx(expected, rel=1e-8)


def test_volume_is_invariant_under_rotating_the_grasp():
    rng = np.random.default_rng(3)
    for _ in range(5):
        n = rng.normal(size=(9, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        p = 0.04 * n + rng.normal(scale=0.005, size=(9, 3))
        R = Rotation.random(random_state=rng).as_matrix()
        v = wrench_space_volume(primitive_wrenches(p, n, 0.0, 1, 0.05))
        vr = wrench_space_volume(primitive_wrenches(p @ R.T, n @ R.T, 0.0, 1, 0.05))
        assert v > 0 and vr == pytest.approx(v, rel=1e-8)
    assert wrench_space_volume(primitive_wrenches(p[:2], n[:2], 0.4, 8, 0.05)) == 0.0  # rank 5


def test_terms_read_the_grasp_measures():
    from pinograsp.contact_models import PointContact

    p, n = cube_frictionless(0.5)
    W = primitive_wrenches(p, n, 0.0, 1, 1.0)
    m = GraspMeasures(p, n, W, 0.5 / np.sqrt(3), 4.0, PointContact(0.0, 1), 1.0)
    objective = Objective.from_terms({"epsilon": 2.0, "inverse_condition": 1.0, "volume": 10.0,
                                      "isotropy": 1.0})
    expected = (
        2 * 0.5 / np.sqrt(3) + 0.25 + 10 * 8 / 720 * 2.0**3 + isotropy_index_G(p, 1.0)
    )
    assert objective.value(m) == pytest.approx(expected, rel=1e-8)


def test_evaluator_scores_a_term_objective_and_a_soft_finger_model(dlr):
    """The same candidate under Q = eps + 10 vol: Q equals the terms recomputed from its
    contacts; the soft-finger model (gamma > 0) only adds wrenches, so its epsilon is >= the
    point contact's; the refinement refuses the volume term (it has no surrogate)."""
    from pinograsp.charts import make_chart
    from pinograsp.contact_models import SoftFingerContact
    from pinograsp.evaluation import GraspEvaluator
    from pinograsp.objects import load_object
    from pinograsp.quality import ferrari_canny
    from pinograsp.refinement import GraspRefiner, RefinementError
    from pinograsp.seed import find_seed_grasp

    obj = load_object("parallelepiped")
    chart = make_chart("direction", obj)
    objective = Objective.from_terms({"epsilon": 1.0, "volume": 10.0})
    with GraspEvaluator(dlr, obj, chart, objective) as ev:
        seed = find_seed_grasp(ev, np.random.default_rng(4), max_poses=600)
        r = seed.result
        W = primitive_wrenches(r.contact_points, r.contact_normals, 0.4, 8, obj.max_radius)
        assert r.feasible
        assert r.quality == pytest.approx(r.epsilon + 10 * wrench_space_volume(W), rel=1e-9)
        with pytest.raises(RefinementError, match="'volume' has no smooth surrogate"):
            GraspRefiner(ev)
    soft = SoftFingerContact(0.4, 8, torsion=0.002)
    with GraspEvaluator(dlr, obj, chart, Objective(), contact_model=soft) as ev_soft:
        rs = ev_soft.evaluate(seed.x)
        assert rs.feasible
        point_eps = ferrari_canny(r.contact_points, r.contact_normals, 0.4, 8, obj.max_radius)
        assert rs.epsilon >= point_eps - 1e-9
        assert rs.epsilon > point_eps * 1.001  # torsion helps this five-finger grasp

"""Every geometric feasibility check, triggered with a known violation size (a Cartesian test
hand, ``tests/_sim_hands.py``, on a 6 cm cube): switching any check off fails a test here."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from _sim_hands import cartesian_hand, mesh_object

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator, Tolerances
from pinograsp.spatial import PalmPose

R_TIP, R_CAP, HALF = 0.01, 0.005, 0.03
PALM = PalmPose.identity()
NORMALS = np.array([[1.0, 0, 0], [-1.0, 0, 0]])


@pytest.fixture(scope="module")
def parts(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("checks")
    # finger 0 carries a capsule on its first (x) slide link, a link that carries no
    # fingertip: 1 cm further out along x than the link's origin (where the fingertip is while
    # the y and z slides are 0) and 2 cm above it, so 2 cm off the +x face in a grasp
    hand = cartesian_hand(
        tmp,
        np.array([[0.1, 0, 0], [-0.1, 0, 0]]),
        radius=R_TIP,
        capsules=[{"frame": "f0_l0", "p0": [0.01, -0.01, 0.02], "p1": [0.01, 0.01, 0.02],
                   "radius": R_CAP}],
        # a 2 cm "palm" box whose -y face is 2 cm off the cube's +y face
        boxes=[{"frame": "palm", "center": [0, 0.06, 0], "size": [0.02, 0.02, 0.02]}],
    )
    cube = mesh_object(tmp, trimesh.creation.box([2 * HALF] * 3), "cube")
    return hand, cube


def _evaluator(parts, **tolerances):
    hand, cube = parts
    return GraspEvaluator(hand, cube, make_chart("direction", cube), threads=1,
                          tolerances=Tolerances(**tolerances))


def _q(tip0, tip1) -> np.ndarray:
    return np.concatenate([np.asarray(tip0) - [0.1, 0, 0], np.asarray(tip1) - [-0.1, 0, 0]])


def _capsule_gap_q(s: float) -> np.ndarray:
    """The capsule's axis s off the +x face (finger 0's x slide moved in; its tip then cuts
    into the cube, a violation of its own that the tests filter out)."""
    q = _q([HALF + R_TIP, 0, 0], [-HALF - R_TIP, 0, 0])
    q[0] = (HALF + s - 0.01) - 0.1  # the link's origin; the axis is 1 cm further out
    return q


def _kinds(violations):
    return {v.kind: v.size for v in violations}


def test_a_feasible_configuration_has_no_violation(parts):
    ev = _evaluator(parts)
    q = _q([HALF + R_TIP, 0, 0], [-HALF - R_TIP, 0, 0])
    assert ev.check_configuration(q, PALM, NORMALS) == []


@pytest.mark.parametrize(
    ("s", "clearance", "kind", "size"),
    [
        (0.003, 0.0005, "penetration", R_CAP + 0.0005 - 0.003),  # 2 mm inside
        (0.0052, 0.0005, "clearance", R_CAP + 0.0005 - 0.0052),  # 0.2 mm off, 0.3 mm short
        (0.003, None, "penetration", R_CAP - 0.003 - 0.001),  # old rule: 1 mm allowed
    ],
)
def test_a_capsule_a_known_depth_inside_the_cube(parts, s, clearance, kind, size):
    ev = _evaluator(parts, link_clearance=clearance)
    q = _capsule_gap_q(s)
    found = [v for v in ev.check_configuration(q, PALM, NORMALS) if v.where.startswith("f0_l0")]
    assert len(found) == 1 and found[0].kind == kind
    assert found[0].size == pytest.approx(size, abs=3e-4)  # the branch and bound's resolution


def test_the_old_rule_lets_a_capsule_graze(parts):
    ev = _evaluator(parts, link_clearance=None)
    q = _capsule_gap_q(0.0052)
    assert not [v for v in ev.check_configuration(q, PALM, NORMALS) if v.where.startswith("f0_l0")]


def test_a_fingertip_a_known_gap_off_the_surface(parts):
    ev = _evaluator(parts)
    gap = 0.003
    q = _q([HALF + R_TIP, 0, 0], [-HALF - R_TIP - gap, 0, 0])
    kinds = _kinds(ev.check_configuration(q, PALM, NORMALS))
    assert kinds == {"contact": pytest.approx(gap - 0.001, abs=1e-9)}


def test_a_fingertip_cutting_in(parts):
    ev = _evaluator(parts)
    depth = 0.004
    q = _q([HALF + R_TIP - depth, 0, 0], [-HALF - R_TIP, 0, 0])
    kinds = _kinds(ev.check_configuration(q, PALM, NORMALS))
    assert kinds["contact"] == pytest.approx(depth - 0.001, abs=1e-9)


def test_two_fingers_crossing(parts):
    ev = _evaluator(parts)
    # fingertip 1 brought round to 15 mm from fingertip 0: the spheres overlap by 5 mm
    q = _q([HALF + R_TIP, 0, 0], [HALF + R_TIP, 0, -0.015])
    found = [v for v in ev.check_configuration(q, PALM, NORMALS) if v.kind == "finger_collision"]
    assert len(found) == 1
    assert found[0].size == pytest.approx(2 * R_TIP - 0.015, abs=1e-6)
    ev_off = _evaluator(parts, check_finger_collisions=False)
    assert not [v for v in ev_off.check_configuration(q, PALM, NORMALS)
                if v.kind == "finger_collision"]


@pytest.mark.parametrize(
    ("s", "kind", "size"),
    [(0.0003, "clearance", 0.0005 - 0.0003), (-0.002, "penetration", 0.0005 + 0.002)],
)
def test_the_palm_box_a_known_gap_or_depth(parts, s, kind, size):
    ev = _evaluator(parts)
    q = _q([HALF + R_TIP, 0, 0], [-HALF - R_TIP, 0, 0])
    palm = PalmPose(np.array([0.0, -(0.02 - s), 0.0]), np.eye(3))
    found = [v for v in ev.check_configuration(q, palm, NORMALS) if v.where.startswith("palm")]
    assert len(found) == 1 and found[0].kind == kind
    assert found[0].size == pytest.approx(size, abs=1e-9)


def test_a_force_closure_grasp_without_a_squeeze_is_infeasible(tmp_path):
    """Five Cartesian fingers around a sphere: feasible when the fingers can press; when their
    slides end exactly at the contacts (no room to press), no squeeze exists: violation
    ``squeeze``, and the score sits between floor - 1 and floor (above non-force-closure)."""
    from _sim_hands import sphere_object

    from pinograsp.plan import GraspPlanner, SqueezeSettings

    s3 = np.sqrt(3) / 2
    dirs = np.array([[0, 0, 1], [0, 0, -1], [1, 0, 0], [-0.5, s3, 0], [-0.5, -s3, 0]], float)
    obj = sphere_object(tmp_path, 0.03)
    points, _ = obj.closest_points(0.03 * dirs)
    chart = make_chart("direction", obj)
    coords = chart.inverse(points.points, points.faces)
    outcomes = {}
    for travel in (0.1, 0.07 - 0.04 + 1e-4):
        hand = cartesian_hand(tmp_path, 0.07 * dirs, radius=R_TIP, travel=travel,
                              name=f"c{len(outcomes)}")
        planner = GraspPlanner(hand, obj, 0.4, np.full(hand.nq, 2000.0), SqueezeSettings())
        ev = GraspEvaluator(hand, obj, chart, threads=1, planner=planner)
        x = ev.encode(coords, PALM)
        outcomes[travel] = ev.evaluate(x), ev.floor
    loose, floor = outcomes[0.1]
    assert loose.feasible, loose.violations
    tight, floor = outcomes[0.07 - 0.04 + 1e-4]
    assert not tight.feasible
    assert [v.kind for v in tight.violations] == ["squeeze"]
    assert floor - 1 <= tight.quality < floor

"""The validation protocol on grasps whose outcome is known: a Cartesian test hand (three slide
joints a finger, ``tests/_sim_hands.py``) around a 3 cm sphere."""

from __future__ import annotations

import numpy as np
import pytest
from _sim_hands import cartesian_hand, sphere_object

from pinograsp.plan import GraspPlan, SqueezeSettings
from pinograsp.sim.mjcf import SceneSettings
from pinograsp.sim.protocol import ProtocolSettings
from pinograsp.sim.validator import GraspValidator, ValidatorSettings
from pinograsp.spatial import PalmPose

R_OBJ, R_TIP, BASE = 0.03, 0.01, 0.07
K = 2000.0  # [N/m] slide-joint servos
s3 = np.sqrt(3) / 2
DIRECTIONS = np.array([[0, 0, 1], [0, 0, -1], [1, 0, 0], [-0.5, s3, 0], [-0.5, -s3, 0]], float)
PALM = PalmPose.identity()


@pytest.fixture(scope="module")
def scene_parts(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sim")
    return cartesian_hand(tmp, BASE * DIRECTIONS, radius=R_TIP), sphere_object(tmp, R_OBJ)


def _validator(hand, obj, mu=0.4):
    settings = ValidatorSettings(
        scene=SceneSettings(stiffness=K, friction=mu),
        squeeze=SqueezeSettings(pregrasp_clearance=0.005),
    )
    return GraspValidator(hand, obj, settings)


def _q_at(fingers_at: np.ndarray) -> np.ndarray:
    """Joint coordinates that put fingertip i at distance fingers_at[i] from the centre."""
    return ((fingers_at[:, None] - BASE) * DIRECTIONS).ravel()


def _manual_plan(q_grasp, q_squeeze, hand) -> GraspPlan:
    return GraspPlan(
        q_grasp.copy(), q_grasp, q_squeeze, np.zeros((5, 3)), np.zeros(hand.nq), "manual", True
    )


def test_surrounding_grasp_holds_in_all_six_directions(scene_parts):
    hand, obj = scene_parts
    validator = _validator(hand, obj)
    q = _q_at(np.full(5, R_OBJ + R_TIP))
    points, normals = R_OBJ * DIRECTIONS, DIRECTIONS
    plan, result = validator.validate(q, PALM, points, normals)
    assert plan.status == "ok" and plan.pregrasp_clear
    assert result.holds, result.directions
    assert result.fingers_in_contact == 5
    # the squeeze's planned forces balance and the simulation produces forces of that size
    assert np.abs(plan.forces.sum(axis=0)).max() < 1e-6
    planned = np.linalg.norm(plan.forces, axis=1).sum()
    assert sum(result.contact_forces_n.values()) == pytest.approx(planned, rel=0.3)


def test_validation_is_deterministic(scene_parts):
    hand, obj = scene_parts
    validator = _validator(hand, obj)
    q = _q_at(np.full(5, R_OBJ + R_TIP))
    a = validator.validate(q, PALM, R_OBJ * DIRECTIONS, DIRECTIONS)[1].to_dict()
    b = validator.validate(q, PALM, R_OBJ * DIRECTIONS, DIRECTIONS)[1].to_dict()
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b


def test_an_open_hand_fails(scene_parts):
    hand, obj = scene_parts
    q = _q_at(np.full(5, R_OBJ + R_TIP + 0.015))
    result = _validator(hand, obj).simulate(PALM, _manual_plan(q, q, hand))
    assert not result.holds and result.directions_held == 0
    assert result.fingers_in_contact == 0


def test_a_single_finger_pressing_fails(scene_parts):
    hand, obj = scene_parts
    at = np.full(5, R_OBJ + R_TIP + 0.015)
    at[2] = R_OBJ + R_TIP
    q = _q_at(at)
    squeeze = q.copy()
    squeeze[6:9] -= 0.005 * DIRECTIONS[2]  # press 5 mm on: 10 N
    result = _validator(hand, obj).simulate(PALM, _manual_plan(q, squeeze, hand))
    assert not result.holds
    assert result.settle_displacement_m > 0.005  # pushed away before any external force


@pytest.mark.parametrize(("mu", "holds"), [(0.4, True), (0.05, False)])
def test_a_pinch_holds_through_friction_only_when_there_is_friction(scene_parts, mu, holds):
    """Two fingers on the x axis squeeze with 30 N: the y and z pushes (9.81 N) need friction
    mu * 2 * 30 N > 9.81 N, which 0.4 gives and 0.05 does not."""
    hand, obj = scene_parts
    at = np.full(5, R_OBJ + R_TIP + 0.015)
    pinch = [2]  # +x finger, and a -x finger added below
    at[pinch] = R_OBJ + R_TIP
    q = _q_at(at)
    # finger 3 and 4 sit at +-120 deg; make finger 3 the -x finger of the pinch instead
    q[9:12] = (R_OBJ + R_TIP) * np.array([-1.0, 0, 0]) - BASE * DIRECTIONS[3]
    squeeze = q.copy()
    squeeze[6:9] -= (30.0 / K) * np.array([1.0, 0, 0])
    squeeze[9:12] -= (30.0 / K) * np.array([-1.0, 0, 0])
    validator = _validator(hand, obj, mu)
    result = validator.simulate(PALM, _manual_plan(q, squeeze, hand))
    assert result.fingers_in_contact == 2
    assert result.holds is holds, result.directions
    lateral = {d.direction: d.holds for d in result.directions}
    if not holds:  # the y pushes meet friction only (the retracted z fingers cage +-z)
        assert not (lateral["+y"] or lateral["-y"])


def test_thresholds_decide_the_verdict(scene_parts):
    hand, obj = scene_parts
    q = _q_at(np.full(5, R_OBJ + R_TIP))
    validator = _validator(hand, obj)
    plan = validator.plan(q, PALM, R_OBJ * DIRECTIONS, DIRECTIONS)
    strict = ProtocolSettings(translation_threshold=1e-7)
    from pinograsp.sim.protocol import simulate_grasp

    assert not simulate_grasp(validator.scene, PALM, plan, strict).holds

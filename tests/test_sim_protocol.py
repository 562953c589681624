"""The validation protocol on grasps whose outcome is known: a Cartesian test hand (three slide
joints a finger, ``tests/_sim_hands.py``) around a 3 cm sphere."""

from __future__ import annotations

from pathlib import Path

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
CONFIGS = Path(__file__).resolve().parents[1] / "configs"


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


def _pinch_twist_rotation(scene_parts, torsion: float, torque: float) -> float:
    """[deg] the largest turn of the sphere (sampled every 5 ms) that a 30 N two-finger pinch
    along x lets a ``torque`` [N m] about x cause in 0.5 s (after the squeeze and a settle)."""
    import mujoco

    from pinograsp.sim.protocol import _drive, _object_pose, _pose_change

    hand, obj = scene_parts
    settings = ValidatorSettings(
        scene=SceneSettings(stiffness=K, friction=0.4, torsional_friction=torsion),
        squeeze=SqueezeSettings(pregrasp_clearance=0.005),
    )
    scene = GraspValidator(hand, obj, settings).scene
    at = np.full(5, R_OBJ + R_TIP + 0.015)
    at[2] = R_OBJ + R_TIP
    q = _q_at(at)
    q[9:12] = (R_OBJ + R_TIP) * np.array([-1.0, 0, 0]) - BASE * DIRECTIONS[3]
    squeeze = q.copy()
    squeeze[6:9] -= (30.0 / K) * np.array([1.0, 0, 0])
    squeeze[9:12] -= (30.0 / K) * np.array([-1.0, 0, 0])
    scene.set_palm(PALM)
    data = mujoco.MjData(scene.model)
    a = scene.object_qpos
    data.qpos[:] = scene.hand_qpos(q)
    data.qpos[a : a + 7] = [0, 0, 0, 1, 0, 0, 0]
    act = scene.actuator_q
    data.ctrl[:] = q[act]
    mujoco.mj_forward(scene.model, data)
    _drive(scene, data, q[act], squeeze[act], 0.2)
    _drive(scene, data, squeeze[act], squeeze[act], 0.2)
    p0, q0 = _object_pose(scene, data)
    data.xfrc_applied[scene.object_body, 3:] = [torque, 0.0, 0.0]
    largest = 0.0
    for _ in range(100):
        _drive(scene, data, squeeze[act], squeeze[act], 0.005)
        largest = max(largest, _pose_change(p0, q0, *_object_pose(scene, data))[1])
    return largest


def test_torsional_friction_is_the_soft_finger_in_simulation(scene_parts):
    """A pinch resists a twist about its own axis only through torsional friction: with
    gamma = 5 mm two 29.4 N contacts bear up to 2 * 0.005 * 29.4 = 0.294 N m. 0.05 N m turns
    the sphere with point contacts (condim 3); with soft ones (condim 4) 0.25 N m does not
    and 0.35 N m does."""
    assert _pinch_twist_rotation(scene_parts, 0.0, 0.05) > 90.0
    assert _pinch_twist_rotation(scene_parts, 0.005, 0.25) < 5.0
    assert _pinch_twist_rotation(scene_parts, 0.005, 0.35) > 90.0


def test_the_soft_finger_model_reaches_the_scene_from_the_config():
    from pinograsp.config import load_run_config
    from pinograsp.sim.validator import settings_from_config

    point = load_run_config(CONFIGS / "default.yaml")[0]
    soft = load_run_config(
        CONFIGS / "default.yaml", ["contact.model=soft_finger", "contact.torsion=0.002"]
    )[0]
    assert settings_from_config(point).scene.torsional_friction == 0.0
    assert settings_from_config(soft).scene.torsional_friction == 0.002

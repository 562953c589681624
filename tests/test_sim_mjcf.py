"""The generated MuJoCo scene: kinematics equal Pinocchio's, mimic joints follow, contacts only
between hand and object."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

import pinograsp as pg
from pinograsp.errors import HandModelError
from pinograsp.sim.mjcf import SceneSettings, build_scene
from pinograsp.spatial import PalmPose

BOX = trimesh.creation.box([0.05, 0.05, 0.05])
PIECES = [(BOX.vertices, BOX.faces)]
INERTIA = (0.1, np.eye(3) * 4e-5)


@pytest.mark.parametrize("name", ["dlr_hit2", "allegro_right", "allegro_left"])
def test_fingertips_where_pinocchio_puts_them(name):
    hand = pg.load_hand(name)
    rng = np.random.default_rng(3)
    palm = PalmPose(rng.normal(size=3) * 0.1, Rotation.random(random_state=4).as_matrix())
    scene = build_scene(hand, PIECES, INERTIA, palm=palm)
    data = mujoco.MjData(scene.model)
    for _ in range(25):
        q = hand.random_configuration(rng)
        data.qpos[:] = scene.hand_qpos(q)
        data.qpos[scene.object_qpos + 3] = 1.0
        mujoco.mj_kinematics(scene.model, data)
        tips = data.site_xpos[scene.tip_sites]
        assert np.abs(tips - hand.tip_positions(q, palm)).max() < 1e-9


def test_mimic_joint_follows_its_leader_in_simulation(dlr):
    scene = build_scene(dlr, PIECES, INERTIA, palm=PalmPose(np.array([0.3, 0, 0]), np.eye(3)))
    assert len(scene.mimic) == 5
    data = mujoco.MjData(scene.model)
    target = dlr.neutral()
    data.qpos[:] = scene.hand_qpos(dlr.lower + 0.05)
    data.ctrl[:] = target[scene.actuator_q]
    for _ in range(1500):
        mujoco.mj_step(scene.model, data)
    for adr, leader, scaling, offset in scene.mimic:
        lead = data.qpos[scene.qpos_of_q[leader]]
        assert abs(lead - target[leader]) < 2e-3  # the servo reached its target
        assert abs(data.qpos[adr] - (scaling * lead + offset)) < 1e-3


def test_hand_touches_the_object_and_not_itself(dlr):
    scene = build_scene(dlr, PIECES, INERTIA)
    m = scene.model
    for g in scene.hand_geoms:
        for h in scene.hand_geoms:
            assert not (m.geom_contype[g] & m.geom_conaffinity[h])
        for o in scene.object_geoms:
            assert m.geom_contype[g] & m.geom_conaffinity[o]
    assert m.opt.gravity.tolist() == [0.0, 0.0, 0.0]
    assert np.isclose(m.body_mass[scene.object_body], 0.1)
    # the URDF's effort limits bound the servos
    assert np.allclose(m.actuator_forcerange, [[-10.0, 10.0]] * m.nu)


def test_stiffness_per_joint(dlr):
    settings = SceneSettings(stiffness={"index_mcp": 7.0}, default_stiffness=3.0)
    scene = build_scene(dlr, PIECES, INERTIA, settings)
    gains = {scene.model.actuator(k).name: scene.model.actuator_gainprm[k, 0]
             for k in range(scene.model.nu)}
    assert gains["act_index_mcp"] == 7.0 and gains["act_thumb_abd"] == 3.0
    with pytest.raises(HandModelError, match="stiffness must be > 0"):
        build_scene(dlr, PIECES, INERTIA, SceneSettings(stiffness=0.0))

"""The compiled forward kinematics and point Jacobians against Pinocchio on all three hands,
against a Cartesian finger computed by hand, and the unsupported-joint error."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _sim_hands import cartesian_hand, continuous_joint_model

from pinograsp.errors import UnsupportedJointError
from pinograsp.kinematics_kernel import (
    compiled_tree,
    frame_positions,
    joint_poses,
    point_jacobian,
)


def _fk(tree, q):
    oMi = np.empty((len(tree.parent), 4, 4))
    joint_poses(
        np.asarray(q, float), tree.parent, tree.placement, tree.revolute, tree.axis,
        tree.q_index, tree.scaling, tree.offset, oMi,
    )
    return oMi


def _tip_frames(hand):
    frames = hand.model.frames
    joints = np.array([frames[f.tip_frame_id].parentJoint for f in hand.fingers])
    placements = np.array([frames[f.tip_frame_id].placement.homogeneous for f in hand.fingers])
    return joints, placements


def test_joint_poses_tips_and_jacobians_match_pinocchio(any_hand):
    model, data = any_hand.model, any_hand.model.createData()
    tree = compiled_tree(model)
    joints, placements = _tip_frames(any_hand)
    tips = np.empty((len(joints), 3))
    Jv, Jw = np.empty((3, model.nv)), np.empty((3, model.nv))
    rng = np.random.default_rng(0)
    for q in any_hand.random_configuration(rng, 30):
        oMi = _fk(tree, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for j in range(model.njoints):
            np.testing.assert_allclose(oMi[j], data.oMi[j].homogeneous, rtol=0, atol=1e-12)
        frame_positions(oMi, joints, placements, tips)
        for i, f in enumerate(any_hand.fingers):
            np.testing.assert_allclose(
                tips[i], data.oMf[f.tip_frame_id].translation, rtol=0, atol=1e-12
            )
            point_jacobian(
                oMi, tree.parent, tree.revolute, tree.axis, tree.q_index, tree.scaling,
                joints[i], tips[i], Jv, Jw,
            )
            J6 = pin.getFrameJacobian(model, data, f.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(Jv, J6[:3], rtol=0, atol=1e-12)
            np.testing.assert_allclose(Jw, J6[3:], rtol=0, atol=1e-12)


def test_a_cartesian_finger_by_hand(tmp_path):
    """Three prismatic joints x, y, z from a base b: the tip is b + q, its Jacobian I, and a
    point fixed on the tip has the same linear Jacobian (no rotation)."""
    hand = cartesian_hand(tmp_path, np.array([[0.07, 0.0, 0.0]]), radius=0.01)
    tree = compiled_tree(hand.model)
    assert not tree.revolute[1:].any()
    joints, placements = _tip_frames(hand)
    q = np.array([-0.02, 0.015, 0.03])
    oMi = _fk(tree, q)
    tip = np.empty((1, 3))
    frame_positions(oMi, joints, placements, tip)
    np.testing.assert_allclose(tip[0], [0.07 - 0.02, 0.015, 0.03], atol=1e-15)
    Jv, Jw = np.empty((3, 3)), np.empty((3, 3))
    point_jacobian(
        oMi, tree.parent, tree.revolute, tree.axis, tree.q_index, tree.scaling, joints[0],
        tip[0] + [0.01, 0.0, 0.0], Jv, Jw,
    )
    np.testing.assert_allclose(Jv, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(Jw, 0.0, atol=1e-15)


def test_unsupported_joint_is_named(tmp_path):
    model = continuous_joint_model(tmp_path)
    with pytest.raises(UnsupportedJointError, match="'spin' has type JointModelRUBZ, which the"
                       " compiled kinematics does not support"):
        compiled_tree(model)


def test_a_mimic_joint_with_scaling_and_offset(tmp_path):
    """A planar two-link finger whose second joint follows the first (multiplier 0.5, offset
    0.1): poses and the tip's Jacobian (the mimic's column added, scaled, to the primary's)
    against Pinocchio."""
    link = '<link name="{0}"><inertial><mass value="0.01"/><inertia ixx="1e-6" iyy="1e-6" ' \
        'izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    urdf = tmp_path / "mimic.urdf"
    urdf.write_text(
        '<robot name="m">' + "".join(link.format(n) for n in ("base", "l1", "l2", "tip"))
        + '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
        '<origin xyz="0.05 0 0" rpy="0.3 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-2" upper="2" effort="1" velocity="1"/>'
        '<mimic joint="j1" multiplier="0.5" offset="0.1"/></joint>'
        '<joint name="t" type="fixed"><parent link="l2"/><child link="tip"/>'
        '<origin xyz="0.04 0.01 0"/></joint></robot>'
    )
    model = pin.buildModelFromUrdf(str(urdf), mimic=True)
    assert model.nq == 1
    data = model.createData()
    tree = compiled_tree(model)
    fid = model.getFrameId("tip")
    joint = model.frames[fid].parentJoint
    placement = model.frames[fid].placement.homogeneous[None]
    for angle in (-1.0, 0.2, 1.3):
        q = np.array([angle])
        oMi = _fk(tree, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        tip = np.empty((1, 3))
        frame_positions(oMi, np.array([joint]), placement, tip)
        np.testing.assert_allclose(tip[0], data.oMf[fid].translation, atol=1e-12)
        Jv, Jw = np.empty((3, 1)), np.empty((3, 1))
        point_jacobian(
            oMi, tree.parent, tree.revolute, tree.axis, tree.q_index, tree.scaling, joint,
            tip[0], Jv, Jw,
        )
        J6 = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED).reshape(6, 1)
        np.testing.assert_allclose(Jv, J6[:3], atol=1e-12)
        np.testing.assert_allclose(Jw, J6[3:], atol=1e-12)
        np.testing.assert_allclose(Jw[2, 0], 1.0 + 0.5 * np.cos(0.3), atol=1e-12)

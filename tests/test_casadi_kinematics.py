"""CasADi SX kinematics against Pinocchio on all three hands, and the unsupported-joint error."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest
from _sim_hands import continuous_joint_model
from conftest import assert_close

from pinograsp.casadi_kinematics import CasadiKinematics
from pinograsp.errors import UnsupportedJointError


def test_positions_and_jacobians_match_pinocchio(any_hand):
    kin = CasadiKinematics(any_hand.model)
    frames = [f.tip_frame for f in any_hand.fingers]
    fun = kin.positions_function(frames)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = any_hand.random_configuration(rng)
        P, J = (np.asarray(v) for v in fun(q))
        ref = any_hand.kinematics(q)
        assert_close(P.T, ref.p_tip_O, 1e-10, "tip positions")
        assert_close(J, ref.H, 1e-10, "tip Jacobians (H)")


def test_every_frame_pose_matches_pinocchio(dlr):
    kin = CasadiKinematics(dlr.model)
    q_sym = ca.SX.sym("q", dlr.nq)
    poses = kin.joint_poses(q_sym)
    names = [f.name for f in dlr.model.frames][1:]
    outputs = []
    for name in names:
        r, p = kin.frame_pose(q_sym, name, poses)
        outputs += [ca.reshape(r, 9, 1), p]
    fun = ca.Function("all", [q_sym], [ca.vertcat(*outputs)])
    q = dlr.random_configuration(np.random.default_rng(1))
    values = np.asarray(fun(q)).ravel().reshape(-1, 12)
    data = dlr.model.createData()
    pin.framesForwardKinematics(dlr.model, data, q)
    for name, v in zip(names, values, strict=False):
        m = data.oMf[dlr.model.getFrameId(name)]
        assert_close(v[:9].reshape(3, 3).T, m.rotation, 1e-12, f"{name} rotation")
        assert_close(v[9:], m.translation, 1e-12, f"{name} position")


def test_mimic_scaling_offset_prismatic_and_unaligned(tmp_path):
    urdf = tmp_path / "mixed.urdf"
    urdf.write_text(
        """<robot name="mixed"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 1 1"/>
<origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<link name="l1"/>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="1 0 0"/>
<origin xyz="0.05 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
<mimic joint="j1" multiplier="2" offset="0.1"/></joint>
<link name="l2"/>
<joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/><axis xyz="0 1 0"/>
<origin xyz="0.05 0 0" rpy="0 0.4 0"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
<link name="l3"/>
<joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/><axis xyz="1 1 0"/>
<origin xyz="0.02 0 0.01"/><limit lower="0" upper="0.1" effort="1" velocity="1"/></joint>
<link name="l4"/>
<joint name="tip" type="fixed"><parent link="l4"/><child link="tip_link"/><origin xyz="0.03 0.01 0"/></joint>
<link name="tip_link"/></robot>"""
    )
    model = pin.buildModelFromUrdf(str(urdf), mimic=True)
    fun = CasadiKinematics(model).positions_function(["tip_link"])
    data = model.createData()
    for q in np.random.default_rng(2).uniform([-1, 0, 0], [1, 0.1, 0.1], (10, 3)):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        fid = model.getFrameId("tip_link")
        P, J = fun(q)
        assert_close(np.asarray(P).ravel(), data.oMf[fid].translation, 1e-12, "position")
        J_ref = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        assert_close(np.asarray(J), J_ref, 1e-12, "Jacobian")


def test_unsupported_joint_is_named(tmp_path):
    model = continuous_joint_model(tmp_path)
    with pytest.raises(UnsupportedJointError) as err:
        CasadiKinematics(model)
    msg = str(err.value)
    assert (
        "joint 'spin' has type JointModelRUBZ, which the CasADi kinematics does not support" in msg
    )
    assert "JointModelRevoluteUnaligned" in msg


def test_column_batched_evaluation_equals_single_calls(dlr):
    fun = CasadiKinematics(dlr.model).positions_function([f.tip_frame for f in dlr.fingers])
    qs = dlr.random_configuration(np.random.default_rng(3), 50)
    P, J = (np.asarray(v) for v in fun(qs.T))  # (nq, 50): CasADi maps over the columns
    assert P.shape == (3, 5 * 50) and J.shape == (15, dlr.nq * 50)
    for k in (0, 17, 49):
        P1, J1 = (np.asarray(v) for v in fun(qs[k]))
        assert_close(P[:, 5 * k : 5 * k + 5], P1, 1e-15, "batched positions")
        assert_close(J[:, dlr.nq * k : dlr.nq * (k + 1)], J1, 1e-15, "batched Jacobians")

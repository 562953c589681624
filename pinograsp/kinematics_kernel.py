"""Forward kinematics and frame Jacobians of a hand, compiled (numba), for the evaluator's batches.

Pinocchio computes the FK and the five fingertip Jacobians of one configuration in microseconds,
but reading them back into numpy costs ~40 µs of Python a candidate. Here the tree of
:func:`pinograsp.kinematic_tree.joint_motions` (revolute and prismatic joints, mimic joints of
those) is evaluated in compiled code: joint poses oMi = oMi[parent] · placement · motion(q), and
the world-aligned Jacobian of a point fixed on a joint's body from the joints above it (a
revolute joint's column ω × (p − o_j), a prismatic joint's its axis, both scaled for a mimic
joint and added to its primary's column). ``tests/test_kinematics_kernel.py`` checks them
against Pinocchio (``oMi``, ``oMf``, ``getFrameJacobian(LOCAL_WORLD_ALIGNED)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np
import pinocchio as pin

from .errors import UnsupportedJointError
from .kinematic_tree import SUPPORTED_JOINT_TYPES, joint_motions


@dataclass(frozen=True)
class CompiledTree:
    """The arrays of a kinematic tree, index 0 the root (the universe, at the identity).

    Attributes:
        parent: (nj,) each joint's parent joint.
        placement: (nj, 4, 4) the joint's frame in its parent's at q = 0.
        revolute: (nj,) rotation (True) or translation (False) about / along ``axis``.
        axis: (nj, 3) unit axis, joint frame.
        q_index: (nj,) the coordinate that drives the joint (a mimic joint's primary).
        scaling, offset: (nj,) the joint moves by ``scaling * q[q_index] + offset``.
        nv: the model's velocity dimension (= nq for these joint types).
    """

    parent: np.ndarray
    placement: np.ndarray
    revolute: np.ndarray
    axis: np.ndarray
    q_index: np.ndarray
    scaling: np.ndarray
    offset: np.ndarray
    nv: int


def compiled_tree(model: pin.Model) -> CompiledTree:
    """The model's tree for the kernels below.

    Raises:
        UnsupportedJointError: a joint outside :data:`~pinograsp.kinematic_tree.SUPPORTED_JOINT_TYPES`,
            or one whose velocity index differs from its configuration index.
    """
    motions = joint_motions(model, "compiled kinematics")
    nj = model.njoints
    parent = np.zeros(nj, dtype=np.int64)
    placement = np.tile(np.eye(4), (nj, 1, 1))
    revolute = np.zeros(nj, dtype=np.bool_)
    axis = np.zeros((nj, 3))
    q_index = np.zeros(nj, dtype=np.int64)
    scaling = np.ones(nj)
    offset = np.zeros(nj)
    for m in motions:
        joint = model.joints[m.joint_id]
        if joint.idx_v != joint.idx_q or model.nq != model.nv:
            raise UnsupportedJointError(
                model.names[m.joint_id], joint.shortname(), SUPPORTED_JOINT_TYPES,
                "compiled kinematics (nq != nv)",
            )
        j = m.joint_id
        parent[j], placement[j], revolute[j] = m.parent_id, m.placement, m.kind == "revolute"
        axis[j], q_index[j], scaling[j], offset[j] = m.axis, m.q_index, m.scaling, m.offset
    return CompiledTree(parent, placement, revolute, axis, q_index, scaling, offset, model.nv)


@nb.njit(cache=True, nogil=True)
def joint_poses(q, parent, placement, revolute, axis, q_index, scaling, offset, out) -> None:
    """Every joint's pose in the root frame into ``out`` (nj, 4, 4) (Pinocchio's ``oMi``)."""
    chain_poses(
        q, np.arange(1, parent.shape[0]), parent, placement, revolute, axis, q_index, scaling,
        offset, out,
    )


@nb.njit(cache=True, nogil=True)
def chain_poses(q, chain, parent, placement, revolute, axis, q_index, scaling, offset, out):
    """The poses of the joints ``chain`` (parents before children, each one's parent the root
    or listed before it) into their rows of ``out`` (nj, 4, 4); row 0 is the root."""
    local = np.empty((4, 4))
    tmp = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            out[0, i, j] = 1.0 if i == j else 0.0
    for jt in chain:
        value = scaling[jt] * q[q_index[jt]] + offset[jt]
        for i in range(4):
            for j in range(4):
                local[i, j] = 1.0 if i == j else 0.0
        x, y, z = axis[jt, 0], axis[jt, 1], axis[jt, 2]
        if revolute[jt]:  # Rodrigues: I + sin K + (1 - cos) K^2
            s, c = np.sin(value), np.cos(value)
            v = 1.0 - c
            local[0, 0] = c + v * x * x
            local[0, 1] = v * x * y - s * z
            local[0, 2] = v * x * z + s * y
            local[1, 0] = v * x * y + s * z
            local[1, 1] = c + v * y * y
            local[1, 2] = v * y * z - s * x
            local[2, 0] = v * x * z - s * y
            local[2, 1] = v * y * z + s * x
            local[2, 2] = c + v * z * z
        else:
            local[0, 3], local[1, 3], local[2, 3] = x * value, y * value, z * value
        p = parent[jt]
        for i in range(4):
            for j in range(4):
                acc = 0.0
                for k in range(4):
                    acc += out[p, i, k] * placement[jt, k, j]
                tmp[i, j] = acc
        for i in range(4):
            for j in range(4):
                acc = 0.0
                for k in range(4):
                    acc += tmp[i, k] * local[k, j]
                out[jt, i, j] = acc


@nb.njit(cache=True, nogil=True)
def point_jacobian(oMi, parent, revolute, axis, q_index, scaling, joint, point, Jv, Jw) -> None:
    """World-aligned Jacobian of a point (3,) (root frame) fixed on ``joint``'s body: linear
    part into ``Jv`` (3, nv), angular into ``Jw`` (3, nv) (both zeroed first)."""
    Jv[:] = 0.0
    Jw[:] = 0.0
    jt = joint
    while jt > 0:
        col = q_index[jt]
        w0 = oMi[jt, 0, 0] * axis[jt, 0] + oMi[jt, 0, 1] * axis[jt, 1] + oMi[jt, 0, 2] * axis[jt, 2]
        w1 = oMi[jt, 1, 0] * axis[jt, 0] + oMi[jt, 1, 1] * axis[jt, 1] + oMi[jt, 1, 2] * axis[jt, 2]
        w2 = oMi[jt, 2, 0] * axis[jt, 0] + oMi[jt, 2, 1] * axis[jt, 1] + oMi[jt, 2, 2] * axis[jt, 2]
        k = scaling[jt]
        if revolute[jt]:
            dx = point[0] - oMi[jt, 0, 3]
            dy = point[1] - oMi[jt, 1, 3]
            dz = point[2] - oMi[jt, 2, 3]
            Jv[0, col] += k * (w1 * dz - w2 * dy)
            Jv[1, col] += k * (w2 * dx - w0 * dz)
            Jv[2, col] += k * (w0 * dy - w1 * dx)
            Jw[0, col] += k * w0
            Jw[1, col] += k * w1
            Jw[2, col] += k * w2
        else:
            Jv[0, col] += k * w0
            Jv[1, col] += k * w1
            Jv[2, col] += k * w2
        jt = parent[jt]


@nb.njit(cache=True, nogil=True)
def frame_positions(oMi, frame_joint, frame_placement, out) -> None:
    """Origins (F, 3) of frames fixed on joints ``frame_joint`` (F,) at ``frame_placement``
    (F, 4, 4), root frame, into ``out`` (Pinocchio's ``oMf[f].translation``)."""
    for f in range(frame_joint.shape[0]):
        jt = frame_joint[f]
        for i in range(3):
            acc = oMi[jt, i, 3]
            for k in range(3):
                acc += oMi[jt, i, k] * frame_placement[f, k, 3]
            out[f, i] = acc

"""CasADi SX forward kinematics transcribed from a Pinocchio model.

The PyPI ``pin`` wheel has no ``pinocchio.casadi``, so the kinematic tree is transcribed here: each
joint's constant placement (``model.jointPlacements``) followed by its motion (a rotation about, or
a translation along, a fixed axis by the joint coordinate). Mimic joints move by
``scaling * q[primary] + offset``. The result is an SX expression graph, cheap to evaluate and to
differentiate, which the IPOPT stage and the numerical IK use.

Supported joint types: revolute (``RX``, ``RY``, ``RZ``, unaligned), prismatic (``PX``, ``PY``,
``PZ``, unaligned), mimic joints of those, and fixed joints (which Pinocchio folds into frames).
Anything else (continuous joints, which Pinocchio models as ``RUB*`` with nq = 2, free-flyers,
spherical joints, ...) raises :class:`~pinograsp.errors.UnsupportedJointError` naming the joint.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin

from .errors import FrameNotFoundError
from .kinematic_tree import SUPPORTED_JOINT_TYPES, JointMotion, joint_motions

__all__ = ["SUPPORTED_JOINT_TYPES", "CasadiKinematics", "JointMotion", "joint_motions"]

def _axis_rotation(axis: np.ndarray, angle: ca.SX) -> ca.SX:
    """Rodrigues' rotation matrix about a constant unit ``axis`` by a symbolic ``angle``."""
    k = ca.DM([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return ca.DM.eye(3) + ca.sin(angle) * k + (1 - ca.cos(angle)) * (k @ k)


class CasadiKinematics:
    """Symbolic forward kinematics of a Pinocchio model.

    Args:
        model: a Pinocchio model whose joints are all of :data:`SUPPORTED_JOINT_TYPES`.

    Example::

        kin = CasadiKinematics(hand.model)
        q = ca.SX.sym("q", hand.model.nq)
        p = kin.frame_position(q, "index_tip")        # (3, 1) SX, root frame [m]
        J = ca.jacobian(p, q)                         # (3, nq) SX
    """

    def __init__(self, model: pin.Model):
        self.model = model
        self.motions = joint_motions(model)

    def joint_poses(self, q: ca.SX) -> list[tuple[ca.SX, ca.SX]]:
        """Rotation (3, 3) and position (3, 1) of every joint frame in the root frame.

        Args:
            q: (nq,) symbolic configuration.

        Returns:
            a list indexed by joint id (entry 0 is the universe).
        """
        poses: list[tuple[ca.SX, ca.SX]] = [(ca.SX.eye(3), ca.SX.zeros(3, 1))]
        for m in self.motions:
            r_parent, p_parent = poses[m.parent_id]
            r_place = ca.DM(m.placement[:3, :3])
            p_place = ca.DM(m.placement[:3, 3])
            value = m.scaling * q[m.q_index] + m.offset
            r = r_parent @ r_place
            p = p_parent + r_parent @ p_place
            if m.kind == "revolute":
                r = r @ _axis_rotation(m.axis, value)
            else:
                p = p + r @ ca.DM(m.axis) * value
            poses.append((r, p))
        return poses

    def frame_id(self, frame: str) -> int:
        if not self.model.existFrame(frame):
            raise FrameNotFoundError(frame, [f.name for f in self.model.frames])
        return self.model.getFrameId(frame)

    def frame_pose(self, q: ca.SX, frame: str, poses=None) -> tuple[ca.SX, ca.SX]:
        """Rotation (3, 3) and position (3, 1) of ``frame`` in the root frame."""
        f = self.model.frames[self.frame_id(frame)]
        r_joint, p_joint = (poses or self.joint_poses(q))[f.parentJoint]
        m = f.placement.homogeneous
        return r_joint @ ca.DM(m[:3, :3]), p_joint + r_joint @ ca.DM(m[:3, 3])

    def frame_position(self, q: ca.SX, frame: str, poses=None) -> ca.SX:
        """Position (3, 1) of ``frame`` in the root frame [m]."""
        return self.frame_pose(q, frame, poses)[1]

    def positions_function(self, frames: list[str], name: str = "frame_positions") -> ca.Function:
        """A CasADi function ``q (nq,) -> (P (3, k), J (3k, nq))`` for the given frames.

        ``P[:, i]`` is frame i's position in the root frame [m]; ``J`` stacks their position
        Jacobians (world-aligned, the root frame's axes).
        """
        q = ca.SX.sym("q", self.model.nq)
        poses = self.joint_poses(q)
        columns = [self.frame_position(q, f, poses) for f in frames]
        stacked = ca.vertcat(*columns)
        return ca.Function(
            name, [q], [ca.horzcat(*columns), ca.jacobian(stacked, q)], ["q"], ["P", "J"]
        )

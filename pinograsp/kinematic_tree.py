"""A Pinocchio model's kinematic tree as plain data: every joint's placement, kind and axis.

The PyPI ``pin`` wheel has no ``pinocchio.casadi``, and the evaluator's compiled kinematics
(:mod:`pinograsp.kinematics_kernel`) cannot call Pinocchio, so both read the tree from here: each
joint's constant placement (``model.jointPlacements``) followed by its motion (a rotation about,
or a translation along, a fixed axis by the joint coordinate). Mimic joints move by
``scaling * q[primary] + offset``.

Supported joint types: revolute (``RX``, ``RY``, ``RZ``, unaligned), prismatic (``PX``, ``PY``,
``PZ``, unaligned), mimic joints of those, and fixed joints (which Pinocchio folds into frames).
Anything else (continuous joints, which Pinocchio models as ``RUB*`` with nq = 2, free-flyers,
spherical joints, ...) raises :class:`~pinograsp.errors.UnsupportedJointError` naming the joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import UnsupportedJointError

_REVOLUTE = {"JointModelRX": (1, 0, 0), "JointModelRY": (0, 1, 0), "JointModelRZ": (0, 0, 1)}
_PRISMATIC = {"JointModelPX": (1, 0, 0), "JointModelPY": (0, 1, 0), "JointModelPZ": (0, 0, 1)}
SUPPORTED_JOINT_TYPES = (
    *_REVOLUTE,
    "JointModelRevoluteUnaligned",
    *_PRISMATIC,
    "JointModelPrismaticUnaligned",
    "JointModelMimic",
)


@dataclass(frozen=True)
class JointMotion:
    """How one joint of the tree moves.

    Attributes:
        joint_id: Pinocchio joint index.
        parent_id: index of the parent joint (0 is the universe).
        placement: (4, 4) constant transform parent joint frame -> this joint's frame at q = 0.
        kind: ``"revolute"`` or ``"prismatic"``.
        axis: (3,) unit axis in the joint frame.
        q_index: index of the configuration coordinate that drives the joint.
        scaling, offset: the joint coordinate is ``scaling * q[q_index] + offset``.
    """

    joint_id: int
    parent_id: int
    placement: np.ndarray
    kind: str
    axis: np.ndarray
    q_index: int
    scaling: float = 1.0
    offset: float = 0.0


def joint_motions(model: pin.Model, user: str = "CasADi kinematics") -> list[JointMotion]:
    """Describe every joint of ``model`` (in Pinocchio order, parents first); ``user`` names
    what needs them in the error.

    Raises:
        UnsupportedJointError: for a joint type outside :data:`SUPPORTED_JOINT_TYPES`.
    """
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))  # fills the motion subspaces S
    motions = []
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        name = joint.shortname()
        scaling, offset = 1.0, 0.0
        if name == "JointModelMimic":
            mimic = joint.extract()
            scaling, offset = float(mimic.scaling), float(mimic.offset)
        if name not in SUPPORTED_JOINT_TYPES:
            raise UnsupportedJointError(model.names[joint_id], name, SUPPORTED_JOINT_TYPES, user)
        # The motion subspace S = [linear; angular] (6, 1) gives kind and axis for every supported
        # type; a mimic joint's S already carries its scaling.
        s = np.asarray(data.joints[joint_id].S).reshape(6) / (scaling if scaling != 0 else 1.0)
        if np.linalg.norm(s[3:]) > 0.5:
            kind, axis = "revolute", s[3:]
        else:
            kind, axis = "prismatic", s[:3]
        motions.append(
            JointMotion(
                joint_id=joint_id,
                parent_id=int(model.parents[joint_id]),
                placement=np.asarray(model.jointPlacements[joint_id].homogeneous),
                kind=kind,
                axis=axis / np.linalg.norm(axis),
                q_index=int(joint.idx_q),
                scaling=scaling,
                offset=offset,
            )
        )
    return motions

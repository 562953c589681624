"""Hands: a Pinocchio model with fingers, joint limits, kinematics, IK and collision geometry.

A hand is fixed-base in Pinocchio (the palm is the root); its free-floating palm pose in the object
frame is a :class:`~pinograsp.spatial.PalmPose` applied on top. ``q`` always means the finger joint
coordinates, shape (nq,), with coupled (mimic) joints counted once. Hands are built from a URDF and
a metadata YAML by :mod:`pinograsp.hand_loading` (``load_hand``; ``docs/hands.md``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from .conditioning import condition_number, condition_numbers, finger_block_index
from .errors import HandModelError, UnknownNameError, UnsupportedJointError
from .ik import (
    FingerIKResult,
    chain_reach,
    compiled_numeric_finger_ik,
    dlr_finger_ik,
    numeric_finger_ik,
)
from .spatial import PalmPose

#: The hands that pinograsp ships: name -> metadata file relative to ``robots/``.
IK_KINDS = ("numeric", "dlr_analytic")


@dataclass(frozen=True)
class Finger:
    """One finger of a hand.

    Attributes:
        name: e.g. ``"index"``.
        tip_frame: name of the fingertip frame (the centre of the fingertip sphere).
        tip_frame_id: its Pinocchio frame index.
        joint_names: the finger's independent joints, root to tip (mimic joints excluded).
        q_indices: (n,) indices of those joints in the hand's ``q``.
    """

    name: str
    tip_frame: str
    tip_frame_id: int
    joint_names: tuple[str, ...]
    q_indices: np.ndarray


@dataclass(frozen=True)
class CollisionShape:
    """A collision primitive rigidly attached to a joint frame of the hand.

    Attributes:
        name: a label (link or frame name and index).
        joint_id: the Pinocchio joint whose frame carries the shape.
        placement: (4, 4) shape pose in that joint frame.
        geometry: the coal shape.
        is_fingertip: the fingertip sphere of a finger (it is meant to touch the object).
        capsule: for capsules, ``(p0, p1, radius)`` in the joint frame [m] (used by the exact
            signed-distance check), else ``None``.
    """

    name: str
    joint_id: int
    placement: np.ndarray
    geometry: coal.CollisionGeometry
    is_fingertip: bool = False
    capsule: tuple[np.ndarray, np.ndarray, float] | None = None


@dataclass(frozen=True)
class HandKinematics:
    """Fingertip positions and Jacobians at one configuration; built only by :meth:`Hand.kinematics`.

    Attributes:
        q: (nq,) joint coordinates.
        palm: the palm pose (object frame O), or ``None``: O is the palm frame P.
        p_tip_P: (F, 3) [m] fingertip centres in the palm frame.
        J_tip_P: (F, 3, nv) [m/rad] fingertip position Jacobians with the palm's axes.

    ``p_tip_O`` and ``J_tip_O`` (object frame, object-aligned axes) are computed on first use.
    """

    q: np.ndarray
    palm: PalmPose | None
    p_tip_P: np.ndarray
    J_tip_P: np.ndarray
    _block_index: np.ndarray | None = None

    @cached_property
    def p_tip_O(self) -> np.ndarray:
        """(F, 3) [m] fingertip centres in the object frame."""
        return self.p_tip_P if self.palm is None else self.palm.to_object(self.p_tip_P)

    @cached_property
    def J_tip_O(self) -> np.ndarray:
        """(F, 3, nv) fingertip position Jacobians with the object frame's axes."""
        return self.J_tip_P if self.palm is None else self.palm.rotation @ self.J_tip_P

    @property
    def H(self) -> np.ndarray:
        """(3F, nv) hand Jacobian: the fingertip position Jacobians stacked (H of ``docs/hands.md``)."""
        return self.J_tip_O.reshape(-1, self.J_tip_O.shape[-1])

    def condition_number(self) -> float:
        """n_c(H) = sigma_max / sigma_min; ``inf`` when H is rank-deficient.

        Singular values do not change under the palm rotation, so the palm-frame H serves.
        """
        return condition_number(self.J_tip_P, self._block_index)


@dataclass(frozen=True)
class _DLRFingerGeometry:
    """What the closed-form IK of a DLR finger needs, read off the model."""

    base: np.ndarray  # (4, 4) palm -> base frame of the abduction joint
    lengths: tuple[float, float, float]


class Hand:
    """A multi-fingered hand: Pinocchio model, fingers, limits, kinematics, IK and geometry.

    Build with :func:`load_hand`. Public attributes: ``name``, ``model`` (a ``pinocchio.Model``,
    palm as root), ``fingers``, ``fingertip_radius`` [m], ``lower`` and ``upper`` (nq,) limits,
    ``collision_shapes``, ``urdf_path``, ``metadata_path``.
    """

    def __init__(
        self,
        name: str,
        model: pin.Model,
        fingers: tuple[Finger, ...],
        fingertip_radius: float,
        collision_shapes: tuple[CollisionShape, ...],
        ik_kind: str,
        urdf_path: Path,
        metadata_path: Path | None,
    ):
        self.name = name
        self.model = model
        self.fingers = fingers
        self.fingertip_radius = float(fingertip_radius)
        self.collision_shapes = collision_shapes
        self.ik_kind = ik_kind
        #: the IK of :meth:`ik`: "compiled" (the closed form of pinograsp.ik_kernel, the numeric
        #: IK of pinograsp.numeric_ik_kernel) or "numpy" (the references pinograsp.ik.dlr_finger_ik
        #: and numeric_finger_ik with CasADi; the same answers up to rounding)
        self.ik_backend = "compiled"
        self.urdf_path = urdf_path
        self.metadata_path = metadata_path
        self.lower = np.array(model.lowerPositionLimit, dtype=float)
        self.upper = np.array(model.upperPositionLimit, dtype=float)
        self._data = model.createData()
        self._tip_ids = [f.tip_frame_id for f in fingers]
        self._block_index = finger_block_index([f.q_indices for f in fingers], model.nv)
        if ik_kind == "dlr_analytic":
            self._dlr = tuple(self._dlr_geometry(f) for f in fingers)

    def __repr__(self) -> str:
        names = ", ".join(f.name for f in self.fingers)
        return f"Hand({self.name!r}, nq={self.model.nq}, fingers=[{names}])"

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def finger_names(self) -> list[str]:
        return [f.name for f in self.fingers]

    @property
    def joint_names(self) -> list[str]:
        """Names of the nq independent joint coordinates, in q order."""
        names = [""] * self.model.nq
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            if joint.shortname() != "JointModelMimic" and joint.nq == 1:
                names[joint.idx_q] = self.model.names[j]
        return names

    def joint_positions(self, q: np.ndarray) -> dict[str, float]:
        """Every joint's coordinate [rad or m] by name, mimic joints included (q_mimic = s q + o)."""
        out = {}
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            if joint.shortname() == "JointModelMimic":
                mimic = joint.extract()
                out[self.model.names[j]] = float(mimic.scaling * q[joint.idx_q] + mimic.offset)
            elif joint.nq == 1:
                out[self.model.names[j]] = float(q[joint.idx_q])
        return out

    def q_from_joint_positions(self, positions: dict[str, float]) -> np.ndarray:
        """Inverse of :meth:`joint_positions` (mimic joints ignored): (nq,) coordinates."""
        q = self.neutral()
        for name, value in positions.items():
            j = self.model.getJointId(name)
            joint = self.model.joints[j]
            if joint.shortname() != "JointModelMimic":
                q[joint.idx_q] = value
        return q

    @cached_property
    def shape_fingers(self) -> np.ndarray:
        """(K,) the finger that carries each of :attr:`collision_shapes` (-1: the palm or a link
        shared by several fingers)."""
        model = self.model
        out = np.full(len(self.collision_shapes), -1)
        for k, shape in enumerate(self.collision_shapes):
            for i, f in enumerate(self.fingers):
                chain = list(model.supports[model.frames[f.tip_frame_id].parentJoint])[1:]
                if shape.joint_id in chain:
                    out[k] = i
                    break
        return out

    def finger(self, name: str) -> Finger:
        for f in self.fingers:
            if f.name == name:
                return f
        raise UnknownNameError("finger", name, self.finger_names)

    def neutral(self) -> np.ndarray:
        """(nq,) the middle of the joint limits."""
        return (self.lower + self.upper) / 2

    def random_configuration(self, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
        """Uniform samples within the limits, (nq,) or (n, nq)."""
        return rng.uniform(self.lower, self.upper, size=None if n is None else (n, self.nq))

    # ------------------------------------------------------------------ kinematics
    def kinematics(self, q: np.ndarray, palm: PalmPose | None = None) -> HandKinematics:
        """Fingertip centres and their Jacobians at ``q``.

        Args:
            q: (nq,) joint coordinates.
            palm: palm pose in the object frame (default: identity, i.e. the palm frame).
        """
        q = np.asarray(q, dtype=float)
        model, data, lwa = self.model, self._data, pin.LOCAL_WORLD_ALIGNED
        pin.computeJointJacobians(model, data, q)  # runs forward kinematics too
        pin.updateFramePlacements(model, data)
        oMf = data.oMf
        p = np.array([oMf[i].translation for i in self._tip_ids])
        J = np.array([pin.getFrameJacobian(model, data, i, lwa)[:3] for i in self._tip_ids])
        return HandKinematics(q=q, palm=palm, p_tip_P=p, J_tip_P=J, _block_index=self._block_index)

    def tip_jacobians(self, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fingertip centres and Jacobians (palm frame) for a batch of configurations.

        Args:
            qs: (N, nq) joint coordinates.

        Returns:
            ``p_tip_P`` (N, F, 3) [m] and ``J_tip_P`` (N, F, 3, nv).
        """
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        model, data, lwa = self.model, self._data, pin.LOCAL_WORLD_ALIGNED
        n, nf = len(qs), len(self._tip_ids)
        p = np.empty((n, nf, 3))
        J = np.empty((n, nf, 3, model.nv))
        for k, q in enumerate(qs):
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            for i, fid in enumerate(self._tip_ids):
                p[k, i] = data.oMf[fid].translation
                J[k, i] = pin.getFrameJacobian(model, data, fid, lwa)[:3]
        return p, J

    def condition_numbers(self, qs: np.ndarray) -> np.ndarray:
        """n_c(H) for a batch of configurations (N, nq) -> (N,), one batched SVD."""
        _, J = self.tip_jacobians(qs)
        return condition_numbers(J, self._block_index)

    def jacobian_condition_numbers(self, J: np.ndarray) -> np.ndarray:
        """n_c(H) of given stacked Jacobians (N, F, 3, nv) -> (N,) (per-finger blocks when the
        fingers' joints allow it, see :mod:`pinograsp.conditioning`)."""
        return condition_numbers(J, self._block_index)

    def tip_positions(self, q: np.ndarray, palm: PalmPose | None = None) -> np.ndarray:
        """(F, 3) [m] fingertip centres (object frame when ``palm`` is given, else palm frame)."""
        q = np.asarray(q, dtype=float)
        pin.framesForwardKinematics(self.model, self._data, q)
        p = np.array([self._data.oMf[i].translation for i in self._tip_ids])
        return palm.to_object(p) if palm is not None else p

    def hand_jacobian(self, q: np.ndarray, palm: PalmPose | None = None) -> np.ndarray:
        """(3F, nv) hand Jacobian H (``docs/hands.md``) at ``q``."""
        return self.kinematics(q, palm).H

    def frame_placements(self, q: np.ndarray) -> list[pin.SE3]:
        """Joint placements oMi in the palm frame at ``q`` (index = joint id)."""
        pin.forwardKinematics(self.model, self._data, np.asarray(q, dtype=float))
        return list(self._data.oMi)

    def collision_poses(self, q: np.ndarray, palm: PalmPose | None = None) -> np.ndarray:
        """(K, 4, 4) poses of :attr:`collision_shapes` in the object frame (palm frame if no palm)."""
        omi = self.frame_placements(q)
        poses = np.array([omi[s.joint_id].homogeneous @ s.placement for s in self.collision_shapes])
        if palm is not None:
            t = np.eye(4)
            t[:3, :3], t[:3, 3] = palm.rotation, palm.position
            poses = t @ poses
        return poses

    # ------------------------------------------------------------------ inverse kinematics
    @cached_property
    def _finger_functions(self):
        import casadi as ca

        from .casadi_kinematics import CasadiKinematics

        kin = CasadiKinematics(self.model)
        functions = []
        for f in self.fingers:
            qf = ca.SX.sym("q", len(f.q_indices))
            q_full = ca.SX.zeros(self.model.nq)
            q_full[f.q_indices.tolist()] = qf
            p = kin.frame_position(q_full, f.tip_frame)
            functions.append(ca.Function(f"{f.name}_tip", [qf], [p, ca.jacobian(p, qf)]))
        return tuple(functions)

    @cached_property
    def compiled_tree(self):
        """The kinematic tree for the compiled kernels
        (:func:`pinograsp.kinematics_kernel.compiled_tree`), or ``None`` when it has a joint
        they do not support (then Pinocchio and CasADi do the kinematics)."""
        from .kinematics_kernel import compiled_tree

        try:
            return compiled_tree(self.model)
        except UnsupportedJointError:
            return None

    @cached_property
    def _finger_reach(self) -> tuple:
        """Each finger's :func:`~pinograsp.ik.chain_reach` ball (palm frame), or ``None`` each
        when the tree has a joint that is not revolute or prismatic (or a mimic of those)."""
        tree = self.compiled_tree
        if tree is None:
            return (None,) * len(self.fingers)
        model, out = self.model, []
        for f in self.fingers:
            tip = model.frames[f.tip_frame_id]
            chain = np.asarray(model.supports[tip.parentJoint][1:], dtype=np.int64)
            extreme = np.maximum(np.abs(self.lower), np.abs(self.upper))[tree.q_index[chain]]
            travel = np.where(
                tree.revolute[chain], 0.0,
                np.abs(tree.scaling[chain]) * extreme + np.abs(tree.offset[chain]),
            )
            out.append(chain_reach(tree.placement[chain], tip.placement.homogeneous, travel))
        return tuple(out)

    @cached_property
    def _compiled_fingers(self):
        """Each finger's chain for the compiled numeric IK
        (:class:`~pinograsp.numeric_ik_kernel.CompiledFinger`), or ``None`` when the tree has a
        joint the compiled kinematics does not support."""
        from .numeric_ik_kernel import CompiledFinger

        tree = self.compiled_tree
        if tree is None:
            return None
        frames = self.model.frames
        return tuple(
            CompiledFinger(
                tree=tree,
                q_indices=np.asarray(f.q_indices, dtype=np.int64),
                chain=np.asarray(self.model.supports[frames[f.tip_frame_id].parentJoint][1:],
                                 dtype=np.int64),
                nq=self.model.nq,
                tip_joint=np.array([frames[f.tip_frame_id].parentJoint], dtype=np.int64),
                tip_placement=frames[f.tip_frame_id].placement.homogeneous[None].copy(),
            )
            for f in self.fingers
        )

    def _dlr_geometry(self, finger: Finger) -> _DLRFingerGeometry:
        """Check that ``finger`` is a DLR chain and read its base transform and lengths."""
        model = self.model
        chain = [j for j in model.supports[model.frames[finger.tip_frame_id].parentJoint]][1:]
        problem = f"finger {finger.name!r} is not a DLR finger chain (abd, mcp, pip, dip=pip)"
        if len(chain) != 4 or [model.joints[j].shortname() for j in chain] != [
            "JointModelRZ",
            "JointModelRZ",
            "JointModelRZ",
            "JointModelMimic",
        ]:
            raise HandModelError(problem + "; use ik: {kind: numeric}")
        mimic = model.joints[chain[3]].extract()
        if mimic.idx_q != model.joints[chain[2]].idx_q or mimic.scaling != 1 or mimic.offset != 0:
            raise HandModelError(problem + ": the distal joint must mimic the middle one 1:1")
        rx = pin.SE3(pin.utils.rotate("x", np.pi / 2), np.zeros(3)).homogeneous
        placements = [model.jointPlacements[j].homogeneous for j in chain[1:]]
        tip = model.frames[finger.tip_frame_id].placement.homogeneous
        lengths = (placements[1][0, 3], placements[2][0, 3], tip[0, 3])
        expected = [rx] + [pin.SE3(np.eye(3), np.array([a, 0.0, 0.0])).homogeneous for a in lengths]
        if not all(
            np.allclose(a, b, atol=1e-12)
            for a, b in zip(placements + [tip], expected, strict=False)
        ):
            raise HandModelError(problem + ": placements differ from the DH chain")
        return _DLRFingerGeometry(
            base=model.jointPlacements[chain[0]].homogeneous, lengths=tuple(map(float, lengths))
        )

    def finger_ik(
        self,
        finger: str | int,
        p_tip: np.ndarray,
        palm: PalmPose | None = None,
        method: str | None = None,
        tolerance: float | None = None,
        rng: np.random.Generator | None = None,
    ) -> FingerIKResult:
        """Joint angles that put one fingertip centre on each of N targets.

        Args:
            finger: finger name or index.
            p_tip: (N, 3) or (3,) [m] targets for the fingertip centre (object frame when ``palm``
                is given, else the palm frame).
            method: ``"dlr_analytic"`` or ``"numeric"`` (default: the hand's ``ik.kind``).
            tolerance: [m] reach tolerance (default 1e-9 analytic, 1e-6 numeric).
            rng: generator for the numerical solver's restarts.

        Returns:
            a :class:`~pinograsp.ik.FingerIKResult` whose ``q`` holds the finger's own joints
            (in ``Finger.q_indices`` order).
        """
        index = (
            finger if isinstance(finger, int) else self.finger_names.index(self.finger(finger).name)
        )
        f = self.fingers[index]
        p = np.atleast_2d(np.asarray(p_tip, dtype=float))
        if palm is not None:
            p = palm.to_palm(p)
        method = method or self.ik_kind
        lo, hi = self.lower[f.q_indices], self.upper[f.q_indices]
        if method == "dlr_analytic":
            if self.ik_kind != "dlr_analytic":
                raise HandModelError(f"hand {self.name!r} has no closed-form IK; use 'numeric'")
            geo = self._dlr[index]
            p_B = (p - geo.base[:3, 3]) @ geo.base[:3, :3]
            return dlr_finger_ik(p_B, geo.lengths, lo, hi, tolerance=tolerance or 1e-9)
        if method == "numeric":
            compiled = self._compiled_fingers if self.ik_backend == "compiled" else None
            reach = self._finger_reach[index]
            if compiled is not None and rng is None:
                return compiled_numeric_finger_ik(
                    compiled[index], p, lo, hi, tolerance=tolerance or 1e-6, reach=reach
                )
            return numeric_finger_ik(
                self._finger_functions[index], p, lo, hi, rng=rng, tolerance=tolerance or 1e-6,
                reach=reach,
            )
        raise UnknownNameError("IK method", method, IK_KINDS)

    def _dlr_hand_ik(self, p: np.ndarray, tolerance: float | None) -> FingerIKResult:
        """The closed form of every finger for (N, F, 3) palm-frame targets; rows finger-major
        (finger 0's N targets, then finger 1's, ...), each the same as :meth:`finger_ik`'s."""
        n = len(p)
        p_B = np.concatenate(
            [(p[:, i] - geo.base[:3, 3]) @ geo.base[:3, :3] for i, geo in enumerate(self._dlr)]
        )
        lengths, lo, hi = (np.repeat(a, n, axis=0) for a in self._dlr_tables)
        tolerance = tolerance or 1e-9
        if self.ik_backend == "numpy":
            return dlr_finger_ik(p_B, lengths, lo, hi, tolerance=tolerance)
        from .ik_kernel import dlr_ik_into

        q, residual = np.empty_like(p_B), np.empty(len(p_B))
        dlr_ik_into(p_B, lengths, lo, hi, 1e-10, tolerance, q, residual)
        return FingerIKResult(q=q, reachable=residual <= tolerance, residual=residual)

    @cached_property
    def _dlr_tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(F, 3) each finger's lengths, lower and upper limits, for :meth:`_dlr_hand_ik`."""
        return (
            np.array([geo.lengths for geo in self._dlr], dtype=float),
            np.array([self.lower[f.q_indices] for f in self.fingers]),
            np.array([self.upper[f.q_indices] for f in self.fingers]),
        )

    def ik(
        self, p_tips: np.ndarray, palm: PalmPose | None = None, **kwargs
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """IK of every finger at once.

        Args:
            p_tips: (F, 3) or (N, F, 3) [m] fingertip-centre targets.
            palm: palm pose (object frame targets) or ``None`` (palm-frame targets).
            **kwargs: passed to :meth:`finger_ik`.

        Returns:
            ``q`` (N, nq) (unused joints at the neutral value), ``reachable`` (N, F) and
            ``residual`` (N, F) [m]; a leading N axis is dropped when ``p_tips`` is (F, 3).
        """
        p = np.asarray(p_tips, dtype=float)
        single = p.ndim == 2
        p = p[None] if single else p
        n = len(p)
        q = np.tile(self.neutral(), (n, 1))
        reachable = np.zeros((n, len(self.fingers)), dtype=bool)
        residual = np.zeros((n, len(self.fingers)))
        if self.ik_kind == "dlr_analytic" and not kwargs.keys() - {"tolerance"}:
            # every finger's closed form in one call (the per-call cost is numpy's overhead)
            res = self._dlr_hand_ik(p if palm is None else palm.to_palm(p), kwargs.get("tolerance"))
            F = len(self.fingers)
            for i, f in enumerate(self.fingers):
                q[:, f.q_indices] = res.q[i * n : (i + 1) * n]
            reachable[:] = res.reachable.reshape(F, n).T
            residual[:] = res.residual.reshape(F, n).T
            if single:
                return q[0], reachable[0], residual[0]
            return q, reachable, residual
        for i, f in enumerate(self.fingers):
            res = self.finger_ik(i, p[:, i], palm=palm, **kwargs)
            q[:, f.q_indices] = res.q
            reachable[:, i], residual[:, i] = res.reachable, res.residual
        if single:
            return q[0], reachable[0], residual[0]
        return q, reachable, residual

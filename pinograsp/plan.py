"""A grasp as a plan: pre-grasp, grasp and squeeze joint positions, with the squeeze computed.

The squeeze follows the quasi-static model that SynGrasp uses for grasp forces: with the object
rigid and every joint a position servo of stiffness k_j [N m/rad], a joint target offset dq gives
the joint torques tau = K dq, and at rest the fingertips press on the object with contact forces
f whose joint-space image is tau = J^T f (J the (3F, nv) contact-point Jacobian, object axes).
The squeeze chooses the forces first, as a small linear programme, and then the offsets:

    find  alpha >= 0 (F x m pyramid coefficients),  f_i = sum_j alpha_ij e_ij
    min   sum alpha                         (the least total normal force)
    s.t.  G f = 0                           (the forces balance: no net wrench on the object)
          sum_j alpha_ij >= f_n             (every finger presses with at least f_n [N])
          e_ij in a pyramid of mu (1 - margin)   (inside the friction cones with a margin)
          |tau| <= effort,  lo <= q + tau / k <= hi   (torque and joint limits)

and squeeze = grasp + K^-1 J^T f. A grasp without such forces has no balancing squeeze
(``SqueezeError``, or ``GraspPlan.status = "no_squeeze"``). The pre-grasp opens each finger by
moving its contact point out along the surface normal (dq = J_i^+ n_i steps, within the joint
limits) until every shape of the finger is ``clearance`` away from the object.
See ``docs/validation.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.optimize import linprog

from .contact import friction_pyramid, grasp_matrix
from .errors import PinograspError
from .hands import Hand
from .objects import GraspObject
from .spatial import PalmPose


class SqueezeError(PinograspError):
    """No balancing squeeze exists for a grasp."""


@dataclass(frozen=True)
class SqueezeSettings:
    """How the squeeze is chosen.

    Attributes:
        normal_force: [N] least normal force of every contact.
        cone_margin: the forces stay inside pyramids of mu * (1 - cone_margin).
        num_edges: edges of those pyramids.
        pregrasp_clearance: [m] how far the pre-grasp keeps every finger shape from the object.
    """

    normal_force: float = 3.0
    cone_margin: float = 0.25
    num_edges: int = 8
    pregrasp_clearance: float = 0.01


@dataclass(frozen=True)
class GraspPlan:
    """Joint positions of the three phases and the squeeze's planned forces.

    Attributes:
        pregrasp, grasp, squeeze: (nq,) joint coordinates (targets of the position servos).
        forces: (F, 3) [N] planned contact forces on the object (object frame).
        torques: (nv,) [N m] the joint torques that produce them.
        status: ``"ok"``, or ``"no_squeeze"`` (``squeeze`` then equals ``grasp``).
        pregrasp_clear: every finger shape is ``pregrasp_clearance`` away at the pre-grasp.
    """

    pregrasp: np.ndarray
    grasp: np.ndarray
    squeeze: np.ndarray
    forces: np.ndarray
    torques: np.ndarray
    status: str
    pregrasp_clear: bool


def contact_jacobians(
    hand: Hand, q: np.ndarray, palm: PalmPose, normals: np.ndarray
) -> np.ndarray:
    """(F, 3, nv) Jacobians of the contact points (fixed on the distal links at c - r n), object
    axes: J = R (J_v + r [n_P]x J_w), with palm-frame normals n_P."""
    model = hand.model
    data = model.createData()
    pin.computeJointJacobians(model, data, np.asarray(q, float))
    pin.updateFramePlacements(model, data)
    R = palm.rotation
    normals_P = np.asarray(normals, float) @ R
    out = np.empty((len(hand.fingers), 3, model.nv))
    for i, f in enumerate(hand.fingers):
        J6 = pin.getFrameJacobian(model, data, f.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        nx, ny, nz = normals_P[i]
        skew = np.array([[0.0, -nz, ny], [nz, 0.0, -nx], [-ny, nx, 0.0]])
        out[i] = R @ (J6[:3] + hand.fingertip_radius * (skew @ J6[3:]))
    return out


def balancing_forces(
    points: np.ndarray,
    normals: np.ndarray,
    J: np.ndarray,
    mu: float,
    stiffness: np.ndarray,
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    effort: np.ndarray,
    settings: SqueezeSettings,
    torque_scale: float = 1.0,
) -> tuple[np.ndarray, np.ndarray] | None:
    """The squeeze's linear programme (module docstring).

    Args:
        points, normals: (F, 3) contact points [m] and outward unit normals, object frame.
        J: (F, 3, nv) contact-point Jacobians (object axes).
        mu: friction coefficient of the grasp.
        stiffness: (nv,) [N m/rad] joint stiffnesses.
        q, lower, upper: (nv,) grasp joint positions and limits.
        effort: (nv,) [N m] torque limits (inf: none).
        settings: force level, cone margin and pyramid.
        torque_scale: [m] scales the moment rows of G (conditioning only).

    Returns:
        forces (F, 3) [N] and torques (nv,) [N m], or ``None`` when no such forces exist.
    """
    F, m = len(points), int(settings.num_edges)
    edges = friction_pyramid(normals, mu * (1.0 - settings.cone_margin), m)  # (F, m, 3)
    # alpha -> f: block-diagonal (3F, F m)
    E = np.zeros((3 * F, F * m))
    for i in range(F):
        E[3 * i : 3 * i + 3, i * m : (i + 1) * m] = edges[i].T
    G = grasp_matrix(points, torque_scale)
    Jflat = J.reshape(3 * F, -1)
    M = Jflat.T @ E  # alpha -> joint torques (nv, F m)
    normal_rows = np.zeros((F, F * m))
    for i in range(F):
        normal_rows[i, i * m : (i + 1) * m] = -1.0
    tau_hi = np.minimum(effort, stiffness * (upper - q))
    tau_lo = np.maximum(-effort, -stiffness * (q - lower))
    used = np.abs(M).sum(axis=1) > 0  # joints that no contact loads (e.g. outside the fingers)
    A_ub = np.vstack([normal_rows, M[used], -M[used]])
    b_ub = np.concatenate(
        [np.full(F, -settings.normal_force), tau_hi[used], -tau_lo[used]]
    )
    res = linprog(
        np.ones(F * m),
        A_ub=A_ub,
        b_ub=b_ub,
        A_eq=G @ E,
        b_eq=np.zeros(6),
        bounds=(0, None),
        method="highs",
    )
    if res.status != 0:
        return None
    alpha = res.x
    return (E @ alpha).reshape(F, 3), M @ alpha


class GraspPlanner:
    """Pre-grasp and squeeze of grasps of one object by one hand.

    Args:
        hand, obj: the hand and the object.
        mu: the grasp's friction coefficient.
        stiffness: (nv,) [N m/rad] joint stiffnesses (the simulation's servo gains).
        settings: the squeeze's settings.
    """

    def __init__(
        self,
        hand: Hand,
        obj: GraspObject,
        mu: float,
        stiffness: np.ndarray,
        settings: SqueezeSettings | None = None,
    ):
        self.hand, self.object, self.mu = hand, obj, float(mu)
        self.stiffness = np.asarray(stiffness, float)
        if self.stiffness.shape != (hand.model.nv,) or not np.all(self.stiffness > 0):
            raise PinograspError(
                f"stiffness must hold {hand.model.nv} positive values, got {self.stiffness}"
            )
        self.settings = settings or SqueezeSettings()
        self.effort = np.where(
            np.asarray(hand.model.effortLimit) > 0, np.asarray(hand.model.effortLimit), np.inf
        )

    def squeeze(
        self, q: np.ndarray, palm: PalmPose, points: np.ndarray, normals: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(squeeze q, forces (F, 3) [N], torques (nv,) [N m]), or ``None`` without a squeeze."""
        J = contact_jacobians(self.hand, q, palm, normals)
        out = balancing_forces(
            np.asarray(points, float),
            np.asarray(normals, float),
            J,
            self.mu,
            self.stiffness,
            np.asarray(q, float),
            self.hand.lower,
            self.hand.upper,
            self.effort,
            self.settings,
            torque_scale=self.object.max_radius,
        )
        if out is None:
            return None
        forces, torques = out
        return np.asarray(q, float) + torques / self.stiffness, forces, torques

    def finger_clearances(self, q: np.ndarray, palm: PalmPose) -> np.ndarray:
        """(F,) [m] the smallest signed distance of each finger's shapes from the object."""
        from .evaluation import shape_distances  # the evaluator owns the shape geometry

        dist = shape_distances(self.hand, self.object, q, palm)
        out = np.full(len(self.hand.fingers), np.inf)
        for k, finger in enumerate(self.hand.shape_fingers):
            if finger >= 0:
                out[finger] = min(out[finger], dist[k])
        return out

    def pregrasp(
        self, q: np.ndarray, palm: PalmPose, normals: np.ndarray
    ) -> tuple[np.ndarray, bool]:
        """Open every finger until it clears the object by ``pregrasp_clearance``.

        Each fingertip centre is moved back along its contact's outward normal by 0.5 to 4
        times the clearance (IK of the finger, within the joint limits); the first offset that
        clears every shape of the finger wins. A finger that no offset clears is opened by
        coordinate steps of 0.05 rad that increase its clearance the most (at most 40).
        Returns the pre-grasp and whether every finger clears.
        """
        hand, clearance = self.hand, self.settings.pregrasp_clearance
        q = np.asarray(q, float)
        q_pre = q.copy()
        tips_P = hand.tip_positions(q)
        normals_P = np.asarray(normals, float) @ palm.rotation
        clear = self.finger_clearances(q_pre, palm) >= clearance
        for i, f in enumerate(hand.fingers):
            if clear[i]:
                continue
            offsets = clearance * np.array([0.5, 1.0, 1.5, 2.0, 3.0, 4.0])
            targets = tips_P[i] + offsets[:, None] * normals_P[i]
            ik = hand.finger_ik(i, targets)
            for k in np.flatnonzero(ik.reachable):
                trial = q_pre.copy()
                trial[f.q_indices] = ik.q[k]
                if self.finger_clearances(trial, palm)[i] >= clearance:
                    q_pre, clear[i] = trial, True
                    break
        for i, f in enumerate(hand.fingers):
            step = 0.05
            for _ in range(40):
                if clear[i]:
                    break
                best, best_q = self.finger_clearances(q_pre, palm)[i], None
                for j in f.q_indices:
                    for sign in (-1.0, 1.0):
                        trial = q_pre.copy()
                        trial[j] = np.clip(trial[j] + sign * step, hand.lower[j], hand.upper[j])
                        c = self.finger_clearances(trial, palm)[i]
                        if c > best:
                            best, best_q = c, trial
                if best_q is None:
                    break
                q_pre, clear[i] = best_q, best >= clearance
        return q_pre, bool(clear.all())

    def plan(
        self, q: np.ndarray, palm: PalmPose, points: np.ndarray, normals: np.ndarray
    ) -> GraspPlan:
        """The pre-grasp, grasp and squeeze of one grasp."""
        q = np.asarray(q, float)
        points, normals = np.asarray(points, float), np.asarray(normals, float)
        pre, clear = self.pregrasp(q, palm, normals)
        out = self.squeeze(q, palm, points, normals)
        if out is None:
            F, nv = len(points), self.hand.model.nv
            return GraspPlan(pre, q, q.copy(), np.zeros((F, 3)), np.zeros(nv), "no_squeeze", clear)
        squeeze, forces, torques = out
        return GraspPlan(pre, q, squeeze, forces, torques, "ok", clear)

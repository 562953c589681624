"""A grasp as a plan: pre-grasp, grasp and squeeze joint positions, with the squeeze computed.

The squeeze follows the quasi-static model that SynGrasp uses for grasp forces: with the object
rigid and every joint a position servo of stiffness k_j [N m/rad], a joint target offset dq gives
the joint torques tau = K_q dq, and at rest the fingertips press on the object with contact
forces f whose joint-space image is tau = J^T f (J the (3F, nv) contact-point Jacobian, object
axes). Seen at the contacts the servos are springs K = (J K_q^-1 J^T)^+, so an external wrench w
moves the object by u = -(G K G^T)^-1 w and adds df(w) = K G^T u to the contact forces
(:func:`load_responses`). The squeeze chooses the forces first, as a small linear programme
over f (3F,), and then the offsets:

    min   sum_i f_i . d_i                     (the least total normal force; d_i inward)
    s.t.  G f = 0                             (the forces balance: no net wrench)
          f_i . d_i >= f_n                    (every finger presses with at least f_n [N])
          f_i and f_i + df_i(w_k) inside pyramids of mu (1 - margin), for the six test loads
              w_k = +-test_force along x, y, z  (the grasp resists the validation's pushes)
          |tau| <= effort,  lo <= q + tau / k <= hi   (torque and joint limits)

and squeeze = grasp + K_q^-1 J^T f. A grasp without such forces, or so compliant that a test
load turns it by more than ``max_rotation_deg``, has no balancing squeeze
(``GraspPlan.status = "no_squeeze"``; a feasibility violation when ``feasibility.squeeze``). The pre-grasp opens each finger by
moving its contact point out along the surface normal (dq = J_i^+ n_i steps, within the joint
limits) until every shape of the finger is ``clearance`` away from the object.
See ``docs/validation.md``.
"""

from __future__ import annotations

import os
import sys
import threading
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.optimize import linprog

from .contact import DEFAULT_NUM_EDGES, contact_frames, grasp_matrix
from .errors import PinograspError
from .hands import Hand
from .objects import GraspObject
from .spatial import PalmPose


@dataclass(frozen=True)
class SqueezeSettings:
    """How the squeeze is chosen.

    Attributes:
        normal_force: [N] least normal force of every contact.
        cone_margin: the forces stay inside pyramids of mu * (1 - cone_margin).
        num_edges: edges of those pyramids.
        pregrasp_clearance: [m] how far the pre-grasp keeps every finger shape from the object.
        test_force: [N] the squeeze must keep every contact inside its cone under this force on
            the object along +-x, +-y, +-z (the validation's test loads; 0: not required).
        max_rotation_deg: [deg] the test loads may turn the object by at most this much in the
            quasi-static model (a grasp too compliant for that has no squeeze).
    """

    normal_force: float = 2.0
    cone_margin: float = 0.25
    num_edges: int = DEFAULT_NUM_EDGES
    pregrasp_clearance: float = 0.01
    test_force: float = 9.81
    max_rotation_deg: float = 7.5


@dataclass(frozen=True)
class GraspPlan:
    """Joint positions of the three phases and the squeeze's planned forces.

    Attributes:
        pregrasp, grasp, squeeze: (nq,) joint coordinates (targets of the position servos).
        forces: (F, 3) [N] planned contact forces on the object (object frame).
        torques: (nv,) [N m] the joint torques that produce them.
        status: ``"ok"``, or ``"no_squeeze"`` (``squeeze`` then equals ``grasp``).
        pregrasp_clear: every finger shape is ``pregrasp_clearance`` away at the pre-grasp.
        closing_dips: (F,) [m] how much deeper each finger's shapes go into the object on the
            closing path (the joint-space line from ``pregrasp`` to ``grasp`` the simulation
            drives) than at the grasp (:meth:`GraspPlanner.closing_dips`); None if not computed.
    """

    pregrasp: np.ndarray
    grasp: np.ndarray
    squeeze: np.ndarray
    forces: np.ndarray
    torques: np.ndarray
    status: str
    pregrasp_clear: bool
    closing_dips: np.ndarray | None = None


def contact_jacobians(hand: Hand, q: np.ndarray, palm: PalmPose, normals: np.ndarray) -> np.ndarray:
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


def pyramid_faces(normals: np.ndarray, mu: float, num_edges: int) -> np.ndarray:
    """Inequality form of the m-edge friction pyramids: (F, m, 3) rows A with A f >= 0.

    The pyramid of :func:`~pinograsp.contact.friction_pyramid` (edge j at angle 2 pi j / m in
    the tangent plane (t1, t2), inward normal d) is the set of f with, for every face j,
    mu cos(pi/m) (f . d) - cos(phi_j) (f . t1) - sin(phi_j) (f . t2) >= 0, phi_j = (2 j + 1) pi/m.
    """
    d, t1, t2 = contact_frames(normals)
    m = int(num_edges)
    phi = (2 * np.arange(m) + 1) * np.pi / m
    c, s_ = np.cos(phi)[None, :, None], np.sin(phi)[None, :, None]
    return mu * np.cos(np.pi / m) * d[:, None, :] - c * t1[:, None, :] - s_ * t2[:, None, :]


def validation_wrenches(force: float) -> np.ndarray:
    """(6, 6) the validation's external wrenches on the object: force along +-x, +-y, +-z
    through the COM, no moment."""
    W = np.zeros((6, 6))
    for k, axis in enumerate((0, 0, 1, 1, 2, 2)):
        W[k, axis] = force if k % 2 == 0 else -force
    return W


def load_responses(
    points: np.ndarray, J: np.ndarray, stiffness: np.ndarray, wrenches: np.ndarray
) -> tuple[np.ndarray, np.ndarray] | None:
    """Quasi-static response of the contact forces to external wrenches (SynGrasp's model).

    The fingertips are springs of stiffness K = (J K_q^-1 J^T)^+ (3F, 3F) (the joint servos
    seen at the contacts; the contacts themselves rigid). An external wrench w on the object
    displaces it by u = -(G K G^T)^-1 w and changes the contact forces by df = K G^T u, which
    balances w (G df = -w).

    Args:
        points: (F, 3) [m] contact points (object frame, origin at the COM).
        J: (F, 3, nv) contact-point Jacobians (object axes).
        stiffness: (nv,) [N m/rad] joint stiffnesses.
        wrenches: (S, 6) external wrenches [N, N m].

    Returns:
        df (S, F, 3) [N] and u (S, 6) [m, rad], or ``None`` when a load acts along a motion of
        the object that the fingers' stiffness does not restrain.
    """
    F = len(points)
    Jflat = J.reshape(3 * F, -1)
    compliance = Jflat @ (Jflat.T / stiffness[:, None])
    K = np.linalg.pinv(compliance, rcond=1e-10, hermitian=True)
    G = grasp_matrix(points, 1.0)
    GKG = G @ K @ G.T
    # least-norm displacement; a load along an unrestrained motion (e.g. a torque about the axis
    # of a two-finger pinch) has none, and the grasp cannot resist it
    u = -(np.linalg.pinv(GKG, rcond=1e-9, hermitian=True) @ wrenches.T).T  # (S, 6)
    residual = np.abs(u @ GKG.T + wrenches).max()
    if residual > 1e-6 * max(np.abs(wrenches).max(), 1e-12):
        return None
    df = (K @ G.T @ u.T).T.reshape(len(wrenches), F, 3)
    return df, u


@dataclass(frozen=True)
class SqueezeProblem:
    """The squeeze's linear constraints on the contact forces f (3F,) of one grasp.

    ``A_ub f + t * B_ub <= b_ub`` and ``A_eq f = 0`` with t in [0, t_max] the fraction of the
    test loads the forces must resist (``B_ub`` is zero on the rows that do not involve them).
    """

    A_ub: np.ndarray
    B_ub: np.ndarray
    b_ub: np.ndarray
    A_eq: np.ndarray
    cost: np.ndarray  # (3F,) the total normal force is cost @ f
    t_max: float
    J: np.ndarray  # (3F, nv)
    cone_rows: np.ndarray  # (rows,) bool: the friction-cone rows (with or without a load)
    test_force: float = 0.0


def squeeze_problem(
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
) -> SqueezeProblem | None:
    """Build the squeeze's linear programme (module docstring).

    Args:
        points, normals: (F, 3) contact points [m] and outward unit normals, object frame.
        J: (F, 3, nv) contact-point Jacobians (object axes).
        mu: friction coefficient of the grasp.
        stiffness: (nv,) [N m/rad] joint stiffnesses.
        q, lower, upper: (nv,) grasp joint positions and limits.
        effort: (nv,) [N m] torque limits (inf: none).
        settings: force level, cone margin, pyramid and test force.
        torque_scale: [m] scales the moment rows of G (conditioning only).

    Returns:
        the problem, or ``None`` when the test loads cannot be resisted at all (the fingers'
        stiffness leaves a motion of the object unrestrained).
    """
    F = len(points)
    faces = pyramid_faces(normals, mu * (1.0 - settings.cone_margin), settings.num_edges)
    m = faces.shape[1]
    A_cone = np.zeros((F * m, 3 * F))
    for i in range(F):
        A_cone[i * m : (i + 1) * m, 3 * i : 3 * i + 3] = -faces[i]
    inward = -np.asarray(normals, float)
    A_normal = np.zeros((F, 3 * F))
    for i in range(F):
        A_normal[i, 3 * i : 3 * i + 3] = -inward[i]
    Jflat = J.reshape(3 * F, -1)
    tau_hi = np.minimum(effort, stiffness * (upper - q))
    tau_lo = np.maximum(-effort, -stiffness * (q - lower))
    used = np.abs(Jflat).sum(axis=0) > 0  # joints that no contact loads
    rows = [A_cone, A_normal, Jflat.T[used], -Jflat.T[used]]
    rhs = [np.zeros(F * m), np.full(F, -settings.normal_force), tau_hi[used], -tau_lo[used]]
    shifts = [np.zeros(len(r)) for r in rows]
    cone = [np.ones(F * m, bool)] + [np.zeros(len(r), bool) for r in rows[1:]]
    t_max = 1.0
    if settings.test_force > 0:
        # f + t df(w_k) inside the cones for every test load: -A f - t A df <= 0
        response = load_responses(points, J, stiffness, validation_wrenches(settings.test_force))
        if response is None:
            return None
        df, u = response
        turn = float(np.linalg.norm(u[:, 3:], axis=1).max())
        if turn > 0:
            t_max = min(1.0, np.radians(settings.max_rotation_deg) / turn)
        for d in df:
            rows.append(A_cone)
            rhs.append(np.zeros(F * m))
            shifts.append(A_cone @ d.ravel())
            cone.append(np.ones(F * m, bool))
    return SqueezeProblem(
        A_ub=np.vstack(rows),
        B_ub=np.concatenate(shifts),
        b_ub=np.concatenate(rhs),
        A_eq=grasp_matrix(points, torque_scale),
        cost=inward.ravel(),
        t_max=t_max,
        J=Jflat,
        cone_rows=np.concatenate(cone),
        test_force=float(settings.test_force),
    )


#: LP solvers of :func:`squeeze_shortfall`: highspy or scipy's linprog (the reference it was
#: checked against, ``benchmarks/bench_squeeze.py``)
LP_SOLVERS = ("highspy", "scipy")

#: how :class:`GraspPlanner` computes shortfalls: the compiled builder and simplex of
#: :mod:`pinograsp.squeeze_kernel` (HiGHS for a programme it cannot certify), or the numpy
#: problem of :func:`squeeze_problem` solved by one of :data:`LP_SOLVERS`
PLANNER_LP_SOLVERS = ("compiled", *LP_SOLVERS)


def squeeze_shortfall(problem: SqueezeProblem | None, solver: str = "highspy") -> float:
    """[N] how far the best forces stay outside the friction cones (0: the grasp has a squeeze).

    A phase-1 programme: min sigma >= 0 such that every cone row holds up to sigma, with the
    normal-force, torque and joint-limit rows and G f = 0 exact. A grasp whose test loads turn it
    too far is checked at the share t_max of the loads it may take, and (1 - t_max) times the
    test force is added. ``inf`` when no forces meet even the exact rows (or no response).
    """
    if solver not in LP_SOLVERS:
        raise PinograspError(f"unknown LP solver {solver!r}; available: {', '.join(LP_SOLVERS)}")
    if problem is None:
        return float("inf")
    n = problem.A_ub.shape[1]
    slack = -problem.cone_rows.astype(float)[:, None]
    A_ub = np.hstack([problem.A_ub, slack])
    A_eq = np.hstack([problem.A_eq, np.zeros((len(problem.A_eq), 1))])
    cost = np.concatenate([np.zeros(n), [1.0]])
    b_ub = problem.b_ub - problem.t_max * problem.B_ub
    if solver == "scipy":
        res = linprog(
            cost,
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=A_eq,
            b_eq=np.zeros(len(A_eq)),
            bounds=[(None, None)] * n + [(0.0, None)],
            method="highs",
        )
        x = res.x if res.status == 0 else None
    else:
        x = _solve_lp(
            cost=cost,
            A=np.vstack([A_ub, A_eq]),
            row_lower=np.concatenate([np.full(len(A_ub), -np.inf), np.zeros(len(A_eq))]),
            row_upper=np.concatenate([b_ub, np.zeros(len(A_eq))]),
            col_lower=np.concatenate([np.full(n, -np.inf), [0.0]]),
        )
    if x is None:
        return float("inf")
    return float(max(x[-1], 0.0) + (1.0 - problem.t_max) * problem.test_force)


_highs = threading.local()


def _quiet_highs():
    """A ``highspy.Highs`` without output. Its constructor prints a banner on the C level's
    standard output whatever the options (highspy 1.16), so that file descriptor points at
    /dev/null while it runs (once a thread)."""
    import highspy

    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            h = highspy.Highs()
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    h.setOptionValue("output_flag", False)
    h.setOptionValue("presolve", "off")
    return h


def _solve_lp(
    cost: np.ndarray,
    A: np.ndarray,
    row_lower: np.ndarray,
    row_upper: np.ndarray,
    col_lower: np.ndarray,
) -> np.ndarray | None:
    """min cost . x s.t. row_lower <= A x <= row_upper, x >= col_lower: the optimal x, or None.

    HiGHS through ``highspy``, one solver a thread, presolve off: the shortfall LP (16 columns,
    ~320 dense rows) is solved for every force-closure candidate, and there scipy's ``linprog``
    (the same HiGHS, behind its input checks and presolve) takes about 10x longer
    (``benchmarks/bench_squeeze.py``).
    """
    import highspy

    h = getattr(_highs, "solver", None)
    if h is None:
        h = _highs.solver = _quiet_highs()
    inf = highspy.kHighsInf
    columns = np.ascontiguousarray(A.T)
    nonzero = columns != 0
    value = columns[nonzero]
    h.clearModel()
    # the array form of passModel: a HighsLp filled attribute by attribute costs ~0.3 ms more
    status = h.passModel(
        A.shape[1],
        A.shape[0],
        len(value),
        int(highspy.MatrixFormat.kColwise),
        int(highspy.ObjSense.kMinimize),
        0.0,
        np.ascontiguousarray(cost, dtype=float),
        np.maximum(col_lower, -inf),
        np.full(A.shape[1], inf),
        np.maximum(row_lower, -inf),
        np.minimum(row_upper, inf),
        np.concatenate([[0], np.cumsum(nonzero.sum(axis=1))]).astype(np.int32),
        np.nonzero(nonzero)[1].astype(np.int32),
        value,
        np.zeros(A.shape[1], dtype=np.int32),  # every column continuous
    )
    if status == highspy.HighsStatus.kError:  # kWarning: accepted, with a remark on its values
        raise PinograspError(f"HiGHS refused the squeeze LP ({status})")
    h.run()
    if h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
        return None
    return np.asarray(h.getSolution().col_value, float)


def least_squeeze(problem: SqueezeProblem | None) -> tuple[np.ndarray, np.ndarray] | None:
    """Forces (3F,) [N] and torques (nv,) [N m] of the least squeeze that resists the whole
    test loads, or ``None``."""
    if problem is None or problem.t_max < 1.0:
        return None
    res = linprog(
        problem.cost,
        A_ub=problem.A_ub,
        b_ub=problem.b_ub - problem.B_ub,
        A_eq=problem.A_eq,
        b_eq=np.zeros(len(problem.A_eq)),
        bounds=(None, None),
        method="highs",
    )
    if res.status != 0:
        return None
    return res.x, problem.J.T @ res.x


#: the fractions of the closing path (pre-grasp -> grasp) at which :meth:`GraspPlanner.closing_dips`
#: measures the fingers' clearances
CLOSING_SAMPLES = (0.2, 0.4, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95)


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
        self.lp_solver = "compiled"  # one of PLANNER_LP_SOLVERS
        self.uncertified = 0  # programmes the compiled simplex left to HiGHS
        self.effort = np.where(
            np.asarray(hand.model.effortLimit) > 0, np.asarray(hand.model.effortLimit), np.inf
        )

    def problem(
        self, q: np.ndarray, points: np.ndarray, normals: np.ndarray, J: np.ndarray
    ) -> SqueezeProblem | None:
        """The squeeze LP of a grasp, J (F, 3, nv) its contact-point Jacobians (object axes)."""
        return squeeze_problem(
            np.asarray(points, float),
            np.asarray(normals, float),
            np.asarray(J, float),
            self.mu,
            self.stiffness,
            np.asarray(q, float),
            self.hand.lower,
            self.hand.upper,
            self.effort,
            self.settings,
            torque_scale=self.object.max_radius,
        )

    def shortfall(self, q, points, normals, J) -> float:
        """:func:`squeeze_shortfall` [N] of a grasp (0: it has a squeeze), J (F, 3, nv) its
        contact-point Jacobians (object axes); see :meth:`shortfalls`."""
        return float(
            self.shortfalls(
                np.asarray(q, float)[None],
                np.asarray(points, float)[None],
                np.asarray(normals, float)[None],
                np.asarray(J, float)[None],
            )[0]
        )

    def shortfalls(
        self, q: np.ndarray, points: np.ndarray, normals: np.ndarray, J: np.ndarray
    ) -> np.ndarray:
        """(K,) :func:`squeeze_shortfall` [N] of K grasps with the planner's ``lp_solver`` (one
        of :data:`PLANNER_LP_SOLVERS`).

        Args:
            q: (K, nv) grasp joint positions.
            points, normals: (K, F, 3) contact points [m] and outward unit normals, object frame.
            J: (K, F, 3, nv) contact-point Jacobians (object axes).
        """
        if self.lp_solver not in PLANNER_LP_SOLVERS:
            raise PinograspError(
                f"unknown LP solver {self.lp_solver!r}; available: {', '.join(PLANNER_LP_SOLVERS)}"
            )
        if self.lp_solver != "compiled":
            return np.array(
                [
                    squeeze_shortfall(self.problem(*args), self.lp_solver)
                    for args in zip(q, points, normals, J, strict=True)
                ],
                dtype=float,
            )
        from .squeeze_kernel import UNCERTIFIED, squeeze_shortfalls

        s = self.settings
        out, status = squeeze_shortfalls(
            np.ascontiguousarray(points, dtype=float),
            np.ascontiguousarray(normals, dtype=float),
            np.ascontiguousarray(J, dtype=float),
            np.ascontiguousarray(q, dtype=float),
            self.mu * (1.0 - s.cone_margin),
            int(s.num_edges),
            self.stiffness,
            np.asarray(self.hand.lower, float),
            np.asarray(self.hand.upper, float),
            np.asarray(self.effort, float),
            float(s.normal_force),
            float(s.test_force),
            float(np.radians(s.max_rotation_deg)),
            float(self.object.max_radius),
        )
        for k in np.flatnonzero(status == UNCERTIFIED):
            out[k] = squeeze_shortfall(self.problem(q[k], points[k], normals[k], J[k]), "highspy")
            self.uncertified += 1
        return out

    def squeeze(
        self, q: np.ndarray, palm: PalmPose, points: np.ndarray, normals: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(squeeze q, forces (F, 3) [N], torques (nv,) [N m]), or ``None`` without a squeeze."""
        J = contact_jacobians(self.hand, q, palm, normals)
        out = least_squeeze(self.problem(q, points, normals, J))
        if out is None:
            return None
        forces, torques = out
        return np.asarray(q, float) + torques / self.stiffness, forces.reshape(-1, 3), torques

    def finger_clearances(
        self, q: np.ndarray, palm: PalmPose, fingers: list[int] | None = None
    ) -> np.ndarray:
        """(F,) [m] the smallest signed distance of each finger's shapes from the object (only
        ``fingers`` computed when given, the others inf); exact below 5 cm."""
        from .evaluation import shape_distances  # the evaluator owns the shape geometry

        owner = self.hand.shape_fingers
        wanted = np.flatnonzero(owner >= 0)
        if fingers is not None:
            wanted = wanted[np.isin(owner[wanted], fingers)]
        dist = shape_distances(self.hand, self.object, q, palm, shapes=wanted)
        out = np.full(len(self.hand.fingers), np.inf)
        np.minimum.at(out, owner[wanted], dist)
        return out

    def pregrasp(
        self, q: np.ndarray, palm: PalmPose, normals: np.ndarray
    ) -> tuple[np.ndarray, bool]:
        """Open every finger until it clears the object by ``pregrasp_clearance``.

        Each fingertip centre is moved back along its contact's outward normal by 0.5 to 4
        times the clearance (IK of the finger, within the joint limits); the first offset that
        clears every shape of the finger wins. A finger that no offset clears is opened by
        coordinate steps of 0.1 rad that increase its clearance the most (at most 20).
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
                if self.finger_clearances(trial, palm, [i])[i] >= clearance:
                    q_pre, clear[i] = trial, True
                    break
        for i, f in enumerate(hand.fingers):
            step = 0.1
            for _ in range(20):
                if clear[i]:
                    break
                best, best_q = self.finger_clearances(q_pre, palm, [i])[i], None
                for j in f.q_indices:
                    for sign in (-1.0, 1.0):
                        trial = q_pre.copy()
                        trial[j] = np.clip(trial[j] + sign * step, hand.lower[j], hand.upper[j])
                        c = self.finger_clearances(trial, palm, [i])[i]
                        if c > best:
                            best, best_q = c, trial
                if best_q is None:
                    break
                q_pre, clear[i] = best_q, best >= clearance
        return q_pre, bool(clear.all())

    def closing_dips(self, pregrasp: np.ndarray, q: np.ndarray, palm: PalmPose) -> np.ndarray:
        """(F,) [m] for each finger, how much deeper its shapes go into the object on the
        joint-space line from ``pregrasp`` to ``q`` (sampled at :data:`CLOSING_SAMPLES`) than at
        ``q``: max(0, min(clearance(q), 0) - min_t clearance(t)); 0 when the path reaches the
        object only at its end.

        A finger whose closing arc sweeps through the surface touches the object before the
        others and can push the free object out of the hand in the simulation: the duck's
        highest-Q grasps, whose thumbs dip 0.6-1.5 mm, fall out as the hand closes (a dip-free
        pre-grasp alone does not save them; ``docs/best_known.md``, "Session 22").
        """
        pregrasp, q = np.asarray(pregrasp, float), np.asarray(q, float)
        end = np.minimum(self.finger_clearances(q, palm), 0.0)
        path = np.min(
            [self.finger_clearances(pregrasp + t * (q - pregrasp), palm) for t in CLOSING_SAMPLES],
            axis=0,
        )
        return np.maximum(0.0, end - path)

    def plan(
        self, q: np.ndarray, palm: PalmPose, points: np.ndarray, normals: np.ndarray
    ) -> GraspPlan:
        """The pre-grasp, grasp and squeeze of one grasp, with the closing path's dips."""
        q = np.asarray(q, float)
        points, normals = np.asarray(points, float), np.asarray(normals, float)
        pre, clear = self.pregrasp(q, palm, normals)
        dips = self.closing_dips(pre, q, palm)
        out = self.squeeze(q, palm, points, normals)
        if out is None:
            F, nv = len(points), self.hand.model.nv
            return GraspPlan(
                pre, q, q.copy(), np.zeros((F, 3)), np.zeros(nv), "no_squeeze", clear, dips
            )
        squeeze, forces, torques = out
        return GraspPlan(pre, q, squeeze, forces, torques, "ok", clear, dips)

"""The squeeze's shortfall programme of a batch of grasps, built and solved in compiled code.

:func:`pinograsp.plan.squeeze_problem` builds the programme of one grasp in numpy (two
pseudo-inverses, the friction-pyramid rows, the six test loads' shifted rows) and
:func:`pinograsp.plan.squeeze_shortfall` solves it with HiGHS: ~1.3 ms and ~1.3 ms a grasp, for
every force-closure candidate of a run. :func:`squeeze_shortfalls` does the same computation for
a batch in one numba call: it builds the same rows (in the same order, with loops where numpy has
matrix products, so the last bits may differ), keeps of each friction row's seven copies (no load
and the six test loads: the same left-hand side) the one with the least right-hand side, which
alone binds, eliminates G f = 0 through an orthonormal basis of G's null space (f = N z), and
solves min s subject to [A N, -cone] (z, s) <= b - t B, s >= 0 with
:func:`pinograsp.lp_kernel.solve_shortfall_lp`: 10 variables and 76 rows for five fingers
instead of 16 and 321. A programme that the simplex cannot certify is
marked, and the caller solves it with HiGHS (``GraspPlanner.shortfalls``).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .lp_kernel import FAILED, INFEASIBLE, OPTIMAL, solve_shortfall_lp

#: status of one grasp in :func:`squeeze_shortfalls`: solved, no response to the test loads
#: (shortfall inf without a programme), or to be solved by HiGHS
SOLVED, NO_RESPONSE, UNCERTIFIED = 0, 1, 2


@nb.njit(cache=True, nogil=True)
def _pinv_hermitian(A: np.ndarray, rcond: float) -> np.ndarray:
    """numpy's ``pinv(A, rcond, hermitian=True)``: eigenvalues below rcond * max |w| dropped."""
    w, V = np.linalg.eigh(A)
    top = 0.0
    for x in w:
        top = max(top, abs(x))
    cutoff = rcond * top
    n = len(w)
    out = np.zeros((n, n))
    for k in range(n):
        if abs(w[k]) > cutoff:
            inv = 1.0 / w[k]
            for i in range(n):
                vi = V[i, k] * inv
                for j in range(n):
                    out[i, j] += vi * V[j, k]
    return out


@nb.njit(cache=True, nogil=True)
def _grasp_matrix(points: np.ndarray, torque_scale: float) -> np.ndarray:
    """(6, 3F) :func:`pinograsp.contact.grasp_matrix`."""
    F = points.shape[0]
    G = np.zeros((6, 3 * F))
    for i in range(F):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        c = 3 * i
        G[0, c] = G[1, c + 1] = G[2, c + 2] = 1.0
        G[3, c + 1] = -z / torque_scale
        G[3, c + 2] = y / torque_scale
        G[4, c] = z / torque_scale
        G[4, c + 2] = -x / torque_scale
        G[5, c] = -y / torque_scale
        G[5, c + 1] = x / torque_scale
    return G


@nb.njit(cache=True, nogil=True)
def _pyramid_faces(normals: np.ndarray, mu: float, m: int) -> np.ndarray:
    """(F, m, 3) :func:`pinograsp.plan.pyramid_faces` (the frames of
    :func:`pinograsp.contact.contact_frames`)."""
    F = normals.shape[0]
    out = np.empty((F, m, 3))
    for i in range(F):
        d = -normals[i]
        a = np.array([0.0, 1.0, 0.0]) if abs(d[0]) >= 0.9 else np.array([1.0, 0.0, 0.0])
        t1 = np.cross(d, a)
        t1 /= np.sqrt(t1[0] ** 2 + t1[1] ** 2 + t1[2] ** 2)
        t2 = np.cross(d, t1)
        for j in range(m):
            phi = (2 * j + 1) * np.pi / m
            c, s = np.cos(phi), np.sin(phi)
            for k in range(3):
                out[i, j, k] = mu * np.cos(np.pi / m) * d[k] - c * t1[k] - s * t2[k]
    return out


@nb.njit(cache=True, nogil=True)
def _programme(
    points, normals, J, mu, m, stiffness, q, lower, upper, effort, normal_force, test_force,
    max_rotation, torque_scale,
):
    """The reduced programme (M, h) of one grasp and its t_max, or an empty M when the test
    loads cannot be resisted (see :func:`pinograsp.plan.squeeze_problem`)."""
    F = points.shape[0]
    nf = 3 * F
    nv = J.shape[2]
    Jflat = J.reshape(nf, nv)
    faces = _pyramid_faces(normals, mu, m)
    used = np.zeros(nv, dtype=np.bool_)
    for v in range(nv):
        s = 0.0
        for r in range(nf):
            s += abs(Jflat[r, v])
        used[v] = s > 0
    n_used = int(used.sum())
    rows = F * m + F + 2 * n_used
    A = np.zeros((rows, nf))
    b = np.zeros(rows)
    cone = np.zeros(rows)
    # cone rows -faces f <= 0, then the normal rows -(-n) . f <= -f_n, then the torque rows
    for i in range(F):
        for j in range(m):
            r = i * m + j
            for k in range(3):
                A[r, 3 * i + k] = -faces[i, j, k]
            cone[r] = 1.0
    for i in range(F):
        r = F * m + i
        for k in range(3):
            A[r, 3 * i + k] = normals[i, k]  # -inward
        b[r] = -normal_force
    r = F * m + F
    for v in range(nv):
        if used[v]:
            for c in range(nf):
                A[r, c] = Jflat[c, v]
            b[r] = min(effort[v], stiffness[v] * (upper[v] - q[v]))
            r += 1
    for v in range(nv):
        if used[v]:
            for c in range(nf):
                A[r, c] = -Jflat[c, v]
            b[r] = -max(-effort[v], -stiffness[v] * (q[v] - lower[v]))
            r += 1
    t_max = 1.0
    if test_force > 0:
        # the fingertips' stiffness K = (J K_q^-1 J^T)^+ and the object's response to the loads
        compliance = np.zeros((nf, nf))
        for a_ in range(nf):
            for c in range(nf):
                s = 0.0
                for v in range(nv):
                    s += Jflat[a_, v] * Jflat[c, v] / stiffness[v]
                compliance[a_, c] = s
        K = _pinv_hermitian(compliance, 1e-10)
        G = _grasp_matrix(points, 1.0)
        KGt = K @ G.T
        GKG = G @ KGt
        P = _pinv_hermitian(GKG, 1e-9)
        residual = 0.0
        turn = 0.0
        df = np.zeros((6, nf))
        for w in range(6):
            axis = w // 2
            value = test_force if w % 2 == 0 else -test_force
            u = np.empty(6)
            for a_ in range(6):
                u[a_] = -P[a_, axis] * value
            for a_ in range(6):
                s = 0.0
                for c in range(6):
                    s += GKG[a_, c] * u[c]
                s += value if a_ == axis else 0.0
                residual = max(residual, abs(s))
            turn = max(turn, np.sqrt(u[3] ** 2 + u[4] ** 2 + u[5] ** 2))
            for c in range(nf):
                s = 0.0
                for a_ in range(6):
                    s += KGt[c, a_] * u[a_]
                df[w, c] = s
        if residual > 1e-6 * max(abs(test_force), 1e-12):
            return np.zeros((0, 0)), np.zeros(0), 0.0
        if turn > 0:
            t_max = min(1.0, max_rotation / turn)
        # under load w a cone row a . f - s <= 0 becomes a . f - s <= -t a . df_w: the same
        # left-hand side, so of the seven rows only the least right-hand side binds
        for r in range(F * m):
            for w in range(6):
                shift = 0.0
                for c in range(nf):
                    shift += A[r, c] * df[w, c]
                b[r] = min(b[r], -t_max * shift)
    # f = N z with N an orthonormal basis of G's null space (moment rows scaled, as the LP's)
    Geq = _grasp_matrix(points, torque_scale)
    _, sv, Vt = np.linalg.svd(Geq)
    rank = 0
    for x in sv:
        if x > 1e-10 * sv[0]:
            rank += 1
    nz = nf - rank
    M = np.zeros((rows + 1, nz + 1))
    h = np.zeros(rows + 1)
    for r in range(rows):
        if r < F * m:  # a cone row: the three forces of contact r // m
            first = 3 * (r // m)
            last = first + 3
        elif r < F * m + F:  # a normal row
            first = 3 * (r - F * m)
            last = first + 3
        else:  # a torque row: every contact
            first, last = 0, nf
        for k in range(nz):
            s = 0.0
            for c in range(first, last):
                s += A[r, c] * Vt[rank + k, c]
            M[r, k] = s
        M[r, nz] = -cone[r]
        h[r] = b[r]
    M[rows, nz] = -1.0
    return M, h, t_max


@nb.njit(cache=True, nogil=True)
def squeeze_shortfalls(
    points: np.ndarray,
    normals: np.ndarray,
    J: np.ndarray,
    q: np.ndarray,
    mu: float,
    num_edges: int,
    stiffness: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    effort: np.ndarray,
    normal_force: float,
    test_force: float,
    max_rotation: float,
    torque_scale: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Shortfalls [N] of a batch of grasps (:func:`pinograsp.plan.squeeze_shortfall`).

    Args:
        points, normals: (K, F, 3) contact points [m] and outward unit normals, object frame.
        J: (K, F, 3, nv) contact-point Jacobians, object axes.
        q: (K, nv) grasp joint positions.
        mu: the pyramids' coefficient (mu of the grasp times 1 - cone margin).
        num_edges: their edges.
        stiffness, lower, upper, effort: (nv,) [N m/rad], joint limits, [N m] torque limits.
        normal_force, test_force: [N]; max_rotation: [rad]; torque_scale: [m] (G's moment rows).

    Returns:
        shortfall (K,) [N] (inf: no forces meet the exact rows, or no response) and status (K,)
        (:data:`SOLVED`, :data:`NO_RESPONSE`, :data:`UNCERTIFIED`: solve with HiGHS).
    """
    K = points.shape[0]
    out = np.full(K, np.inf)
    status = np.zeros(K, dtype=np.int64)
    for k in range(K):
        M, h, t_max = _programme(
            points[k], normals[k], J[k], mu, num_edges, stiffness, q[k], lower, upper, effort,
            normal_force, test_force, max_rotation, torque_scale,
        )
        if M.shape[0] == 0:
            status[k] = NO_RESPONSE
            continue
        code, s, _ = solve_shortfall_lp(M, h)
        if code == OPTIMAL:
            out[k] = max(s, 0.0) + (1.0 - t_max) * test_force
        elif code == INFEASIBLE:
            out[k] = np.inf
        elif code == FAILED:
            status[k] = UNCERTIFIED
    return out, status

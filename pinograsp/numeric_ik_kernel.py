"""The generic numerical finger IK (:func:`pinograsp.ik.numeric_finger_ik`) compiled (numba).

The reference iterates damped least squares over a batch of targets in numpy, with the fingertip
and its Jacobian from a CasADi function: every iteration costs ~0.1 ms of Python and CasADi calls,
and a target out of reach runs all 31 starts of 60 iterations, so an Allegro candidate took
~37 ms. Here one call runs every start of every target: the same steps in the same order (the
fingertip from :mod:`pinograsp.kinematics_kernel`; the 3x3 damped systems by Gaussian elimination
instead of LAPACK, so the last bits differ), stopping a target once it is reached.
:class:`CompiledFinger` also gives scipy's bounded least-squares polish a compiled fingertip.
``tests/test_numeric_ik_kernel.py`` checks both against the reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from .dense_kernel import solve_in_place
from .kinematics_kernel import CompiledTree, chain_poses, frame_positions, point_jacobian


@nb.njit(cache=True, nogil=True)
def _tip(qf, q_indices, chain, parent, placement, revolute, axis, q_index, scaling, offset,
         tip_joint, tip_placement, q_full, oMi, p, J, Jv, Jw) -> None:
    """Fingertip p (1, 3) and its Jacobian J (3, n) in the finger's joints qf (n,) (the other
    coordinates zero, as the reference's CasADi function has them); only the joints of
    ``chain`` (root to the fingertip's joint) are posed."""
    q_full[:] = 0.0
    for a in range(q_indices.shape[0]):
        q_full[q_indices[a]] = qf[a]
    chain_poses(q_full, chain, parent, placement, revolute, axis, q_index, scaling, offset, oMi)
    frame_positions(oMi, tip_joint, tip_placement, p)
    point_jacobian(oMi, parent, revolute, axis, q_index, scaling, tip_joint[0], p[0], Jv, Jw)
    for a in range(q_indices.shape[0]):
        for i in range(3):
            J[i, a] = Jv[i, q_indices[a]]


@nb.njit(cache=True, nogil=True)
def _dls(J, err, damping, blocked, dq, A, x) -> None:
    """dq = J^T (J J^T + damping^2 I)^-1 err with the ``blocked`` columns of J zeroed (A (3, 3)
    and x (3,) scratch)."""
    n = J.shape[1]
    for i in range(3):
        for j in range(3):
            s = 0.0
            for a in range(n):
                if not blocked[a]:
                    s += J[i, a] * J[j, a]
            A[i, j] = s + (damping * damping if i == j else 0.0)
    x[:] = err
    solve_in_place(A, x, 0.0)  # damped: positive definite
    for a in range(n):
        if blocked[a]:
            dq[a] = 0.0
        else:
            dq[a] = J[0, a] * x[0] + J[1, a] * x[1] + J[2, a] * x[2]


@nb.njit(cache=True, nogil=True)
def dls_starts(
    targets, starts, lower, upper, max_iterations, damping, tolerance, q_indices, chain, nq,
    parent, placement, revolute, axis, q_index, scaling, offset, tip_joint, tip_placement,
    best_q, best_res,
) -> None:
    """Damped least squares from each start of each target, as the reference's loop.

    Args:
        targets: (M, 3) [m] fingertip targets (palm frame).
        starts: (M, A, n) the starts of each target, in order; a target stops at the first
            start after which its best residual is within ``tolerance``.
        lower, upper: (n,) the finger's joint limits.
        max_iterations, damping, tolerance: as :func:`pinograsp.ik.numeric_finger_ik`'s.
        q_indices: (n,) the finger's coordinates in q (nq,); chain: the joints from the root to
            the fingertip's (parents first); the tree arrays and the fingertip
            frame (``tip_joint`` (1,), ``tip_placement`` (1, 4, 4)) of
            :mod:`pinograsp.kinematics_kernel`.
        best_q, best_res: (M, n), (M,) in/out: the best configuration so far and its residual.
    """
    M, A, n = starts.shape
    q_full = np.zeros(nq)
    oMi = np.empty((parent.shape[0], 4, 4))
    p = np.empty((1, 3))
    J = np.empty((3, n))
    Jv = np.empty((3, nq))
    Jw = np.empty((3, nq))
    err = np.empty(3)
    A3 = np.empty((3, 3))
    x3 = np.empty(3)
    dq = np.empty(n)
    blocked = np.zeros(n, dtype=np.bool_)
    free = np.zeros(n, dtype=np.bool_)
    q = np.empty(n)
    for m in range(M):
        for a in range(A):
            if best_res[m] <= tolerance:
                break
            q[:] = starts[m, a]
            for _ in range(max_iterations):
                _tip(q, q_indices, chain, parent, placement, revolute, axis, q_index, scaling,
                     offset, tip_joint, tip_placement, q_full, oMi, p, J, Jv, Jw)
                for i in range(3):
                    err[i] = targets[m, i] - p[0, i]
                res = np.sqrt(err[0] ** 2 + err[1] ** 2 + err[2] ** 2)
                if res <= tolerance * 1e-2:
                    break
                _dls(J, err, damping, free, dq, A3, x3)
                any_blocked = False
                for b in range(n):
                    blocked[b] = (q[b] <= lower[b] and dq[b] < 0) or (q[b] >= upper[b] and dq[b] > 0)
                    any_blocked = any_blocked or blocked[b]
                if any_blocked:
                    _dls(J, err, damping, blocked, dq, A3, x3)
                for b in range(n):
                    q[b] = min(max(q[b] + dq[b], lower[b]), upper[b])
            _tip(q, q_indices, chain, parent, placement, revolute, axis, q_index, scaling,
                 offset, tip_joint, tip_placement, q_full, oMi, p, J, Jv, Jw)
            res = np.sqrt(
                (targets[m, 0] - p[0, 0]) ** 2 + (targets[m, 1] - p[0, 1]) ** 2
                + (targets[m, 2] - p[0, 2]) ** 2
            )
            if res < best_res[m]:
                best_q[m] = q
                best_res[m] = res


@nb.njit(cache=True, nogil=True)
def tip_and_jacobian(qf, q_indices, chain, nq, parent, placement, revolute, axis, q_index,
                     scaling, offset, tip_joint, tip_placement):
    """(p (3,), J (3, n)): one fingertip and its Jacobian, for the polish."""
    n = q_indices.shape[0]
    p = np.empty((1, 3))
    J = np.empty((3, n))
    _tip(qf, q_indices, chain, parent, placement, revolute, axis, q_index, scaling, offset,
         tip_joint, tip_placement, np.zeros(nq), np.empty((parent.shape[0], 4, 4)), p, J,
         np.empty((3, nq)), np.empty((3, nq)))
    return p[0], J


@dataclass(frozen=True)
class CompiledFinger:
    """One finger's chain for the kernels: its coordinates and fingertip frame in a tree."""

    tree: CompiledTree
    q_indices: np.ndarray  # (n,) int64
    chain: np.ndarray  # (c,) int64: the joints from the root to the fingertip's, parents first
    nq: int
    tip_joint: np.ndarray  # (1,) int64
    tip_placement: np.ndarray  # (1, 4, 4)

    def args(self) -> tuple:
        t = self.tree
        return (
            self.q_indices, self.chain, self.nq, t.parent, t.placement, t.revolute, t.axis, t.q_index,
            t.scaling, t.offset, self.tip_joint, self.tip_placement,
        )

    def fk_jacobian(self, qf: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The reference's ``fk_jacobian`` for one configuration (n,): p (3,), J (3, n)."""
        return tip_and_jacobian(np.ascontiguousarray(qf, dtype=float), *self.args())

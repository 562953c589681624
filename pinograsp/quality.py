"""Grasp quality: Ferrari-Canny epsilon, force closure, the wrench-space volume, SynGrasp-style indices.

The objective Q that combines them lives in :mod:`pinograsp.objectives`.

Conventions (``docs/quality.md``): point contacts with Coulomb friction linearised by m-edge pyramids
(:mod:`pinograsp.contact`), primitive wrenches w = [f, (p x f)/L] with L the torque scale.

- ``ferrari_canny(..., norm="L1")``: the radius of the largest origin-centred ball inside the convex
  hull of all primitive wrenches (the contact normal forces sum to at most 1); 0 when the origin is
  not strictly inside, rank-deficient wrench sets included.
- ``norm="Linf"``: the same ball in the Minkowski sum over contacts of conv({0} u {w_i1..w_im})
  (each contact's normal force at most 1).

Torque scale. Scaling L by s > 1 shrinks the torque coordinates of every wrench by 1/s, so
``eps(s L) <= eps(L) <= s eps(L)``; ``torque_scale=None`` takes the largest distance of a contact
point from the origin (the COM), which equals the object's max radius for contacts on a sphere; the
grasp evaluator passes the object's max radius (GraspIt!'s convention) explicitly.

The qhull-built references (``epsilon_of_wrenches``, ``epsilon_linf_hull``, ``wrench_hull``) live
in :mod:`pinograsp.wrench_hull` and are re-exported here: epsilon never lets a qhull error escape
(a wrench set of rank < 6 gives 0 before qhull runs, qhull runs with ``QJ``, any remaining
failure is 0 with a :class:`DegenerateWrenchWarning`).
"""

from __future__ import annotations

import numpy as np

from .contact import (
    DEFAULT_MU,
    DEFAULT_NUM_EDGES,
    check_contacts,
    grasp_matrix,
    primitive_wrenches,
)
from .errors import QualityInputError, UnknownNameError
from .wrench_hull import (  # noqa: F401  (the qhull references, re-exported where they were)
    _RANK_RTOL,
    DegenerateWrenchWarning,
    _full_rank,
    _hull_vertices,
    epsilon_linf_hull,
    epsilon_of_wrenches,
    wrench_hull,
)


def _default_torque_scale(points: np.ndarray, torque_scale: float | None) -> float:
    if torque_scale is not None:
        if not torque_scale > 0:
            raise QualityInputError(f"torque_scale must be > 0, got {torque_scale}")
        return float(torque_scale)
    radius = float(np.linalg.norm(points, axis=1).max())
    return radius if radius > 0 else 1.0


#: default force-closure tolerance, relative to the largest primitive wrench norm
FORCE_CLOSURE_RTOL = 1e-6


def force_closure_epsilon(W: np.ndarray, rtol: float = FORCE_CLOSURE_RTOL) -> float:
    """epsilon of conv(W), or 0 when it does not exceed ``rtol`` times the largest ||w||.

    qhull's joggled hull gives epsilon ~ 1e-11 where the origin lies on the hull's boundary
    (a wrench set that only spans a half-space); those grasps are not force closure.
    """
    eps = epsilon_of_wrenches(W)
    return eps if clears_force_closure(eps, W, rtol) else 0.0


def clears_force_closure(eps: float, W: np.ndarray, rtol: float = FORCE_CLOSURE_RTOL) -> bool:
    """The force-closure rule: epsilon (of conv(W)) > 0 and > rtol times the largest ||w||."""
    return eps > 0 and eps > rtol * float(np.sqrt((W * W).sum(axis=1).max()))


def origin_distance_to_hull(W: np.ndarray) -> float:
    """Distance from the origin to conv(W), W (n, d): 0 inside, the force-closure deficit outside.

    min ||W^T l|| over l >= 0 with sum l = 1, solved as a non-negative least squares (scipy's
    ``nnls``) with the sum weighted 1e3 times the largest |w| (the constraint then holds to about
    1e-6 relative, far below what the score of an infeasible candidate needs). Units: those of W.
    """
    from scipy.optimize import nnls

    W = np.asarray(W, dtype=float)
    weight = 1e3 * max(float(np.abs(W).max()), 1e-300)
    A = np.vstack([W.T, np.full(len(W), weight)])
    b = np.zeros(W.shape[1] + 1)
    b[-1] = weight
    lam, _ = nnls(A, b, maxiter=50 * len(W))
    return float(np.linalg.norm(W.T @ lam))


def origin_strictly_inside(W: np.ndarray, tol: float = 1e-9) -> bool:
    """An independent LP test of force closure: the origin is strictly inside conv(W).

    True iff rank(W) = dim and some convex combination of all wrenches with every weight at
    least t > tol sums to zero (max t s.t. sum l_i w_i = 0, sum l_i = 1, l_i >= t).
    """
    from scipy.optimize import linprog

    n, dim = W.shape
    if n <= dim or not _full_rank(W):
        return False
    c = np.zeros(n + 1)
    c[-1] = -1.0
    A_eq = np.zeros((dim + 1, n + 1))
    A_eq[:dim, :n] = W.T
    A_eq[dim, :n] = 1.0
    b_eq = np.zeros(dim + 1)
    b_eq[dim] = 1.0
    A_ub = np.hstack([-np.eye(n), np.ones((n, 1))])  # t - l_i <= 0
    res = linprog(
        c,
        A_ub=A_ub,
        b_ub=np.zeros(n),
        A_eq=A_eq,
        b_eq=b_eq,
        bounds=[(0, None)] * n + [(None, None)],
        method="highs",
    )
    return res.status == 0 and -res.fun > tol


def wrench_space_volume(W: np.ndarray) -> float:
    """6-D volume of conv(W), W (n, 6) (GraspIt!'s volume metric); 0 when rank(W) < 6.

    Units: (N per unit normal force)^3 (N m / L)^3. Invariant under rotating the whole grasp.
    """
    hull = wrench_hull(W, "volume")
    return 0.0 if hull is None else float(hull.volume)


def epsilon_linf(W_per_contact: np.ndarray) -> float:
    """epsilon of the Minkowski sum over contacts of conv({0} u W_i), W_per_contact (k, m, 6):
    the expanding polytope on the sum's support function (:func:`pinograsp.closest_facet.
    epsilon_linf`, milliseconds), equal to :func:`epsilon_linf_hull` (seconds)."""
    from .closest_facet import epsilon_linf as by_support

    return by_support(W_per_contact)


def ferrari_canny(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float = DEFAULT_MU,
    num_edges: int = DEFAULT_NUM_EDGES,
    torque_scale: float | None = None,
    norm: str = "L1",
) -> float:
    """Ferrari-Canny epsilon of a grasp.

    Args:
        points: (k, 3) [m] contact points in the object frame (origin at the COM).
        normals: (k, 3) outward unit normals.
        mu: friction coefficient (0: frictionless).
        num_edges: edges per friction pyramid.
        torque_scale: L [m]; ``None``: the largest ||p_i|| (see the module docstring).
        norm: ``"L1"`` (the default epsilon of ``docs/quality.md``) or ``"Linf"``.

    Returns:
        epsilon >= 0 (in the units of the normalised wrenches: newtons per unit normal force).
    """
    p, n = check_contacts(points, normals)
    L = _default_torque_scale(p, torque_scale)
    W = primitive_wrenches(p, n, mu, num_edges, L)
    if norm == "L1":
        return epsilon_of_wrenches(W)
    if norm == "Linf":
        return epsilon_linf(W.reshape(len(p), -1, 6))
    raise UnknownNameError("epsilon norm", norm, ["L1", "Linf"])


def is_force_closure(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float = DEFAULT_MU,
    num_edges: int = DEFAULT_NUM_EDGES,
    rtol: float = FORCE_CLOSURE_RTOL,
) -> bool:
    """True when the (linearised) contact wrenches positively span R^6: epsilon clearly above
    zero (more than ``rtol`` times the largest wrench norm; see :func:`force_closure_epsilon`)."""
    p, n = check_contacts(points, normals)
    W = primitive_wrenches(p, n, mu, num_edges, _default_torque_scale(p, None))
    return force_closure_epsilon(W, rtol) > 0


# ---------------------------------------------------------------------- SynGrasp-style indices
def _singular_values(A: np.ndarray) -> np.ndarray:
    return np.linalg.svd(A, compute_uv=False)


def min_singular_value_G(points: np.ndarray, torque_scale: float | None = None) -> float:
    """sigma_min(G) of the grasp matrix G (6, 3k) (Roa & Suarez's Q_MSV); 0 if rank < 6."""
    p = np.asarray(points, float)
    sv = _singular_values(grasp_matrix(p, _default_torque_scale(p, torque_scale)))
    return float(sv[-1]) if len(sv) == 6 else 0.0


def isotropy_index_G(points: np.ndarray, torque_scale: float | None = None) -> float:
    """sigma_min(G) / sigma_max(G) in [0, 1] (Q_IGI; 1 is isotropic)."""
    p = np.asarray(points, float)
    sv = _singular_values(grasp_matrix(p, _default_torque_scale(p, torque_scale)))
    return float(sv[-1] / sv[0]) if len(sv) == 6 and sv[0] > 0 else 0.0


def hand_object_jacobian(
    points: np.ndarray, H: np.ndarray, torque_scale: float | None = None
) -> np.ndarray:
    """H_oh = (G^T)^+ H (6, nq): joint velocities -> object twist [v; L omega] (Roa & Suarez 2015).

    Args:
        points: (k, 3) [m] contact points.
        H: (3k, nq) hand Jacobian (contact-point velocities, object-frame axes).
    """
    p = np.asarray(points, float)
    G = grasp_matrix(p, _default_torque_scale(p, torque_scale))
    if H.shape[0] != G.shape[1]:
        raise QualityInputError(f"H has {H.shape[0]} rows, expected 3k = {G.shape[1]}")
    return np.linalg.pinv(G.T) @ H


def manipulability_ellipsoid_volume(points, H, torque_scale=None) -> float:
    """sqrt(det(H_oh H_oh^T)) (Q_VME): proportional to the volume of the object-velocity
    ellipsoid produced by unit joint velocities; 0 when H_oh has rank < 6."""
    sv = _singular_values(hand_object_jacobian(points, H, torque_scale))
    return float(np.prod(sv)) if len(sv) == 6 else 0.0


def distance_to_singular_configurations(points, H, torque_scale=None) -> float:
    """sigma_min(H_oh) (Q_DSC): 0 at a singular hand-object configuration."""
    sv = _singular_values(hand_object_jacobian(points, H, torque_scale))
    return float(sv[-1]) if len(sv) == 6 else 0.0


def uniformity_of_transformation(points, H, torque_scale=None) -> float:
    """sigma_max(H_oh) / sigma_min(H_oh) >= 1 (Q_UOT; 1 is best, inf when singular)."""
    sv = _singular_values(hand_object_jacobian(points, H, torque_scale))
    if len(sv) < 6 or sv[-1] <= _RANK_RTOL * sv[0]:
        return float("inf")
    return float(sv[0] / sv[-1])


def facet_member_sets(W: np.ndarray, hull, count: int, tol: float = 1e-7) -> list:
    """The wrench index sets of the ``count`` hull facets closest to the origin.

    qhull's joggled (``QJ``) triangulation splits a facet with more than six coplanar wrenches
    into many simplices; here each simplex's plane collects every wrench within ``tol`` (relative)
    of it, equal sets are merged, and sets whose wrenches do not span a 5-dimensional plane are
    dropped (their least-squares plane would be ill-defined).
    """
    offsets = -hull.equations[:, -1]
    scale = float(np.abs(W).max())
    sets, seen = [], set()
    for k in np.argsort(offsets):
        u, h = hull.equations[k, :6], offsets[k]
        idx = np.flatnonzero(W @ u >= h - tol * scale)
        key = tuple(idx)
        if key in seen:
            continue
        seen.add(key)
        centred = W[idx] - W[idx].mean(axis=0)
        if len(idx) < 6 or np.linalg.matrix_rank(centred, tol=1e-9 * scale) < 5:
            continue
        sets.append(idx)
        if len(sets) == count:
            break
    return sets

"""The wrench hull by qhull: the reference ε of a wrench set and of the L-infinity set.

:func:`epsilon_of_wrenches` builds all of conv(W) (``ConvexHull(W, "QJ")``) to read the facet
nearest the origin; :func:`epsilon_linf_hull` the Minkowski sum's hull. They are the references of
the expanding polytope (:mod:`pinograsp.closest_facet`), which falls back on them for a set it
cannot decide; :mod:`pinograsp.quality` builds its measures on them (``docs/quality.md``).

epsilon never lets a qhull error escape: a wrench set of rank < 6 gives 0 before qhull runs, and
qhull runs with ``QJ`` (joggled input: no precision failures, the same epsilon to ~1e-9); any
remaining qhull failure is reported as 0 with a :class:`DegenerateWrenchWarning`.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .errors import QualityInputError

_RANK_RTOL = 1e-9


class DegenerateWrenchWarning(UserWarning):
    """qhull could not build the wrench hull; epsilon was reported as 0."""


def _full_rank(W: np.ndarray) -> bool:
    sv = np.linalg.svd(W, compute_uv=False)
    return len(sv) == W.shape[1] and sv[-1] > _RANK_RTOL * sv[0]


def wrench_hull(W: np.ndarray, what: str = "epsilon"):
    """qhull's joggled hull of W (n, 6), or None when rank(W) < 6 or qhull fails (then with a
    :class:`DegenerateWrenchWarning` saying that ``what`` is reported as 0).

    Raises:
        QualityInputError: W is not a finite (n, 6) array.
    """
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[1] != 6:
        raise QualityInputError(f"a wrench set must have shape (n, 6), got {W.shape}")
    if not np.isfinite(W).all():
        raise QualityInputError("the wrench set contains NaN or infinity")
    if len(W) <= W.shape[1] or not _full_rank(W):
        return None
    try:
        return ConvexHull(W, qhull_options="QJ")
    except (QhullError, ValueError) as exc:
        warnings.warn(
            f"qhull failed on the wrench set ({exc}); {what} = 0",
            DegenerateWrenchWarning,
            stacklevel=3,
        )
        return None


def epsilon_of_wrenches(W: np.ndarray) -> float:
    """Largest origin-centred ball radius inside conv(W), W (n, 6); 0 if the origin is not inside.

    The hull is built of W / max|W| and its epsilon scaled back (epsilon is homogeneous of degree
    1): qhull's joggle is absolute, ~1e-11, so a wrench set of magnitude 1e-12 would otherwise get
    an epsilon that is mostly joggle.
    """
    W = np.asarray(W, dtype=float)
    scale = float(np.abs(W).max(initial=0.0)) if np.isfinite(W).all() else 1.0
    scale = scale if scale > 0 else 1.0
    hull = wrench_hull(W / scale, "epsilon")
    if hull is None:
        return 0.0
    # facets: unit normal . x + offset <= 0 inside; the origin is strictly inside iff offsets < 0
    worst = float(hull.equations[:, -1].max())
    return -worst * scale if worst < 0 else 0.0


def _hull_vertices(points: np.ndarray) -> np.ndarray:
    """Vertices of conv(points), computed in the affine span of the points (any dimension)."""
    centre = points.mean(axis=0)
    x = points - centre
    u, s, vt = np.linalg.svd(x, full_matrices=False)
    rank = int(np.sum(s > _RANK_RTOL * max(s[0], 1e-300)))
    if rank == 0:
        return points[:1]
    if rank == 1:
        t = x @ vt[0]
        return points[[np.argmin(t), np.argmax(t)]]
    coords = x @ vt[:rank].T
    if len(points) <= rank + 1:
        return points
    try:
        hull = ConvexHull(coords, qhull_options="QJ")
    except (QhullError, ValueError):
        return points
    return points[np.unique(hull.vertices)]


def epsilon_linf_hull(W_per_contact: np.ndarray) -> float:
    """:func:`pinograsp.quality.epsilon_linf` from the sum's full hull: the sums of the contacts' vertex sets,
    pruned to hull vertices after each contact, then qhull (the reference)."""
    acc = np.zeros((1, W_per_contact.shape[-1]))
    for W_i in W_per_contact:
        # equal generators (all m edges of a frictionless contact) would multiply the points
        cap = np.unique(np.vstack([np.zeros((1, W_i.shape[-1])), W_i]), axis=0)
        acc = _hull_vertices((acc[:, None, :] + cap[None, :, :]).reshape(-1, W_i.shape[-1]))
    return epsilon_of_wrenches(acc)

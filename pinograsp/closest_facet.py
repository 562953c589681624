"""Ferrari-Canny epsilon without the full hull: an expanding polytope certified by support queries.

epsilon of a wrench set W (n, 6) is the distance from the origin to the nearest facet of conv(W)
(``docs/quality.md``). qhull builds all of conv(W) (about 2,000 facets for 5 contacts x 8 edges) to
use one facet. This module grows a polytope P = conv(S), S a subset of W, from a 6-simplex:

1. take the facet of P nearest the origin (unit normal u, offset b: u.x + b <= 0 inside P);
2. query conv(W)'s support in u: ``i = argmax_i u.w_i``;
3. if ``u.w_i + b <= tol`` the facet's hyperplane supports conv(W) (every wrench on its inner
   side): it is conv(W)'s nearest facet, since conv(S) lies inside conv(W) and the origin's
   distance to P's boundary (-b) cannot exceed that to conv(W)'s; stop;
4. otherwise add w_i to S (beneath-beyond: the facets of P that see w_i are replaced by cones from
   w_i over their horizon ridges) and repeat.

Step 3 makes the answer exact when it stops, up to ``tol`` (1e-10 of the largest ||w||), whether or
not the origin is inside (b >= 0 then certifies that it is not: epsilon 0). It is the
expanding-polytope algorithm of GJK/EPA and, for this measure, Zheng's ("An efficient algorithm for
a grasp quality measure", IEEE T-RO 2013); it adds a median 8 of the 40 wrenches (at most ~20). The loop is compiled with numba
(:mod:`pinograsp.closest_facet_kernel`; ``closest_facets`` runs chunks of a batch of wrench sets
in threads, each set independent, so the result does not depend on the number of threads). Where it cannot decide (more than 64 wrenches, a
nearly flat facet that a tolerance cannot place) it says so (:data:`FAILED`) and the caller uses
qhull; a wrench set whose affine hull is not 6-D has epsilon 0 (:data:`FLAT`).
"""

from __future__ import annotations

import numpy as np

from .errors import QualityInputError

#: status codes of :func:`closest_facets`
CERTIFIED, FLAT, FAILED = 0, 1, 2

#: the certificate's tolerance, relative to the largest ||w|| (qhull's joggle is ~1e-11)
CERTIFICATE_RTOL = 1e-10

#: the most wrenches a set may have on the compiled path (``closest_facet_kernel.MAX_POINTS``:
#: a ridge is keyed by its five point indices, 12 bits each)
MAX_WRENCHES = 4096

_pools: dict = {}


def _pool(threads: int):
    from concurrent.futures import ThreadPoolExecutor

    if threads not in _pools:
        _pools[threads] = ThreadPoolExecutor(max_workers=threads)
    return _pools[threads]


def closest_facets_with_counts(W: np.ndarray, threads: int = 1):
    """As :func:`closest_facets`, plus (B, 2) counts: support queries made, most facets held."""
    from .closest_facet_kernel import closest_facets_into

    W = np.ascontiguousarray(W, dtype=float)
    if W.ndim != 3 or W.shape[2] != 6:
        raise QualityInputError(f"wrench sets must have shape (B, n, 6), got {W.shape}")
    if not np.isfinite(W).all():
        raise QualityInputError("a wrench set contains NaN or infinity")
    B = len(W)
    status = np.empty(B, dtype=np.int64)
    offsets = np.empty(B)
    normals = np.zeros((B, 6))
    verts = np.full((B, 6), -1, dtype=np.int64)
    info = np.zeros((B, 2), dtype=np.int64)
    out = (status, offsets, normals, verts, info)
    chunks = max(1, min(int(threads), B // 4))  # at least 4 sets (~0.2 ms each) a thread
    if chunks == 1:
        closest_facets_into(W, CERTIFICATE_RTOL, *out)
    else:  # each set is independent: the same numbers for any number of threads
        bounds = np.linspace(0, B, chunks + 1).astype(int)
        jobs = [
            _pool(chunks).submit(
                closest_facets_into, W[lo:hi], CERTIFICATE_RTOL, *(a[lo:hi] for a in out)
            )
            for lo, hi in zip(bounds[:-1], bounds[1:], strict=True)
        ]
        for job in jobs:
            job.result()
    return out


def closest_facets(W: np.ndarray, threads: int = 1):
    """The nearest facet of conv(W_b) for a batch of wrench sets.

    Args:
        W: (B, n, 6) wrench sets (n <= :data:`MAX_WRENCHES`, finite).
        threads: threads sharing the batch (the kernel releases the GIL).

    Returns:
        status (B,) int (:data:`CERTIFIED`, :data:`FLAT`, :data:`FAILED`), offset b (B,) of the
        nearest facet (u.x + b <= 0 inside; epsilon = -b where b < 0), its unit normal u (B, 6)
        and its six wrench indices (B, 6; -1 where not certified).
    """
    return closest_facets_with_counts(W, threads)[:4]


def epsilons(W: np.ndarray, threads: int = 1) -> np.ndarray:
    """epsilon of conv(W_b) for a batch (B, n, 6), as :func:`pinograsp.wrench_hull.epsilon_of_wrenches`
    computes it from the full hull (0 when the origin is not strictly inside); the sets the
    expanding polytope cannot decide, and sets of more than 64 wrenches, go to qhull."""
    from .wrench_hull import epsilon_of_wrenches

    W = np.asarray(W, dtype=float)
    n = W.shape[1]
    if n > MAX_WRENCHES:
        return np.array([epsilon_of_wrenches(w) for w in W])
    status, offsets, _, _ = closest_facets(W, threads)
    eps = np.where((status == CERTIFIED) & (offsets < 0), -offsets, 0.0)
    for b in np.flatnonzero(status == FAILED):
        eps[b] = epsilon_of_wrenches(W[b])
    return eps


def epsilon_linf(W_per_contact: np.ndarray) -> float:
    """epsilon of the L-infinity wrench set (the Minkowski sum over contacts of conv({0} u W_i),
    W_per_contact (k, m, 6)) by the expanding polytope on the sum's support function; equal to
    :func:`pinograsp.wrench_hull.epsilon_linf_hull` (the sum's full hull); a set it cannot decide
    goes there."""
    from .closest_facet_kernel import closest_facet_minkowski
    from .wrench_hull import epsilon_linf_hull

    Wc = np.ascontiguousarray(W_per_contact, dtype=float)
    info = np.zeros(2, dtype=np.int64)
    status, offset = closest_facet_minkowski(Wc, CERTIFICATE_RTOL, np.empty(6), info)
    if status == FAILED:
        return epsilon_linf_hull(Wc)
    return float(-offset) if status == CERTIFIED and offset < 0 else 0.0

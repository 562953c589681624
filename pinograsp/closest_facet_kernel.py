"""The compiled loop of :mod:`pinograsp.closest_facet` (numba; imported on first use, cached on disk).

Every function is ``nogil``: :func:`pinograsp.closest_facet.closest_facets` runs chunks of a batch
in threads. Vectors are 6-D; dot products are written out (numba's ``@`` calls BLAS, which costs
more than the product itself at this size).
"""

from __future__ import annotations

import numpy as np
from numba import njit

"""Compile the kernels (numba, cached on disk after the first time)."""

@njit(cache=True, nogil=True)
def dot(a, b):
    total = 0.0
    for j in range(6):
        total += a[j] * b[j]
    return total

@njit(cache=True, nogil=True)
def subtract_projection(v, q):
    c = dot(q, v)
    for j in range(6):
        v[j] -= c * q[j]

@njit(cache=True, nogil=True)
def affine_residual(W, i, origin, basis, k, v):
    """W[i] - W[origin] with its components along the k orthonormal rows of basis removed (into
    v, twice for round-off); its norm."""
    for j in range(6):
        v[j] = W[i, j] - W[origin, j]
    for _ in range(2):
        for m in range(k):
            subtract_projection(v, basis[m])
    return np.sqrt(dot(v, v))


@njit(cache=True, nogil=True)
def facet_plane(W, verts, interior, scale, out_u, Q, v):
    """Unit normal (into out_u) and offset of the hyperplane through W[verts] (6 wrenches),
    oriented so that ``interior`` is inside; nan when the six are nearly affinely dependent.
    Q (5, 6) and v (6,) are scratch."""
    origin = W[verts[0]]
    for k in range(5):
        row = W[verts[k + 1]]
        for j in range(6):
            v[j] = row[j] - origin[j]
        for _ in range(2):  # Gram-Schmidt, twice for orthogonality to round-off
            for m in range(k):
                subtract_projection(v, Q[m])
        nv = np.sqrt(dot(v, v))
        if nv <= 1e-9 * scale:
            return np.nan
        for j in range(6):
            Q[k, j] = v[j] / nv
    # the coordinate axis farthest from the span (residual norm^2 1 - sum_m Q[m, axis]^2, at
    # least 1/6 for the best axis): its residual, normalised, is u
    best, best_norm = -1, 0.0
    for axis in range(6):
        r2 = 1.0
        for m in range(5):
            r2 -= Q[m, axis] * Q[m, axis]
        if r2 > best_norm:
            best, best_norm = axis, r2
    if best < 0:
        return np.nan
    for j in range(6):
        v[j] = 0.0
    v[best] = 1.0
    for _ in range(2):
        for m in range(5):
            subtract_projection(v, Q[m])
    nv = np.sqrt(dot(v, v))
    for j in range(6):
        out_u[j] = v[j] / nv
    b = -dot(out_u, origin)
    if dot(out_u, interior) + b > 0.0:
        for j in range(6):
            out_u[j] = -out_u[j]
        b = -b
    return b

#: points an expanding polytope may hold (ridge keys pack 5 point indices in 12 bits each)
MAX_POINTS = 4096


@njit(cache=True, nogil=True)
def ridge_key(row, skip):
    """The five indices of a facet's ``row`` (6,) but position ``skip``, sorted, packed in 60 bits:
    equal for the two facets that share the ridge."""
    a = np.empty(5, dtype=np.int64)
    m = 0
    for k in range(6):
        if k != skip:
            a[m] = row[k]
            m += 1
    for i in range(1, 5):
        x = a[i]
        j = i - 1
        while j >= 0 and a[j] > x:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = x
    key = np.uint64(0)
    for i in range(5):
        key |= np.uint64(a[i]) << np.uint64(12 * i)
    return key


@njit(cache=True, nogil=True)
def sum_support(Wc, u, out):
    """The support point (into out) and value in direction u of the Minkowski sum over contacts
    of conv({0} u Wc[i]) (Wc (C, m, 6)): each contact's best wrench, or nothing."""
    out[:] = 0.0
    value = 0.0
    for i in range(Wc.shape[0]):
        best_v, best_j = 0.0, -1
        for j in range(Wc.shape[1]):
            vj = dot(Wc[i, j], u)
            if vj > best_v:
                best_v, best_j = vj, j
        if best_j >= 0:
            for d in range(6):
                out[d] += Wc[i, best_j, d]
            value += best_v
    return value


@njit(cache=True, nogil=True)
def expanding_polytope(P, n, Wc, rtol, scale, out_u, out_verts, out_info):
    """The nearest facet of a polytope containing P[:n], by an expanding polytope.

    Two kinds of polytope: with ``Wc`` empty (shape (0, 0, 6)) it is conv(P[:n]) and a support
    query searches P[:n]; otherwise it is the Minkowski sum over contacts of conv({0} u Wc[i])
    (P[:n] its primitive wrenches, P (MAX_POINTS, 6) room for the points the sum's support
    function generates). Starts from a greedy simplex of P[:n] (each vertex farthest from the
    affine hull of the previous), then repeatedly takes the nearest facet and the polytope's
    support point in its normal's direction: within ``rtol * scale`` of the facet, the facet's
    plane supports the polytope and the answer is exact; else the point joins and the facets it
    sees are replaced by its cone over their horizon. Returns (status, offset b): 0 certified
    (u.x + b <= 0 inside; epsilon = -b where b < 0), 1 flat (fewer than 6 affine dimensions:
    epsilon 0), 2 failed (round-off; the caller falls back on qhull)."""
    explicit = Wc.shape[0] == 0
    if n < 7 or scale == 0.0:
        return 1, 0.0
    tol = rtol * scale
    tol_visible = 0.01 * tol
    chosen = np.empty(7, dtype=np.int64)
    best, best_norm = 0, -1.0
    for i in range(n):
        nv = dot(P[i], P[i])
        if nv > best_norm:
            best, best_norm = i, nv
    chosen[0] = best
    basis = np.empty((6, 6))
    v = np.empty(6)
    for k in range(1, 7):
        best, best_norm = -1, 0.0
        for i in range(n):
            nv = affine_residual(P, i, chosen[0], basis, k - 1, v)
            if nv > best_norm:
                best, best_norm = i, nv
        if best_norm <= 1e-9 * scale:
            return 1, 0.0  # the points span less than 6 affine dimensions: epsilon 0
        chosen[k] = best
        nv = affine_residual(P, best, chosen[0], basis, k - 1, v)
        for j in range(6):
            basis[k - 1, j] = v[j] / nv
    interior = np.zeros(6)
    for k in range(7):
        interior += P[chosen[k]]
    interior /= 7.0

    cap = 256
    verts = np.empty((cap, 6), dtype=np.int64)
    normals = np.empty((cap, 6))
    offsets = np.empty(cap)
    alive = np.zeros(cap, dtype=np.bool_)
    count = 0
    u = np.empty(6)
    Qs, vs = np.empty((5, 6)), np.empty(6)  # facet_plane's scratch
    for drop in range(7):
        m = 0
        for k in range(7):
            if k != drop:
                verts[count, m] = chosen[k]
                m += 1
        b = facet_plane(P, verts[count], interior, scale, u, Qs, vs)
        if np.isnan(b):
            return 2, 0.0
        normals[count], offsets[count], alive[count] = u, b, True
        count += 1
    inserted = np.zeros(P.shape[0], dtype=np.bool_)
    for k in range(7):
        inserted[chosen[k]] = True
    npts = n
    s = np.empty(6)

    for _ in range(P.shape[0] + 1):
        nearest, nearest_b = -1, -np.inf
        for f in range(count):
            if alive[f] and offsets[f] > nearest_b:
                nearest, nearest_b = f, offsets[f]
        un = normals[nearest]
        if explicit:
            support, support_value = -1, -np.inf
            for i in range(n):
                value = dot(P[i], un) + nearest_b
                if value > support_value:
                    support, support_value = i, value
        else:
            support_value = sum_support(Wc, un, s) + nearest_b
        out_info[0] += 1
        if count > out_info[1]:
            out_info[1] = count
        if support_value <= tol:  # a supporting hyperplane of the polytope: exact
            out_u[:] = un
            out_verts[:] = verts[nearest]
            return 0, nearest_b
        if not explicit:  # the sum's point: generated before, or new
            support = -1
            for k in range(npts):
                same = True
                for d in range(6):
                    if abs(P[k, d] - s[d]) > 1e-12 * scale:
                        same = False
                        break
                if same:
                    support = k
                    break
            if support < 0:
                if npts == P.shape[0]:
                    return 2, 0.0
                P[npts] = s
                support = npts
                npts += 1
        if inserted[support]:
            return 2, 0.0  # round-off: a vertex of the polytope seen outside it
        inserted[support] = True
        p = P[support]
        # the facets that see p, and their ridges (5-vertex keys), each with its facet/slot
        visible = np.empty(count, dtype=np.int64)
        nv = 0
        for f in range(count):
            if alive[f] and dot(p, normals[f]) + offsets[f] > tol_visible:
                visible[nv] = f
                nv += 1
        ridges = np.empty(6 * nv, dtype=np.uint64)
        owner = np.empty(6 * nv, dtype=np.int64)
        for a in range(nv):
            f = visible[a]
            for k in range(6):
                ridges[6 * a + k] = ridge_key(verts[f], k)
                owner[6 * a + k] = 6 * f + k
        order = np.argsort(ridges)
        for a in range(nv):
            alive[visible[a]] = False
        r = 0
        while r < 6 * nv:  # a ridge seen once among the visible facets is on the horizon
            t = r + 1
            while t < 6 * nv and ridges[order[t]] == ridges[order[r]]:
                t += 1
            if t - r == 1:
                f, k = owner[order[r]] // 6, owner[order[r]] % 6
                if count == cap:  # grow the facet arrays
                    cap *= 2
                    verts2 = np.empty((cap, 6), dtype=np.int64)
                    normals2 = np.empty((cap, 6))
                    offsets2 = np.empty(cap)
                    alive2 = np.zeros(cap, dtype=np.bool_)
                    verts2[:count] = verts[:count]
                    normals2[:count] = normals[:count]
                    offsets2[:count] = offsets[:count]
                    alive2[:count] = alive[:count]
                    verts, normals, offsets, alive = verts2, normals2, offsets2, alive2
                verts[count] = verts[f]
                verts[count, k] = support
                b = facet_plane(P, verts[count], interior, scale, u, Qs, vs)
                if np.isnan(b):
                    return 2, 0.0
                normals[count], offsets[count], alive[count] = u, b, True
                count += 1
            elif t - r > 2:
                return 2, 0.0  # a ridge of more than two visible facets: not a manifold
            r = t
        if count > 3 * cap // 4:  # compact the dead facets away
            live = 0
            for f in range(count):
                if alive[f]:
                    verts[live] = verts[f]
                    normals[live] = normals[f]
                    offsets[live] = offsets[f]
                    alive[live] = True
                    live += 1
            alive[live:count] = False
            count = live
    return 2, 0.0


@njit(cache=True, nogil=True)
def closest_facet(W, rtol, out_u, out_verts, out_info):
    """One wrench set W (n, 6): (status, offset b of the nearest facet of conv(W)), its normal
    and vertices into the outputs (:func:`expanding_polytope`)."""
    n = W.shape[0]
    if n > MAX_POINTS:
        return 2, 0.0
    scale = 0.0
    for i in range(n):
        scale = max(scale, np.sqrt(dot(W[i], W[i])))
    return expanding_polytope(W, n, np.empty((0, 0, 6)), rtol, scale, out_u, out_verts, out_info)


@njit(cache=True, nogil=True)
def closest_facet_minkowski(Wc, rtol, out_u, out_info):
    """The nearest facet of the Minkowski sum over contacts of conv({0} u Wc[i]) (Wc (C, m, 6)),
    the L-infinity wrench set (:func:`expanding_polytope` on its support function
    h(u) = sum_i max(0, max_j Wc[i, j] . u)); returns (status, offset b)."""
    C, m = Wc.shape[0], Wc.shape[1]
    P = np.empty((MAX_POINTS, 6))
    for i in range(C):
        for j in range(m):
            P[i * m + j] = Wc[i, j]
    scale = 0.0  # no point of the sum is longer than the sum of each contact's longest wrench
    for i in range(C):
        longest = 0.0
        for j in range(m):
            longest = max(longest, np.sqrt(dot(Wc[i, j], Wc[i, j])))
        scale += longest
    verts = np.empty(6, dtype=np.int64)
    return expanding_polytope(P, C * m, Wc, rtol, scale, out_u, verts, out_info)


@njit(cache=True, nogil=True)
def closest_facets_into(Wb, rtol, status, offsets, normals, verts, info):
    """closest_facet for each set of the batch Wb (B, n, 6), into the output arrays."""
    for b in range(Wb.shape[0]):
        s, off = closest_facet(Wb[b], rtol, normals[b], verts[b], info[b])
        status[b] = s
        offsets[b] = off

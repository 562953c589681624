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
def facet_plane(W, verts, interior, scale, out_u):
    """Unit normal (into out_u) and offset of the hyperplane through W[verts] (6 wrenches),
    oriented so that ``interior`` is inside; nan when the six are nearly affinely dependent."""
    Q = np.empty((5, 6))
    v = np.empty(6)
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
    best, best_norm = -1, 0.0
    for axis in range(6):  # the coordinate axis farthest from the span: its residual is u
        for j in range(6):
            v[j] = 0.0
        v[axis] = 1.0
        for _ in range(2):
            for m in range(5):
                subtract_projection(v, Q[m])
        nv = np.sqrt(dot(v, v))
        if nv > best_norm:
            best, best_norm = axis, nv
            for j in range(6):
                out_u[j] = v[j] / nv
    if best < 0:
        return np.nan
    b = -dot(out_u, origin)
    if dot(out_u, interior) + b > 0.0:
        for j in range(6):
            out_u[j] = -out_u[j]
        b = -b
    return b

@njit(cache=True, nogil=True)
def store_facet(W, slot, verts, normals, offsets, alive, masks, interior, scale, u):
    """The plane, the live flag and the vertex mask of the facet whose six wrench indices are in
    ``verts[slot]``; False when its wrenches are nearly affinely dependent (no plane)."""
    b = facet_plane(W, verts[slot], interior, scale, u)
    if np.isnan(b):
        return False
    normals[slot] = u
    offsets[slot] = b
    alive[slot] = True
    mask = np.uint64(0)
    for k in range(6):
        mask |= np.uint64(1) << np.uint64(verts[slot, k])
    masks[slot] = mask
    return True


@njit(cache=True, nogil=True)
def closest_facet(W, rtol, out_u, out_verts, out_info):
    """One wrench set: (status, offset b of the nearest facet, its normal and vertices)."""
    n = W.shape[0]
    scale = 0.0
    for i in range(n):
        scale = max(scale, np.sqrt(dot(W[i], W[i])))
    if n < 7 or n > 64 or scale == 0.0:
        return (1 if n < 7 or scale == 0.0 else 2), 0.0
    tol = rtol * scale
    tol_visible = 0.01 * tol
    # the initial simplex: greedy, each vertex farthest from the affine hull of the previous
    chosen = np.empty(7, dtype=np.int64)
    best, best_norm = 0, -1.0
    for i in range(n):
        nv = dot(W[i], W[i])
        if nv > best_norm:
            best, best_norm = i, nv
    chosen[0] = best
    basis = np.empty((6, 6))
    v = np.empty(6)
    for k in range(1, 7):
        best, best_norm = -1, 0.0
        for i in range(n):
            nv = affine_residual(W, i, chosen[0], basis, k - 1, v)
            if nv > best_norm:
                best, best_norm = i, nv
        if best_norm <= 1e-9 * scale:
            return 1, 0.0  # the wrenches span less than 6 affine dimensions: epsilon 0
        chosen[k] = best
        nv = affine_residual(W, best, chosen[0], basis, k - 1, v)
        for j in range(6):
            basis[k - 1, j] = v[j] / nv
    interior = np.zeros(6)
    for k in range(7):
        interior += W[chosen[k]]
    interior /= 7.0

    cap = 256
    verts = np.empty((cap, 6), dtype=np.int64)
    normals = np.empty((cap, 6))
    offsets = np.empty(cap)
    alive = np.zeros(cap, dtype=np.bool_)
    masks = np.zeros(cap, dtype=np.uint64)
    count = 0
    u = np.empty(6)
    for drop in range(7):
        m = 0
        for k in range(7):
            if k != drop:
                verts[count, m] = chosen[k]
                m += 1
        if not store_facet(W, count, verts, normals, offsets, alive, masks, interior, scale, u):
            return 2, 0.0
        count += 1
    inserted = np.uint64(0)
    for k in range(7):
        inserted |= np.uint64(1) << np.uint64(chosen[k])

    for _ in range(n + 1):
        nearest, nearest_b = -1, -np.inf
        for f in range(count):
            if alive[f] and offsets[f] > nearest_b:
                nearest, nearest_b = f, offsets[f]
        support, support_value = -1, -np.inf
        for i in range(n):
            value = dot(W[i], normals[nearest]) + nearest_b
            if value > support_value:
                support, support_value = i, value
        out_info[0] += 1
        if count > out_info[1]:
            out_info[1] = count
        if support_value <= tol:  # a supporting hyperplane of conv(W): exact
            out_u[:] = normals[nearest]
            out_verts[:] = verts[nearest]
            return 0, nearest_b
        bit = np.uint64(1) << np.uint64(support)
        if inserted & bit:
            return 2, 0.0  # round-off: a vertex of P seen outside P
        inserted |= bit
        p = W[support]
        # the facets that see p, and their ridges (5-vertex masks), each with its facet/slot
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
                ridges[6 * a + k] = masks[f] & ~(np.uint64(1) << np.uint64(verts[f, k]))
                owner[6 * a + k] = 6 * f + k
        order = np.argsort(ridges)
        for a in range(nv):
            alive[visible[a]] = False
        r = 0
        while r < 6 * nv:  # a ridge seen once among the visible facets is on the horizon
            s = r + 1
            while s < 6 * nv and ridges[order[s]] == ridges[order[r]]:
                s += 1
            if s - r == 1:
                f, k = owner[order[r]] // 6, owner[order[r]] % 6
                if count == cap:  # grow the facet arrays
                    cap *= 2
                    verts2 = np.empty((cap, 6), dtype=np.int64)
                    normals2 = np.empty((cap, 6))
                    offsets2 = np.empty(cap)
                    alive2 = np.zeros(cap, dtype=np.bool_)
                    masks2 = np.zeros(cap, dtype=np.uint64)
                    verts2[:count] = verts[:count]
                    normals2[:count] = normals[:count]
                    offsets2[:count] = offsets[:count]
                    alive2[:count] = alive[:count]
                    masks2[:count] = masks[:count]
                    verts, normals, offsets, alive, masks = (
                        verts2, normals2, offsets2, alive2, masks2
                    )
                verts[count] = verts[f]
                verts[count, k] = support
                if not store_facet(
                    W, count, verts, normals, offsets, alive, masks, interior, scale, u
                ):
                    return 2, 0.0
                count += 1
            elif s - r > 2:
                return 2, 0.0  # a ridge of more than two visible facets: not a manifold
            r = s
        if count > 3 * cap // 4:  # compact the dead facets away
            live = 0
            for f in range(count):
                if alive[f]:
                    verts[live] = verts[f]
                    normals[live] = normals[f]
                    offsets[live] = offsets[f]
                    masks[live] = masks[f]
                    alive[live] = True
                    live += 1
            alive[live:count] = False
            count = live
    return 2, 0.0

@njit(cache=True, nogil=True)
def closest_facets_into(Wb, rtol, status, offsets, normals, verts, info):
    """closest_facet for each set of the batch Wb (B, n, 6), into the output arrays."""
    for b in range(Wb.shape[0]):
        s, off = closest_facet(Wb[b], rtol, normals[b], verts[b], info[b])
        status[b] = s
        offsets[b] = off


# ---------------------------------------------------------------------- the L-infinity set
#: points the Minkowski-sum expanding polytope may generate (ridge keys pack 5 indices in 12 bits)
MAX_SUM_POINTS = 4096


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
def closest_facet_minkowski(Wc, rtol, out_u, out_info):
    """The nearest facet of the Minkowski sum over contacts of conv({0} u Wc[i]) (Wc (C, m, 6)),
    by the same expanding polytope as :func:`closest_facet`, its points generated by the sum's
    support function (h(u) = sum_i max(0, max_j Wc[i, j] . u)) instead of searched in a list.
    Starts from the simplex of the primitive wrenches (points of the sum). Returns (status,
    offset b): u.x + b <= 0 inside, epsilon = -b where b < 0."""
    C, m = Wc.shape[0], Wc.shape[1]
    n0 = C * m
    P = np.empty((MAX_SUM_POINTS, 6))
    for i in range(C):
        for j in range(m):
            P[i * m + j] = Wc[i, j]
    npts = n0
    scale = 0.0  # no point of the sum is longer than the sum of each contact's longest wrench
    for i in range(C):
        longest = 0.0
        for j in range(m):
            longest = max(longest, np.sqrt(dot(Wc[i, j], Wc[i, j])))
        scale += longest
    if n0 < 7 or scale == 0.0:
        return 1, 0.0
    tol = rtol * scale
    tol_visible = 0.01 * tol
    chosen = np.empty(7, dtype=np.int64)
    best, best_norm = 0, -1.0
    for i in range(n0):
        nv = dot(P[i], P[i])
        if nv > best_norm:
            best, best_norm = i, nv
    chosen[0] = best
    basis = np.empty((6, 6))
    v = np.empty(6)
    for k in range(1, 7):
        best, best_norm = -1, 0.0
        for i in range(n0):
            nv = affine_residual(P, i, chosen[0], basis, k - 1, v)
            if nv > best_norm:
                best, best_norm = i, nv
        if best_norm <= 1e-9 * scale:
            return 1, 0.0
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
    for drop in range(7):
        mm = 0
        for k in range(7):
            if k != drop:
                verts[count, mm] = chosen[k]
                mm += 1
        b = facet_plane(P, verts[count], interior, scale, u)
        if np.isnan(b):
            return 2, 0.0
        normals[count], offsets[count], alive[count] = u, b, True
        count += 1
    inserted = np.zeros(MAX_SUM_POINTS, dtype=np.bool_)
    for k in range(7):
        inserted[chosen[k]] = True
    s = np.empty(6)

    for _ in range(MAX_SUM_POINTS):
        nearest, nearest_b = -1, -np.inf
        for f in range(count):
            if alive[f] and offsets[f] > nearest_b:
                nearest, nearest_b = f, offsets[f]
        un = normals[nearest]
        s[:] = 0.0
        value = 0.0
        for i in range(C):  # the support point: each contact's best wrench, or nothing
            best_v, best_j = 0.0, -1
            for j in range(m):
                vj = dot(Wc[i, j], un)
                if vj > best_v:
                    best_v, best_j = vj, j
            if best_j >= 0:
                for d in range(6):
                    s[d] += Wc[i, best_j, d]
                value += best_v
        support_value = value + nearest_b
        out_info[0] += 1
        if count > out_info[1]:
            out_info[1] = count
        if support_value <= tol:  # a supporting hyperplane of the sum: exact
            out_u[:] = un
            return 0, nearest_b
        index = -1
        for k in range(npts):  # the same point generated before?
            same = True
            for d in range(6):
                if abs(P[k, d] - s[d]) > 1e-12 * scale:
                    same = False
                    break
            if same:
                index = k
                break
        if index < 0:
            if npts == MAX_SUM_POINTS:
                return 2, 0.0
            P[npts] = s
            index = npts
            npts += 1
        if inserted[index]:
            return 2, 0.0  # round-off: a vertex of the polytope seen outside it
        inserted[index] = True
        p = P[index]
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
                if count == cap:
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
                verts[count, k] = index
                b = facet_plane(P, verts[count], interior, scale, u)
                if np.isnan(b):
                    return 2, 0.0
                normals[count], offsets[count], alive[count] = u, b, True
                count += 1
            elif t - r > 2:
                return 2, 0.0
            r = t
        if count > 3 * cap // 4:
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

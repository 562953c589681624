"""Closest points of a triangle mesh for a batch of query points: a compiled AABB tree.

The evaluator asks for the closest surface point of ~20 points a candidate (fingertips, the
capsule branch and bound's sample points), 10,000s of times a run. coal answers each with one
call (about 9 µs, plus the Python loop around it); this module answers the whole batch in one
compiled call. The tree is built once per mesh (numpy): triangles split at the median centroid
along the longest axis of their centroids' box, four triangles a leaf. A query descends nearest
child first and skips every box that lies farther than the best triangle so far, so the answer
is the exact closest point over all triangles (Ericson's closest point on a triangle, *Real-Time
Collision Detection* §5.1.5). Where two triangles are equally close (a point nearest an edge or a
vertex) the first one found is kept; the point and the distance do not depend on that choice.
Tests: ``tests/test_mesh_distance.py`` (against brute force and against coal).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

#: triangles a leaf of the tree holds at most
LEAF_SIZE = 4


@dataclass(frozen=True)
class TriangleTree:
    """An AABB tree over a mesh's triangles (arrays for the compiled query).

    Attributes:
        triangles: (T, 3, 3) [m] the triangles' corners, in the tree's leaf order.
        faces: (T,) the mesh's face index of each of them.
        lower, upper: (M, 3) [m] the nodes' boxes.
        left, right: (M,) child nodes (-1 at a leaf).
        start, count: (M,) a leaf's triangles ``triangles[start : start + count]`` (count 0:
            an inner node).
    """

    triangles: np.ndarray
    faces: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    left: np.ndarray
    right: np.ndarray
    start: np.ndarray
    count: np.ndarray


def build_tree(vertices: np.ndarray, faces: np.ndarray) -> TriangleTree:
    """The tree of a mesh: vertices (V, 3) [m], faces (T, 3) vertex indices."""
    tri = np.asarray(vertices, float)[np.asarray(faces, np.int64)]
    centroids = tri.mean(axis=1)
    order = np.arange(len(tri))
    lower, upper, left, right, start, count = [], [], [], [], [], []
    stack = [(0, len(tri), -1, False)]  # (first, end, parent, is the right child)
    while stack:
        first, end, parent, is_right = stack.pop()
        node = len(lower)
        block = tri[order[first:end]]
        lower.append(block.min(axis=(0, 1)))
        upper.append(block.max(axis=(0, 1)))
        left.append(-1)
        right.append(-1)
        start.append(first)
        count.append(0)
        if parent >= 0:
            (right if is_right else left)[parent] = node
        if end - first <= LEAF_SIZE:
            count[node] = end - first
            continue
        c = centroids[order[first:end]]
        axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
        order[first:end] = order[first:end][np.argsort(c[:, axis], kind="stable")]
        middle = (first + end) // 2
        stack.append((middle, end, node, True))
        stack.append((first, middle, node, False))
    return TriangleTree(
        triangles=np.ascontiguousarray(tri[order]),
        faces=order.astype(np.int64),
        lower=np.array(lower),
        upper=np.array(upper),
        left=np.array(left, dtype=np.int64),
        right=np.array(right, dtype=np.int64),
        start=np.array(start, dtype=np.int64),
        count=np.array(count, dtype=np.int64),
    )


@nb.njit(cache=True)
def _box_distance2(p, lower, upper):
    d2 = 0.0
    for k in range(3):
        if p[k] < lower[k]:
            d2 += (lower[k] - p[k]) ** 2
        elif p[k] > upper[k]:
            d2 += (p[k] - upper[k]) ** 2
    return d2


@nb.njit(cache=True)
def _closest_on_segment(p, a, b, out):
    """The closest point of segment ab to p, into out (3,); returns its squared distance."""
    ab0, ab1, ab2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    length2 = ab0 * ab0 + ab1 * ab1 + ab2 * ab2
    t = 0.0
    if length2 > 0.0:
        t = ((p[0] - a[0]) * ab0 + (p[1] - a[1]) * ab1 + (p[2] - a[2]) * ab2) / length2
        t = min(1.0, max(0.0, t))
    out[0], out[1], out[2] = a[0] + t * ab0, a[1] + t * ab1, a[2] + t * ab2
    return (out[0] - p[0]) ** 2 + (out[1] - p[1]) ** 2 + (out[2] - p[2]) ** 2


@nb.njit(cache=True)
def _closest_on_degenerate(p, a, b, c, out):
    """A triangle without area: the closest point of its three edges."""
    tmp = np.empty(3)
    best = _closest_on_segment(p, a, b, out)
    for u, v in ((b, c), (c, a)):
        d2 = _closest_on_segment(p, u, v, tmp)
        if d2 < best:
            best = d2
            out[0], out[1], out[2] = tmp[0], tmp[1], tmp[2]


@nb.njit(cache=True)
def _closest_on_triangle(p, a, b, c, out):
    """Ericson's closest point of triangle abc to p, written into out (3,)."""
    ab0, ab1, ab2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    ac0, ac1, ac2 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    n0, n1, n2 = ab1 * ac2 - ab2 * ac1, ab2 * ac0 - ab0 * ac2, ab0 * ac1 - ab1 * ac0
    area2 = n0 * n0 + n1 * n1 + n2 * n2
    scale2 = (ab0 * ab0 + ab1 * ab1 + ab2 * ab2) * (ac0 * ac0 + ac1 * ac1 + ac2 * ac2)
    if area2 <= 1e-24 * scale2 or scale2 == 0.0:  # no area (sliver, segment, point)
        _closest_on_degenerate(p, a, b, c, out)
        return
    ap0, ap1, ap2 = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:
        out[0], out[1], out[2] = a[0], a[1], a[2]
        return
    bp0, bp1, bp2 = p[0] - b[0], p[1] - b[1], p[2] - b[2]
    d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
    d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
    if d3 >= 0.0 and d4 <= d3:
        out[0], out[1], out[2] = b[0], b[1], b[2]
        return
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        out[0], out[1], out[2] = a[0] + v * ab0, a[1] + v * ab1, a[2] + v * ab2
        return
    cp0, cp1, cp2 = p[0] - c[0], p[1] - c[1], p[2] - c[2]
    d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
    d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
    if d6 >= 0.0 and d5 <= d6:
        out[0], out[1], out[2] = c[0], c[1], c[2]
        return
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        out[0], out[1], out[2] = a[0] + w * ac0, a[1] + w * ac1, a[2] + w * ac2
        return
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        out[0] = b[0] + w * (c[0] - b[0])
        out[1] = b[1] + w * (c[1] - b[1])
        out[2] = b[2] + w * (c[2] - b[2])
        return
    denom = 1.0 / (va + vb + vc)
    v = vb * denom
    w = vc * denom
    out[0] = a[0] + ab0 * v + ac0 * w
    out[1] = a[1] + ab1 * v + ac1 * w
    out[2] = a[2] + ab2 * v + ac2 * w


@nb.njit(cache=True)
def closest_points_into(points, tree, closest, distance, face):
    """For each of the points (N, 3): its closest point on the mesh (N, 3), the distance (N,)
    and the face (N,) holding it, written into ``closest``, ``distance``, ``face``; ``tree`` as
    :func:`tree_arrays` gives it."""
    triangles, faces, lower, upper, left, right, start, count = tree
    stack = np.empty(128, dtype=np.int64)
    q = np.empty(3)
    for i in range(points.shape[0]):
        distance[i], face[i] = _closest_one(
            points[i], triangles, faces, lower, upper, left, right, start, count, stack, q,
            closest[i],
        )


def closest_points(tree: TriangleTree, points: np.ndarray):
    """(closest (N, 3), distance (N,), face (N,)) of finite points (N, 3) on the tree's mesh."""
    x = np.ascontiguousarray(points, dtype=float).reshape(-1, 3)
    closest = np.empty_like(x)
    distance = np.empty(len(x))
    face = np.empty(len(x), dtype=np.int64)
    closest_points_into(x, tree_arrays(tree), closest, distance, face)
    return closest, distance, face


# ---------------------------------------------------------------- signed distances, segments
@nb.njit(cache=True)
def _closest_one(p, triangles, faces, lower, upper, left, right, start, count, stack, q, out):
    """The closest point of one point p into out (3,); returns (distance, face)."""
    best = np.inf
    best_face = -1
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        node = stack[top]
        if _box_distance2(p, lower[node], upper[node]) >= best:
            continue
        n = count[node]
        if n > 0:
            for t in range(start[node], start[node] + n):
                _closest_on_triangle(p, triangles[t, 0], triangles[t, 1], triangles[t, 2], q)
                d2 = (q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2 + (q[2] - p[2]) ** 2
                if d2 < best:
                    best, best_face = d2, faces[t]
                    out[0], out[1], out[2] = q[0], q[1], q[2]
            continue
        a, b = left[node], right[node]
        da = _box_distance2(p, lower[a], upper[a])
        db = _box_distance2(p, lower[b], upper[b])
        if da > db:
            a, b, da, db = b, a, db, da
        if db < best:
            stack[top] = b
            top += 1
        if da < best:
            stack[top] = a
            top += 1
    return np.sqrt(best), best_face


@nb.njit(cache=True)
def _signed_one(p, tree, pseudo, stack, q, c):
    """Signed distance of p (negative inside) by the angle-weighted pseudo-normal of the
    feature nearest it, as :meth:`pinograsp.objects.GraspObject.signed_closest` computes it."""
    triangles, faces, lower, upper, left, right, start, count = tree
    mesh_faces, vertices, face_normals, edge_normals, vertex_normals, tol = pseudo
    dist, f = _closest_one(p, triangles, faces, lower, upper, left, right, start, count, stack, q, c)
    a, b, cc = vertices[mesh_faces[f, 0]], vertices[mesh_faces[f, 1]], vertices[mesh_faces[f, 2]]
    v00, v01, v02 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    v10, v11, v12 = cc[0] - a[0], cc[1] - a[1], cc[2] - a[2]
    v20, v21, v22 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    d00 = v00 * v00 + v01 * v01 + v02 * v02
    d01 = v00 * v10 + v01 * v11 + v02 * v12
    d11 = v10 * v10 + v11 * v11 + v12 * v12
    d20 = v20 * v00 + v21 * v01 + v22 * v02
    d21 = v20 * v10 + v21 * v11 + v22 * v12
    den = d00 * d11 - d01**2
    b1 = (d11 * d20 - d01 * d21) / den
    b2 = (d00 * d21 - d01 * d20) / den
    b0 = 1 - b1 - b2
    z0, z1, z2 = b0 <= tol, b1 <= tol, b2 <= tol
    zeros = int(z0) + int(z1) + int(z2)
    if zeros == 1:  # on the edge opposite the vertex whose coordinate vanishes
        opposite = 0 if z0 else (1 if z1 else 2)
        n = edge_normals[f, (opposite + 1) % 3]
    elif zeros >= 2:  # on a vertex: the largest coordinate's
        corner = 0
        if b1 > b0:
            corner = 1
        if b2 > max(b0, b1):
            corner = 2
        n = vertex_normals[mesh_faces[f, corner]]
    else:
        n = face_normals[f]
    side = (p[0] - c[0]) * n[0] + (p[1] - c[1]) * n[1] + (p[2] - c[2]) * n[2]
    return -dist if side < 0 else dist


@nb.njit(cache=True)
def signed_distances_into(points, tree, pseudo, out):
    """Signed distances (N,) of points (N, 3) into out."""
    stack = np.empty(128, dtype=np.int64)
    q, c = np.empty(3), np.empty(3)
    for i in range(points.shape[0]):
        out[i] = _signed_one(points[i], tree, pseudo, stack, q, c)


@nb.njit(cache=True)
def segments_min_into(p0, p1, thr, length, segments, resolution, exact, tree, pseudo, best):
    """The branch and bound of :meth:`pinograsp.objects.GraspObject.segments_min_signed_distance`
    for each segment index in ``segments``, level by level as the numpy version runs it (the
    same midpoints, so the same minimum), folded into ``best`` (K,)."""
    triangles, faces, lower, upper, left, right, start, count = tree
    stack = np.empty(128, dtype=np.int64)
    q, c, pt = np.empty(3), np.empty(3), np.empty(3)
    for k in segments:
        lo, hi = np.zeros(1), np.ones(1)
        signed = True
        while len(lo) > 0:
            m = len(lo)
            mid = (lo + hi) / 2
            half = (hi - lo) / 2 * length[k]
            s = np.empty(m)
            for j in range(m):
                for d in range(3):
                    pt[d] = p0[k, d] + mid[j] * (p1[k, d] - p0[k, d])
                if signed:
                    s[j] = _signed_one(pt, tree, pseudo, stack, q, c)
                else:
                    s[j] = _closest_one(
                        pt, triangles, faces, lower, upper, left, right, start, count, stack, q, c
                    )[0]
                if s[j] < best[k]:
                    best[k] = s[j]
            keep = (s - half < thr[k]) & (half > resolution)
            if not exact and not best[k] >= thr[k]:
                keep[:] = False
            kept = np.flatnonzero(keep)
            new_lo = np.empty(2 * len(kept))
            new_hi = np.empty(2 * len(kept))
            for j in range(len(kept)):
                i = kept[j]
                new_lo[j], new_hi[j] = lo[i], mid[i]
                new_lo[len(kept) + j], new_hi[len(kept) + j] = mid[i], hi[i]
            lo, hi = new_lo, new_hi
            signed = exact


def tree_arrays(tree: TriangleTree) -> tuple:
    """The tree as the compiled functions take it."""
    return (
        tree.triangles,
        tree.faces,
        tree.lower,
        tree.upper,
        tree.left,
        tree.right,
        tree.start,
        tree.count,
    )

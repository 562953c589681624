"""The geometric checks of one candidate, compiled (numba): what follows the forward kinematics.

:meth:`pinograsp.evaluation.GraspEvaluator._check` runs, for every kinematically reachable
candidate, the shape poses, the finger-pair broad phase and the capsule/sphere pair distances,
the fingertip contact gaps, the capsules' branch and bound against the object and the
convex-hull broad phase of the other link shapes. In Python these are ~0.5 ms a candidate of
numpy calls on arrays of three to twenty elements; :func:`check_geometry` does them in one
compiled call and leaves to Python only what needs coal (pairs with a shape that is neither a
sphere nor a capsule, and the other link shapes that the broad phase cannot clear).

It computes what the Python path computes, in the same order, with loops where the Python path
has matrix products (so the last bits may differ: ``tests/test_check_kernel.py`` checks the
verdicts equal and the violation sizes to 1e-12 m on recorded candidates; the Python path stays
as the reference, ``GraspEvaluator.check_backend = "python"``).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .kinematics_kernel import frame_positions, joint_poses, point_jacobian
from .mesh_distance import _signed_one, segments_min_into


@nb.njit(cache=True)
def _segment_distance(p0, p1, q0, q1) -> float:
    """Distance of segments p0 -> p1 and q0 -> q1 (3,) (Ericson 5.1.9), as
    :func:`pinograsp.evaluation.segment_distances` computes it for one pair."""
    d1 = p1 - p0
    d2 = q1 - q0
    r = p0 - q0
    a = d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]
    e = d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2]
    f = d2[0] * r[0] + d2[1] * r[1] + d2[2] * r[2]
    c = d1[0] * r[0] + d1[1] * r[1] + d1[2] * r[2]
    b = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]
    tiny = 1e-18
    point_p, point_q = a <= tiny, e <= tiny
    denom = a * e - b * b
    s = (b * f - c * e) / denom if denom > tiny * max(a * e, tiny) else 0.0
    s = min(max(s, 0.0), 1.0)
    t = 0.0 if point_q else (b * s + f) / e
    s_low = 0.0 if point_p else min(max(-c / a, 0.0), 1.0)
    s_high = 0.0 if point_p else min(max((b - c) / a, 0.0), 1.0)
    if t < 0:
        s = s_low
    elif t > 1:
        s = s_high
    t = min(max(t, 0.0), 1.0)
    if point_p and not point_q:
        t = min(max(f / e, 0.0), 1.0)
    if point_q and not point_p:
        s = min(max(-c / a, 0.0), 1.0)
    if point_p:
        s = 0.0
    if point_q:
        t = 0.0
    g0 = (p0[0] + s * d1[0]) - (q0[0] + t * d2[0])
    g1 = (p0[1] + s * d1[1]) - (q0[1] + t * d2[1])
    g2 = (p0[2] + s * d1[2]) - (q0[2] + t * d2[2])
    return np.sqrt(g0 * g0 + g1 * g1 + g2 * g2)


@nb.njit(cache=True)
def _matmul4(a, b, out):
    for i in range(4):
        for j in range(4):
            acc = 0.0
            for k in range(4):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc


@nb.njit(cache=True)
def check_geometry(
    T,
    joint_poses,
    shape_row,
    placements,
    round_ends,
    is_round,
    round_radius,
    pair_a,
    pair_b,
    pair_reach,
    check_pairs,
    tips_P,
    fingertip_radius,
    contact_tolerance,
    caps,
    cap_threshold,
    resolution,
    others,
    others_radius,
    others_required,
    hull_normals,
    hull_offsets,
    tree,
    pseudo,
    stop_early,
    poses,
    pair_close,
    pair_gap,
    tip_gap,
    cap_closest,
    other_open,
):
    """The checks of one candidate into the output arrays; returns the last stage it ran.

    Args:
        T: (4, 4) palm pose in the object frame.
        joint_poses: (J, 4, 4) the joints' poses in the palm frame (Pinocchio's ``oMi``).
        shape_row: (S,) each collision shape's row of ``joint_poses``.
        placements: (S, 4, 4) each shape in its joint's frame.
        round_ends, is_round, round_radius: (S, 2, 3), (S,), (S,) the axis ends (shape frame)
            and radius of spheres and capsules.
        pair_a, pair_b, pair_reach: (P,) the shape pairs of different fingers (row-major) and
            the sum of their bounding radii.
        check_pairs: check the finger pairs at all.
        tips_P: (F, 3) [m] fingertip centres, palm frame.
        fingertip_radius, contact_tolerance: [m].
        caps, cap_threshold: (C,) the link capsules and their thresholds (radius + required gap).
        resolution: [m] of the capsules' branch and bound.
        others, others_radius, others_required: (O,) the other link shapes, their bounding
            radii and required gaps.
        hull_normals, hull_offsets: (H, 3), (H,) the object's convex-hull planes.
        tree, pseudo: the object's triangle tree and pseudo-normals (mesh_distance).
        stop_early: stop after the first stage with a violation.
        poses: out (S, 4, 4) every shape in the object frame.
        pair_close, pair_gap: out (P,) pairs within reach and their gap (NaN: not two round
            shapes, coal decides).
        tip_gap: out (F,) signed distance of each fingertip sphere.
        cap_closest: out (C,) each capsule axis' least signed distance found (>= threshold:
            certified clear).
        other_open: out (O,) the broad phase could not clear the shape (coal decides).

    Returns:
        1, 2 or 3: the stage it stopped after (pairs, contacts, all).
    """
    S = placements.shape[0]
    tmp = np.empty((4, 4))
    for k in range(S):
        _matmul4(T, joint_poses[shape_row[k]], tmp)
        _matmul4(tmp, placements[k], poses[k])
    ends = np.empty((S, 2, 3))
    for k in range(S):
        for e in range(2):
            for i in range(3):
                acc = 0.0
                for j in range(3):
                    acc += poses[k, i, j] * round_ends[k, e, j]
                ends[k, e, i] = acc + poses[k, i, 3]

    violated = False
    if check_pairs:
        for m in range(pair_a.shape[0]):
            a, b = pair_a[m], pair_b[m]
            dx = poses[a, 0, 3] - poses[b, 0, 3]
            dy = poses[a, 1, 3] - poses[b, 1, 3]
            dz = poses[a, 2, 3] - poses[b, 2, 3]
            close = np.sqrt(dx * dx + dy * dy + dz * dz) <= pair_reach[m]
            pair_close[m] = close
            pair_gap[m] = np.nan
            if close and is_round[a] and is_round[b]:
                d = _segment_distance(ends[a, 0], ends[a, 1], ends[b, 0], ends[b, 1])
                pair_gap[m] = d - round_radius[a] - round_radius[b]
                if pair_gap[m] <= 0:
                    violated = True
        if stop_early and violated:
            return 1

    R = T[:3, :3]
    stack = np.empty(128, dtype=np.int64)
    q, c, x = np.empty(3), np.empty(3), np.empty(3)
    F = tips_P.shape[0]
    for f in range(F):
        for i in range(3):
            acc = 0.0
            for j in range(3):
                acc += tips_P[f, j] * R[i, j]
            x[i] = acc + T[i, 3]
        tip_gap[f] = _signed_one(x, tree, pseudo, stack, q, c) - fingertip_radius
        if abs(tip_gap[f]) - contact_tolerance > 0:
            violated = True
    if stop_early and violated:
        return 2

    C = caps.shape[0]
    if C:
        p0 = np.empty((C, 3))
        p1 = np.empty((C, 3))
        length = np.empty(C)
        for j in range(C):
            p0[j] = ends[caps[j], 0]
            p1[j] = ends[caps[j], 1]
            d = p1[j] - p0[j]
            length[j] = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        n_open = 0
        open_idx = np.empty(C, dtype=np.int64)
        for j in range(C):
            bound = -np.inf
            for h in range(hull_normals.shape[0]):
                n = hull_normals[h]
                va = n[0] * p0[j, 0] + n[1] * p0[j, 1] + n[2] * p0[j, 2] - hull_offsets[h]
                vb = n[0] * p1[j, 0] + n[1] * p1[j, 1] + n[2] * p1[j, 2] - hull_offsets[h]
                v = min(va, vb)
                if v > bound:
                    bound = v
            if bound >= cap_threshold[j]:
                cap_closest[j] = bound
            else:
                cap_closest[j] = np.inf
                open_idx[n_open] = j
                n_open += 1
        if n_open:
            segments_min_into(
                p0, p1, cap_threshold, length, open_idx[:n_open], resolution, False, tree,
                pseudo, cap_closest,
            )

    for j in range(others.shape[0]):
        k = others[j]
        bound = -np.inf
        for h in range(hull_normals.shape[0]):
            n = hull_normals[h]
            v = (
                n[0] * poses[k, 0, 3] + n[1] * poses[k, 1, 3] + n[2] * poses[k, 2, 3]
                - hull_offsets[h]
            )
            if v > bound:
                bound = v
        other_open[j] = bound - others_radius[j] < others_required[j]
    return 3


@nb.njit(cache=True, nogil=True)
def check_batch(
    compute_kinematics,
    qs,
    Ts,
    normals_P,
    parent,
    placement,
    revolute,
    axis,
    q_index,
    scaling,
    offset,
    tip_joint,
    tip_placement,
    shape_joint,
    placements,
    round_ends,
    is_round,
    round_radius,
    pair_a,
    pair_b,
    pair_reach,
    check_pairs,
    fingertip_radius,
    contact_tolerance,
    caps,
    cap_threshold,
    resolution,
    others,
    others_radius,
    others_required,
    hull_normals,
    hull_offsets,
    tree,
    pseudo,
    stop_early,
    oMi,
    tips_P,
    J_out,
    poses,
    pair_close,
    pair_gap,
    tip_gap,
    cap_closest,
    other_open,
    stages,
):
    """:func:`check_geometry` of K candidates, with their kinematics.

    With ``compute_kinematics``, every candidate's joint poses ``oMi`` (K, nj, 4, 4), fingertip
    centres ``tips_P`` (K, F, 3) and contact-point Jacobians ``J_out`` (K, F, 3, nv; palm axes,
    J = J_v + r [n_P]x J_w at the fingertip centre) are computed from ``qs`` (K, nq) by
    :mod:`pinograsp.kinematics_kernel` (the tree arrays ``parent`` ... ``offset``, the fingertip
    frames on ``tip_joint`` (F,) at ``tip_placement`` (F, 4, 4)); without, they are read from
    those arrays (filled by Pinocchio for trees the kernel does not support). ``Ts`` (K, 4, 4)
    are the palm poses, ``normals_P`` (K, F, 3) the contact normals in palm axes, ``shape_joint``
    (S,) each shape's joint; the other arguments and the outputs (one row a candidate, stages
    (K,)) are :func:`check_geometry`'s.
    """
    K = qs.shape[0]
    F = tip_joint.shape[0]
    nv = J_out.shape[3]
    Jv = np.empty((3, nv))
    Jw = np.empty((3, nv))
    r = fingertip_radius
    for k in range(K):
        if compute_kinematics:
            joint_poses(qs[k], parent, placement, revolute, axis, q_index, scaling, offset, oMi[k])
            frame_positions(oMi[k], tip_joint, tip_placement, tips_P[k])
            for i in range(F):
                point_jacobian(
                    oMi[k], parent, revolute, axis, q_index, scaling, tip_joint[i], tips_P[k, i],
                    Jv, Jw,
                )
                nx, ny, nz = normals_P[k, i, 0], normals_P[k, i, 1], normals_P[k, i, 2]
                for c in range(nv):
                    J_out[k, i, 0, c] = Jv[0, c] + r * (ny * Jw[2, c] - nz * Jw[1, c])
                    J_out[k, i, 1, c] = Jv[1, c] + r * (nz * Jw[0, c] - nx * Jw[2, c])
                    J_out[k, i, 2, c] = Jv[2, c] + r * (nx * Jw[1, c] - ny * Jw[0, c])
        stages[k] = check_geometry(
            Ts[k], oMi[k], shape_joint, placements, round_ends, is_round, round_radius, pair_a,
            pair_b, pair_reach, check_pairs, tips_P[k], r, contact_tolerance, caps,
            cap_threshold, resolution, others, others_radius, others_required, hull_normals,
            hull_offsets, tree, pseudo, stop_early, poses[k], pair_close[k], pair_gap[k],
            tip_gap[k], cap_closest[k], other_open[k],
        )

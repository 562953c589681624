"""The refinement NLP's structure, built once per refiner (``docs/refinement.md``).

Variables z = (q, palm position t, palm rotation vector delta, (u, v) per contact); everything a
round changes is a CasADi parameter (its layout: :class:`~pinograsp.symbolic.ParameterPacker`),
so a round only computes numbers (:mod:`.rounds`) and calls IPOPT.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..casadi_kinematics import CasadiKinematics
from ..symbolic import ParameterPacker, gram_extremes, rotation_exp
from .settings import objective_surrogate


@dataclass
class NLPStructure:
    """The symbolic NLP and the CasADi functions a round evaluates.

    Attributes:
        z: SX (nq + 6 + 2F,) the variables; p: SX the parameters; packer: their layout.
        f: -surrogate (IPOPT minimises); g: the constraints.
        samples: (radius [m], joint id, point in the joint frame) of the link sample points.
        link_points: (z, p) -> (3, S) their positions.
        segments: (finger, joint id, p0, p1, radius) of the capsules and fingertip spheres.
        pairs: indices into ``segments`` of different fingers.
        segment_ends: q -> (3, 2 * len(segments)) their ends in the palm frame.
        contact_normals: (z, p) -> (F, 3); wrenches: (z, p) -> (F g, 6).
        surrogate, epsilon_surrogate, iota: (z, p) -> the smooth Q, epsilon and 1 / n_c.
        lam_max: (q, p) -> (F,) the finger blocks' largest Gram eigenvalues.
        tip_rotations: q -> (3, 3F) the fingertip frames' rotations.
    """

    z: ca.SX
    p: ca.SX
    packer: ParameterPacker
    f: ca.SX
    g: ca.SX
    samples: list
    link_points: ca.Function
    segments: list
    pairs: list
    segment_ends: ca.Function
    contact_normals: ca.Function
    wrenches: ca.Function
    surrogate: ca.Function
    epsilon_surrogate: ca.Function
    iota: ca.Function
    lam_max: ca.Function
    tip_rotations: ca.Function


def build_structure(evaluator, settings, kin: CasadiKinematics) -> NLPStructure:
    """The NLP's symbolic structure for ``evaluator`` and ``settings`` (:class:`NLPStructure`)."""
    ev, hand, s = evaluator, evaluator.hand, settings
    F, r, nq, K = len(hand.fingers), hand.fingertip_radius, hand.nq, s.facets
    model, L = ev.contact_model, ev.torque_scale
    m = model.generators_per_contact
    shapes = hand.collision_shapes
    sample_points = []  # (capsule radius, joint id, point in the joint frame)
    link_capsules = [
        k
        for k, shape in enumerate(hand.collision_shapes)
        if not shape.is_fingertip and shape.capsule is not None
    ]
    for k in link_capsules:
        shape = shapes[k]
        half = shape.geometry.halfLength
        for u in np.linspace(-1.0, 1.0, s.link_samples):
            local = shape.placement @ np.array([0.0, 0.0, u * half, 1.0])
            sample_points.append((shape.geometry.radius, shape.joint_id, local[:3]))
    S = len(sample_points)
    # segments (capsules; fingertip spheres as zero-length ones) of different fingers
    segments = []  # (finger, joint id, p0, p1, radius) in the joint frame
    finger_of = hand.shape_fingers
    for k, shape in enumerate(shapes):
        if finger_of[k] < 0:
            continue
        if shape.capsule is not None:
            p0, p1, radius = shape.capsule
        elif shape.is_fingertip:
            p0 = p1 = shape.placement[:3, 3]
            radius = float(shape.geometry.radius)
        else:
            continue
        segments.append(
            (int(finger_of[k]), shape.joint_id, np.asarray(p0), np.asarray(p1), radius)
        )
    pairs = [
        (a, b)
        for a in range(len(segments))
        for b in range(a + 1, len(segments))
        if segments[a][0] != segments[b][0]
    ]

    pk = ParameterPacker()
    pk.add("R0", 3, 3)
    pk.add("anchor", F, 3)  # the start's contact points
    pk.add("frame", F, 9)  # rows t1, t2, n0 (n0: the contact face's outward normal)
    pk.add("curvature", F, 3)  # (a, b, c): h(u, v) = a u^2 + b u v + c v^2 along n0
    pk.add("pyramid_t1", F, 3)  # the friction pyramid's first tangent at the start
    pk.add("link_grad", max(S, 1), 3)
    pk.add("pair_s", max(len(pairs), 1), 2)  # closest-point parameters on the two segments
    pk.add("pair_normal", max(len(pairs), 1), 3)  # their unit separation (palm frame)
    planes = s.epsilon_model == "facet_planes"
    if planes:
        pk.add("members", K, F * m)  # 1 for the wrenches that span facet k, else 0
    else:
        pk.add("U", K, 6)  # hull facet normals, fixed this round
    pk.add("pad", K, 1)  # 0 for a facet, a large value for a padding row (fewer facets)
    pk.add("beta", 2)  # soft-max (support) and soft-min (facets) sharpness
    pk.add("tip_local", F, 3)  # contact point in the tip frame, for the Jacobian blocks
    pk.add("b_eig", 1)
    p = ca.SX.sym("p", pk.size)
    P = pk.symbols(p)

    q = ca.SX.sym("q", nq)
    t = ca.SX.sym("t", 3)
    delta = ca.SX.sym("delta", 3)
    uv = ca.SX.sym("uv", 2 * F)  # contact coordinates in each contact's tangent plane [m]
    z = ca.vertcat(q, t, delta, uv)
    R = P["R0"] @ rotation_exp(delta)
    poses = kin.joint_poses(q)
    tips = [R @ kin.frame_position(q, f.tip_frame, poses) + t for f in hand.fingers]

    g = []
    points, normals = [], []
    for i in range(F):
        t1, t2, n0 = (P["frame"][i, 3 * k : 3 * k + 3].T for k in range(3))
        a_, b_, c_ = (P["curvature"][i, k] for k in range(3))
        u, v = uv[2 * i], uv[2 * i + 1]
        height = a_ * u**2 + b_ * u * v + c_ * v**2
        point = P["anchor"][i, :].T + u * t1 + v * t2 + height * n0
        normal = n0 - (2 * a_ * u + b_ * v) * t1 - (b_ * u + 2 * c_ * v) * t2
        normal = normal / ca.norm_2(normal)
        points.append(point)
        normals.append(normal)
        g.append(tips[i] - (point + r * normal))  # the tip sphere touches the local surface
        g.append(u**2 + v**2)  # <= trust_radius^2: where the local model holds
    link_points = []
    for k, (_, joint, local) in enumerate(sample_points):
        R_j, p_j = poses[joint]
        x = R @ (R_j @ ca.DM(local) + p_j) + t
        link_points.append(x)
        g.append(ca.dot(P["link_grad"][k, :].T, x))  # >= radius - s0 + grad . x0
    link_positions = ca.Function(
        "link_points", [z, p], [ca.horzcat(*link_points) if link_points else ca.SX(3, 0)]
    )
    # fingers apart: the separation of the segments' closest points at the start, linearised
    # (palm frame, so the palm's motion drops out), >= the sum of the radii
    ends = []
    for k, (a, b) in enumerate(pairs):
        y = []
        for seg, t_ in ((segments[a], P["pair_s"][k, 0]), (segments[b], P["pair_s"][k, 1])):
            _, joint, p0, p1, _ = seg
            R_j, p_j = poses[joint]
            y.append(R_j @ (ca.DM(p0) + t_ * ca.DM(p1 - p0)) + p_j)
        g.append(ca.dot(P["pair_normal"][k, :].T, y[0] - y[1]))
    for _, joint, p0, p1, _ in segments:
        R_j, p_j = poses[joint]
        ends += [R_j @ ca.DM(p0) + p_j, R_j @ ca.DM(p1) + p_j]
    segment_ends = ca.Function(
        "segment_ends", [q], [ca.horzcat(*ends) if ends else ca.SX(3, 0)]
    )

    # epsilon surrogate: the contact model's wrenches, the friction pyramids turning with the
    # local normals (the same generator table as the evaluator's numpy wrenches)
    W = model.symbolic_wrenches(
        points, normals, [P["pyramid_t1"][i, :].T for i in range(F)], L
    )  # (F m, 6)
    beta_max, beta_min = P["beta"][0], P["beta"][1]
    if planes:
        # distance from the origin to the least-squares hyperplane a . w = 1 through each
        # facet's wrenches: exact (1 / |a|) while they stay coplanar, and it turns with them
        ones = ca.DM.ones(F * m, 1)
        distances = []
        for k in range(K):
            Wd = W * ca.repmat(P["members"][k, :].T, 1, 6)
            M = Wd.T @ W + 1e-12 * ca.DM.eye(6)
            a = ca.solve(M, Wd.T @ ones)
            distances.append(1.0 / ca.sqrt(ca.dot(a, a)))
        h = ca.vertcat(*distances) + P["pad"]
    else:
        support = P["U"] @ W.T  # (K, F m): u_k . w_v
        h = (
            ca.vertcat(*[ca.logsumexp(beta_max * support[k, :].T) / beta_max for k in range(K)])
            + P["pad"]
        )
    eps_s = -ca.logsumexp(-beta_min * h) / beta_min

    lam_max, lam_min = [], []
    for i, f in enumerate(hand.fingers):
        R_tip, p_tip = kin.frame_pose(q, f.tip_frame, poses)
        point = p_tip + R_tip @ P["tip_local"][i, :].T
        J = ca.jacobian(point, q)[:, f.q_indices.tolist()]
        hi, lo = gram_extremes(J)
        lam_max.append(hi)
        lam_min.append(lo)
    b_eig = P["b_eig"]
    top = ca.logsumexp(b_eig * ca.vertcat(*lam_max)) / b_eig
    bottom = -ca.logsumexp(-b_eig * ca.vertcat(*lam_min)) / b_eig
    iota = ca.sqrt(ca.fmax(bottom, 0) / top + 1e-16)  # ~ sigma_min / sigma_max = 1 / n_c

    surrogate = objective_surrogate(ev.objective, {"epsilon": eps_s, "inverse_condition": iota})
    tip_poses = [kin.frame_pose(q, f.tip_frame, poses) for f in hand.fingers]
    return NLPStructure(
        z=z,
        p=p,
        packer=pk,
        f=-surrogate,
        g=ca.vertcat(*g),
        samples=sample_points,
        link_points=link_positions,
        segments=segments,
        pairs=pairs,
        segment_ends=segment_ends,
        contact_normals=ca.Function("normals", [z, p], [ca.horzcat(*normals).T]),
        wrenches=ca.Function("wrenches", [z, p], [W]),
        surrogate=ca.Function("surrogate", [z, p], [surrogate]),
        epsilon_surrogate=ca.Function("eps", [z, p], [eps_s]),
        iota=ca.Function("iota", [z, p], [iota]),
        lam_max=ca.Function("lam_max", [q, p], [ca.vertcat(*lam_max)]),
        tip_rotations=ca.Function("R_tips", [q], [ca.horzcat(*[R_ for R_, _ in tip_poses])]),
    )

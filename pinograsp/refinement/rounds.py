"""One round's numbers: local surface models, hull facets, linearisations and bounds of the NLP
around the current grasp, and the facet exchange (``docs/refinement.md``)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial import ConvexHull

from ..evaluation import EvaluationResult
from ..quality import facet_member_sets
from ..spatial import segment_closest_parameters
from .structure import NLPStructure


@dataclass
class RoundData:
    """The NLP of one round: parameter values and bounds around the start grasp.

    Attributes:
        p: (n_p,) packed parameters (``values`` packed); values: parameter blocks by name.
        eps0: the start's epsilon (> 0); z0: (nz,) the start point.
        lbx, ubx: (nz,) variable bounds; lbg, ubg: constraint bounds.
        R0: (3, 3) the start's palm rotation; normals: (F, 3) its contact faces' normals.
        curvature: (F, 3) the local quadrics' (a, b, c).
    """

    p: np.ndarray
    values: dict
    eps0: float
    z0: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    R0: np.ndarray
    normals: np.ndarray
    curvature: np.ndarray


class SurfaceFitter:
    """Local surface models of one object (a KD-tree of its vertices, built on first use)."""

    def __init__(self, obj, settings):
        self.object, self.settings = obj, settings
        self._vertex_tree = None

    def local_surfaces(self, points: np.ndarray, faces: np.ndarray):
        """Local surface models at contact points (F, 3) on faces (F,).

        Returns ``(frames, curvature)``: frames (F, 3, 3) with rows t1, t2, n0 (n0 the face's
        outward normal) and curvature (F, 3) = (a, b, c) of the height h(u, v) = a u^2 + b u v +
        c v^2 along n0 of the surface over the tangent plane: a least-squares fit to the mesh
        vertices within ``fit_radius`` whose normals are within 45 degrees of n0 (so a box edge
        does not bend a flat face), zero (the face plane) with ``surface_model="plane"`` or
        fewer than three usable vertices.
        """
        obj, s = self.object, self.settings
        normals = obj.face_normals[faces]
        helper = np.where(np.abs(normals[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        t1 = np.cross(normals, helper)
        t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
        t2 = np.cross(normals, t1)
        frames = np.stack([t1, t2, normals], axis=1)
        curvature = np.zeros((len(points), 3))
        if s.surface_model == "plane":
            return frames, curvature
        if self._vertex_tree is None:
            from scipy.spatial import cKDTree

            self._vertex_tree = cKDTree(obj.vertices)
        vertex_normals = obj.vertex_normals
        for i, (point, frame) in enumerate(zip(points, frames, strict=True)):
            near = np.array(self._vertex_tree.query_ball_point(point, s.fit_radius), dtype=int)
            if len(near):
                near = near[vertex_normals[near] @ frame[2] > np.cos(np.pi / 4)]
            if len(near) < 3:
                continue
            local = (obj.vertices[near] - point) @ frame.T  # (k, 3): u, v, height
            u, v, w = local.T
            design = np.column_stack([u * u, u * v, v * v])
            coef, _, rank, _ = np.linalg.lstsq(design, w, rcond=1e-10)
            if rank == 3:
                curvature[i] = coef
        return frames, curvature


def round_data(
    structure: NLPStructure,
    evaluator,
    settings,
    surfaces: SurfaceFitter,
    start: EvaluationResult,
    shrink: float = 1.0,
) -> RoundData:
    """Parameter values, start point and bounds of the NLP around ``start``.

    ``shrink`` scales the trust radius and the step bounds (the trust-region loop halves it
    after a rejected step).
    """
    ev, hand = evaluator, evaluator.hand
    s = replace(
        settings,
        trust_radius=settings.trust_radius * shrink,
        palm_step=settings.palm_step * shrink,
        rotation_step=settings.rotation_step * shrink,
        joint_step=settings.joint_step * shrink,
    )
    st = structure
    obj = ev.object
    F, r, K = len(hand.fingers), hand.fingertip_radius, s.facets
    model = ev.contact_model
    m = model.generators_per_contact
    points0 = start.contact_points
    faces = obj.closest_points(points0)[0].faces
    normals = obj.face_normals[faces]
    frames, curvature = surfaces.local_surfaces(points0, faces)
    z0 = np.concatenate([start.q, start.palm.position, np.zeros(3), np.zeros(2 * F)])

    # the hull's facets closest to the origin
    L, mu = ev.torque_scale, model.mu
    pyramid = model.friction_edges(normals)  # (F, m, 3)
    pyramid_t1 = (pyramid[:, 0, :] + normals) / mu if mu > 0 else frames[:, 0, :]
    W0 = model.wrenches(points0, normals, L)
    hull = ConvexHull(W0, qhull_options="QJ")
    first = max(1, K // 2) if s.exchanges else K  # the rest: room for exchanged facets
    eps0 = max(start.epsilon, 1e-9)
    pad = np.full(K, 20.0 * eps0)  # free rows (padding) never count
    direction_values = {}
    if s.epsilon_model == "facet_planes":
        sets = facet_member_sets(W0, hull, first)
        members = np.zeros((K, F * m))
        for k, idx in enumerate(sets):
            members[k, idx] = 1.0
        members[len(sets) :] = members[0] if sets else 1.0  # free rows: finite, padded
        pad[: len(sets)] = 0.0
        direction_values["members"] = members
    else:
        order = np.argsort(-hull.equations[:, -1])[:first]  # offsets closest to 0 first
        U = np.zeros((K, 6))
        U[: len(order)] = hull.equations[order, :6]
        pad[: len(order)] = 0.0
        direction_values["U"] = U

    R_tips = np.asarray(st.tip_rotations(start.q)).reshape(3, F, 3)  # [:, i, :] = R_i
    n_P = normals @ start.palm.rotation  # rows: R^T n_i (palm frame)
    tip_local = np.array([R_tips[:, i, :].T @ (-r * n_P[i]) for i in range(F)])

    values = {
        "R0": start.palm.rotation,
        "anchor": points0,
        "frame": frames.reshape(F, 9),
        "curvature": curvature,
        "pyramid_t1": pyramid_t1,
        "link_grad": np.zeros((max(len(st.samples), 1), 3)),
        "pair_s": np.zeros((max(len(st.pairs), 1), 2)),
        "pair_normal": np.zeros((max(len(st.pairs), 1), 3)),
        **direction_values,
        "pad": pad,
        "beta": [4.0 * s.beta / eps0, s.beta / eps0],
        "tip_local": tip_local,
        "b_eig": [1.0],
    }
    pk = st.packer
    lam = np.asarray(st.lam_max(start.q, pk.pack(values))).ravel()
    values["b_eig"] = [s.beta / max(float(lam.mean()), 1e-12)]

    lbg, ubg = [], []
    for _ in range(F):
        lbg += [0.0, 0.0, 0.0, 0.0]
        ubg += [0.0, 0.0, 0.0, s.trust_radius**2]
    samples = st.samples
    if samples:  # links out: signed distances linearised at the start, >= the radius
        reach = s.trust_radius + s.palm_step + 0.1 * s.joint_step
        X0 = np.asarray(st.link_points(z0, pk.pack(values))).T  # (S, 3)
        sd0, surface = obj.signed_closest(X0)
        d = X0 - surface.points
        norm = np.linalg.norm(d, axis=1)
        grad = np.where(
            norm[:, None] > 1e-12,
            d / np.maximum(norm, 1e-300)[:, None] * np.sign(sd0)[:, None],
            surface.normals,
        )
        radii = np.array([radius for radius, _, _ in samples])
        near = sd0 <= radii + reach  # the others cannot come into contact this round
        values["link_grad"] = np.where(near[:, None], grad, 0.0)
        lbg += list(np.where(near, radii - sd0 + np.einsum("ij,ij->i", grad, X0), -np.inf))
        ubg += [np.inf] * len(samples)
    pairs, segments = st.pairs, st.segments
    if pairs:
        reach = 2 * s.trust_radius + s.joint_step * 0.1
        ends = np.asarray(st.segment_ends(start.q)).T.reshape(-1, 2, 3)  # palm frame
        pair_s = np.zeros((len(pairs), 2))
        pair_n = np.zeros((len(pairs), 3))
        for k, (a, b) in enumerate(pairs):
            (pa0, pa1), (pb0, pb1) = ends[a], ends[b]
            sa, sb = segment_closest_parameters(pa0, pa1, pb0, pb1)
            gap = (pa0 + sa * (pa1 - pa0)) - (pb0 + sb * (pb1 - pb0))
            dist = float(np.linalg.norm(gap))
            radii = segments[a][4] + segments[b][4]
            if dist > radii + reach or dist < 1e-9:
                lbg.append(-np.inf)  # too far to touch this round (or already crossing)
            else:
                pair_s[k], pair_n[k] = (sa, sb), gap / dist
                lbg.append(min(radii, dist))  # never stricter than where it starts
            ubg.append(np.inf)
        values["pair_s"], values["pair_normal"] = pair_s, pair_n
    trust = np.full(2 * F, s.trust_radius)
    # joints: within the limits less the margin, even where the start is closer to a limit
    # (IPOPT moves such a start inside), and within a step of the start
    margin = np.minimum(s.limit_margin, (hand.upper - hand.lower) / 4)
    q_lo = np.maximum(hand.lower + margin, start.q - s.joint_step)
    q_hi = np.minimum(hand.upper - margin, start.q + s.joint_step)
    q_lo = np.minimum(q_lo, q_hi)
    lbx = np.concatenate(
        [q_lo, start.palm.position - s.palm_step, np.full(3, -s.rotation_step), -trust]
    )
    ubx = np.concatenate(
        [q_hi, start.palm.position + s.palm_step, np.full(3, s.rotation_step), trust]
    )
    return RoundData(
        p=pk.pack(values),
        values=values,
        eps0=eps0,
        z0=z0,
        lbx=lbx,
        ubx=ubx,
        lbg=np.array(lbg),
        ubg=np.array(ubg),
        R0=start.palm.rotation,
        normals=normals,
        curvature=curvature,
    )


def plane_distances(W: np.ndarray, members: np.ndarray) -> np.ndarray:
    """(K,) distances of the least-squares planes a . w = 1 of each member set (inf if none)."""
    out = np.full(len(members), np.inf)
    for k, row in enumerate(members):
        idx = np.flatnonzero(row)
        if len(idx):
            a = np.linalg.lstsq(W[idx], np.ones(len(idx)), rcond=None)[0]
            out[k] = 1.0 / max(np.linalg.norm(a), 1e-300)
    return out

def exchange_facets(structure: NLPStructure, settings, data: RoundData, z: np.ndarray) -> bool:
    """Add the facets that bind at ``z`` to the round's direction set (in place).

    The surrogate's soft-min over fixed facet normals bounds epsilon from above; where the
    NLP's solution moved the wrenches enough that another direction binds, the model's exact
    epsilon (the hull of the NLP's own wrenches at z) is lower than the surrogate. Then the
    closest facets of that hull go into the free rows (or replace the rows with the largest
    support values), as in an exchange method for semi-infinite programs. Returns whether
    the set changed (False: the surrogate agrees with the model's epsilon within 1 %).
    """
    st, values = structure, data.values
    W = np.asarray(st.wrenches(z, data.p))
    try:
        hull = ConvexHull(W, qhull_options="QJ")
    except Exception:  # a degenerate model wrench set: nothing to add
        return False
    offsets = hull.equations[:, -1]
    eps_model = max(0.0, -float(offsets.max()))
    surrogate = float(st.epsilon_surrogate(z, data.p))
    if surrogate <= eps_model + settings.exchange_gap * data.eps0:
        return False
    pad = values["pad"].reshape(-1)
    used = pad == 0.0
    changed = False
    if "members" in values:
        members = values["members"]
        known = {tuple(np.flatnonzero(row)) for row in members[used]}
        distances = plane_distances(W, members)
        for idx in facet_member_sets(W, hull, max(1, len(members) // 8)):
            if tuple(idx) in known:
                continue
            free = np.flatnonzero(~used)
            slot = free[0] if len(free) else int(np.argmax(np.where(used, distances, -np.inf)))
            members[slot] = 0.0
            members[slot, idx] = 1.0
            pad[slot], used[slot], distances[slot] = 0.0, True, -np.inf
            known.add(tuple(idx))
            changed = True
    else:
        U = values["U"]
        heights = (U @ W.T).max(axis=1)
        for k in np.argsort(-offsets)[: max(1, len(U) // 8)]:
            u = hull.equations[k, :6]
            if -offsets[k] > surrogate or (used.any() and (U[used] @ u).max() > 1 - 1e-9):
                continue
            free = np.flatnonzero(~used)
            slot = free[0] if len(free) else int(np.argmax(np.where(used, heights, -np.inf)))
            U[slot], pad[slot], used[slot], heights[slot] = u, 0.0, True, -np.inf
            changed = True
    if changed:
        values["pad"] = pad
        data.p = st.packer.pack(values)
    return changed

"""Local refinement of a grasp with CasADi + IPOPT (in place of the paper's pattern search).

A refinement is a trust-region loop: an NLP around the current grasp is solved with IPOPT
(MUMPS); its fingertips are projected onto the mesh, turned back into a candidate vector through
the chart's inverse, and re-scored by the exact evaluator. A step is accepted only if the exact
grasp is feasible and better; a rejected step halves the trust radius and the other step bounds
for the next solve, and two rejections in a row end the refinement. So the refinement never
returns a worse grasp. ``rounds`` bounds the exact re-scorings (the hybrid counts them against its
budget).

The NLP (all in the object frame; docs/refinement.md has the derivations and the evidence):

- variables: the joint coordinates q (within limits, ``limit_margin`` inside them), the palm
  position t and a rotation vector delta on top of the start's palm rotation R0, and two
  coordinates (u_i, v_i) per contact in its tangent plane;
- local surface model at each contact: the height h(u, v) = a u^2 + b u v + c v^2 along the face
  normal of a least-squares quadric fitted to the mesh vertices around it (``surface_model =
  "quadric"``; zero curvature gives the face plane, ``"plane"``); the contact point s_i(u, v)
  and its normal n_i(u, v) follow from it, the fingertip sphere touches it (c_i(q, t, delta) =
  s_i + r n_i), and the trust region u^2 + v^2 <= ``trust_radius``^2 keeps the contact where the
  fit holds;
- links out of the object: points along every capsule axis keep their (linearised, exact) signed
  distance at least the capsule radius; fingers apart: the closest points of every pair of
  segments (capsules, fingertip spheres) of different fingers keep their linearised separation;
- the objective: a smooth surrogate of Q (same kind, same weights). The friction pyramids turn
  with the normals n_i. epsilon -> a soft-min of the distances from the origin to the
  least-squares hyperplanes a_k . w = 1 through the wrenches that span each of the hull's closest
  facets (``epsilon_model = "facet_planes"``): exact (1 / |a_k|) while those wrenches stay
  coplanar, and the plane turns with them; qhull's joggled simplices of one facet are merged
  first. When the NLP's solution moves far enough that another facet of the hull of its own
  wrenches binds, that facet joins the set and the NLP is solved again (``exchanges``). The older
  ``"support"`` model (support values along the facets' fixed normals) is kept for comparison:
  it cannot follow a turning facet and fails the known-optimum test (docs/refinement.md).
  1 / n_c(H) = sigma_min / sigma_max from the per-finger blocks of the contact-point Jacobians:
  each block's extreme Gram eigenvalues in closed form (Smith 1961 for 3 x 3), a soft-max of the
  largest and a soft-min of the smallest across fingers.

The NLP's structure is built once per refiner with everything a round changes as CasADi
parameters, so a round costs one IPOPT solve, not a rebuild.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from .casadi_kinematics import CasadiKinematics
from .errors import PinograspError, UnknownNameError
from .evaluation import EvaluationResult, GraspEvaluator
from .objectives import TERMS, Objective, get_term
from .quality import facet_member_sets
from .spatial import PalmPose, segment_closest_parameters
from .symbolic import ParameterPacker, gram_extremes, rotation_exp


@dataclass(frozen=True)
class RefinementSettings:
    rounds: int = 3
    trust_radius: float = 0.004  # [m]
    facets: int = 32  # facet slots of the epsilon surrogate (half filled at the start)
    beta: float = 50.0  # soft-min sharpness, relative: the temperature is epsilon_0 / beta
    max_iterations: int = 40  # IPOPT iterations a solve
    hessian: str = "limited-memory"  # or "exact" (5x slower to build and to run, see docs)
    palm_step: float = 0.01  # [m] palm translation bound a round
    rotation_step: float = 0.1  # [rad] palm rotation bound a round
    joint_step: float = 0.3  # [rad] joint move bound a round
    limit_margin: float = 0.02  # [rad] the NLP stays this far inside the joint limits, so that the
    # exact IK still reaches the re-projected fingertip targets (they move by up to ~0.1 mm)
    link_samples: int = 5  # points along each capsule axis kept out of the object
    surface_model: str = "quadric"  # local model at each contact: "quadric" fit or face "plane"
    fit_radius: float = 0.008  # [m] mesh vertices within this distance shape the quadric
    exchanges: int = 1  # re-solves a round that add the facets binding at the NLP's solution
    exchange_gap: float = (
        0.05  # ... when the surrogate exceeds the model's epsilon by this (x eps0)
    )
    epsilon_model: str = "facet_planes"  # or "support": how the surrogate follows epsilon

    def __post_init__(self) -> None:
        if self.surface_model not in ("quadric", "plane"):
            raise UnknownNameError("surface model", self.surface_model, ["plane", "quadric"])
        if self.epsilon_model not in ("facet_planes", "support"):
            raise UnknownNameError("epsilon model", self.epsilon_model, ["facet_planes", "support"])


@dataclass
class RefinementResult:
    """The refined grasp (or the input when nothing better was found) and what it cost."""

    x: np.ndarray
    result: EvaluationResult
    improved: bool
    exact_evaluations: int
    ipopt_status: list[str] = field(default_factory=list)
    ipopt_iterations: list[int] = field(default_factory=list)
    steps: list[str] = field(default_factory=list)  # what became of each re-scored step
    wall_time_s: float = 0.0


class RefinementError(PinograspError):
    """The refinement cannot optimise this objective (a term without a smooth surrogate)."""


def check_refinable(objective: Objective) -> None:
    """Raise :class:`RefinementError` when a weighted term of ``objective`` has no surrogate."""
    missing = [
        name
        for name, w in objective.term_weights.items()
        if w != 0 and get_term(name).surrogate is None
    ]
    if missing:
        smooth = sorted(n for n, t in TERMS.items() if t.surrogate is not None)
        raise RefinementError(
            f"objective term {missing[0]!r} has no smooth surrogate, so the IPOPT refinement "
            f"(methods hybrid, pswarm_hybrid, memetic) cannot optimise it; terms it can: "
            f"{', '.join(smooth)} (or use pso / pswarm)"
        )


def objective_surrogate(objective: Objective, measures: dict):
    """The smooth stand-in of Q: sum of weight x the symbolic measure each term names."""
    check_refinable(objective)
    total = None
    for name, w in objective.term_weights.items():
        if w == 0:
            continue
        x = measures[get_term(name).surrogate]
        part = x if w == 1.0 else w * x
        total = part if total is None else total + part
    return total if total is not None else ca.SX(0)


def _why(result: EvaluationResult) -> str:
    """The kinds of violation of an infeasible result ('' when feasible)."""
    return ", ".join(sorted({v.kind for v in result.violations}))


class GraspRefiner:
    """Builds and solves the refinement NLP for one evaluator (hand, object, chart, objective).

    The NLP's structure (the kinematics, the constraint and objective expressions, IPOPT's
    derivative functions) is built once per refiner, with everything a round changes — the
    start's palm rotation, the contacts' face planes, the hull facets' normals, the
    linearisations of the link distances, the soft-extremum temperatures — as CasADi parameters;
    a round only computes those numbers and calls the solver. (Building the solver costs about
    ten IPOPT solves; doing it once instead of every round is what keeps a refinement near 1 s.)
    """

    def __init__(self, evaluator: GraspEvaluator, settings: RefinementSettings | None = None):
        check_refinable(evaluator.objective)
        self.evaluator = evaluator
        self.settings = settings or RefinementSettings()
        self.hand = evaluator.hand
        self._kin = CasadiKinematics(self.hand.model)
        self._structure: dict | None = None
        self._solver = None
        self._vertex_tree = None

    # ------------------------------------------------------------ the NLP's structure (once)
    def _build_structure(self) -> dict:
        ev, hand, s = self.evaluator, self.hand, self.settings
        F, r, nq, K = len(hand.fingers), hand.fingertip_radius, hand.nq, s.facets
        model, L = ev.contact_model, ev.torque_scale
        m = model.generators_per_contact
        shapes = hand.collision_shapes
        sample_points = []  # (capsule radius, joint id, point in the joint frame)
        for k in ev._capsule_shapes:
            shape = shapes[k]
            half = shape.geometry.halfLength
            for u in np.linspace(-1.0, 1.0, s.link_samples):
                local = shape.placement @ np.array([0.0, 0.0, u * half, 1.0])
                sample_points.append((shape.geometry.radius, shape.joint_id, local[:3]))
        S = len(sample_points)
        # segments (capsules; fingertip spheres as zero-length ones) of different fingers
        segments = []  # (finger, joint id, p0, p1, radius) in the joint frame
        finger_of = ev._shape_finger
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
        poses = self._kin.joint_poses(q)
        tips = [R @ self._kin.frame_position(q, f.tip_frame, poses) + t for f in hand.fingers]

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
            R_tip, p_tip = self._kin.frame_pose(q, f.tip_frame, poses)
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
        tip_poses = [self._kin.frame_pose(q, f.tip_frame, poses) for f in hand.fingers]
        return {
            "z": z,
            "p": p,
            "packer": pk,
            "f": -surrogate,
            "g": ca.vertcat(*g),
            "samples": sample_points,
            "link_points": link_positions,
            "segments": segments,
            "pairs": pairs,
            "segment_ends": segment_ends,
            "contact_normals": ca.Function("normals", [z, p], [ca.horzcat(*normals).T]),
            "wrenches": ca.Function("wrenches", [z, p], [W]),
            "surrogate": ca.Function("surrogate", [z, p], [surrogate]),
            "epsilon_surrogate": ca.Function("eps", [z, p], [eps_s]),
            "iota": ca.Function("iota", [z, p], [iota]),
            "lam_max": ca.Function("lam_max", [q, p], [ca.vertcat(*lam_max)]),
            "tip_rotations": ca.Function("R_tips", [q], [ca.horzcat(*[R_ for R_, _ in tip_poses])]),
        }

    @property
    def structure(self) -> dict:
        if self._structure is None:
            self._structure = self._build_structure()
        return self._structure

    def _get_solver(self):
        if self._solver is None:
            st = self.structure
            options = {
                "print_time": False,
                "ipopt": {
                    "print_level": 0,
                    "max_iter": self.settings.max_iterations,
                    "sb": "yes",
                    "hessian_approximation": self.settings.hessian,
                },
            }
            problem = {"x": st["z"], "p": st["p"], "f": st["f"], "g": st["g"]}
            self._solver = ca.nlpsol("refine", "ipopt", problem, options)
        return self._solver

    # ------------------------------------------------------------ one round's numbers
    def local_surfaces(self, points: np.ndarray, faces: np.ndarray):
        """Local surface models at contact points (F, 3) on faces (F,).

        Returns ``(frames, curvature)``: frames (F, 3, 3) with rows t1, t2, n0 (n0 the face's
        outward normal) and curvature (F, 3) = (a, b, c) of the height h(u, v) = a u^2 + b u v +
        c v^2 along n0 of the surface over the tangent plane: a least-squares fit to the mesh
        vertices within ``fit_radius`` whose normals are within 45 degrees of n0 (so a box edge
        does not bend a flat face), zero (the face plane) with ``surface_model="plane"`` or
        fewer than three usable vertices.
        """
        obj, s = self.evaluator.object, self.settings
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

    def round_data(self, start: EvaluationResult, shrink: float = 1.0) -> dict:
        """Parameter values, start point and bounds of the NLP around ``start``.

        ``shrink`` scales the trust radius and the step bounds (the trust-region loop halves it
        after a rejected step).
        """
        ev, hand = self.evaluator, self.hand
        s = replace(
            self.settings,
            trust_radius=self.settings.trust_radius * shrink,
            palm_step=self.settings.palm_step * shrink,
            rotation_step=self.settings.rotation_step * shrink,
            joint_step=self.settings.joint_step * shrink,
        )
        st = self.structure
        obj = ev.object
        F, r, K = len(hand.fingers), hand.fingertip_radius, s.facets
        model = ev.contact_model
        m = model.generators_per_contact
        points0 = start.contact_points
        faces = obj.closest_points(points0)[0].faces
        normals = obj.face_normals[faces]
        frames, curvature = self.local_surfaces(points0, faces)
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

        R_tips = np.asarray(st["tip_rotations"](start.q)).reshape(3, F, 3)  # [:, i, :] = R_i
        n_P = normals @ start.palm.rotation  # rows: R^T n_i (palm frame)
        tip_local = np.array([R_tips[:, i, :].T @ (-r * n_P[i]) for i in range(F)])

        values = {
            "R0": start.palm.rotation,
            "anchor": points0,
            "frame": frames.reshape(F, 9),
            "curvature": curvature,
            "pyramid_t1": pyramid_t1,
            "link_grad": np.zeros((max(len(st["samples"]), 1), 3)),
            "pair_s": np.zeros((max(len(st["pairs"]), 1), 2)),
            "pair_normal": np.zeros((max(len(st["pairs"]), 1), 3)),
            **direction_values,
            "pad": pad,
            "beta": [4.0 * s.beta / eps0, s.beta / eps0],
            "tip_local": tip_local,
            "b_eig": [1.0],
        }
        pk = st["packer"]
        lam = np.asarray(st["lam_max"](start.q, pk.pack(values))).ravel()
        values["b_eig"] = [s.beta / max(float(lam.mean()), 1e-12)]

        lbg, ubg = [], []
        for _ in range(F):
            lbg += [0.0, 0.0, 0.0, 0.0]
            ubg += [0.0, 0.0, 0.0, s.trust_radius**2]
        samples = st["samples"]
        if samples:  # links out: signed distances linearised at the start, >= the radius
            reach = s.trust_radius + s.palm_step + 0.1 * s.joint_step
            X0 = np.asarray(st["link_points"](z0, pk.pack(values))).T  # (S, 3)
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
        pairs, segments = st["pairs"], st["segments"]
        if pairs:
            reach = 2 * s.trust_radius + s.joint_step * 0.1
            ends = np.asarray(st["segment_ends"](start.q)).T.reshape(-1, 2, 3)  # palm frame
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
        return {
            "p": pk.pack(values),
            "values": values,
            "eps0": eps0,
            "z0": z0,
            "lbx": lbx,
            "ubx": ubx,
            "lbg": np.array(lbg),
            "ubg": np.array(ubg),
            "R0": start.palm.rotation,
            "normals": normals,
            "curvature": curvature,
        }

    def build(self, start: EvaluationResult) -> dict:
        """The NLP around ``start``, inspectable before IPOPT runs.

        Returns the round's data (see :meth:`round_data`) plus the symbolic variables ``z``
        (q, palm position, palm rotation vector, then (u, v) per contact: nq + 6 + 2 F), the
        objective ``f`` (minus the
        surrogate) and constraints ``g`` with this round's parameters substituted, and
        functions of z alone: ``surrogate``, ``epsilon_surrogate``, ``iota`` (~ 1 / n_c).
        """
        st = self.structure
        data = self.round_data(start)
        p = ca.DM(data["p"])
        z = st["z"]
        bind = {
            name: ca.Function(name, [z], [st[name](z, p)])
            for name in ("surrogate", "epsilon_surrogate", "iota")
        }
        f = ca.substitute(st["f"], st["p"], p)
        g = ca.substitute(st["g"], st["p"], p)
        return {**data, "z": z, "f": f, "g": g, **bind}

    def lift(self, nlp: dict, z: np.ndarray) -> np.ndarray:
        """z with its contact coordinates (u, v) set where the fingertips of its q and palm touch
        the local surface models (a fixed-point iteration of tip = s(u, v) + r n(u, v))."""
        st, nq, F = self.structure, self.hand.nq, len(self.hand.fingers)
        z = np.array(z, dtype=float)
        palm_R = nlp["R0"] @ Rotation.from_rotvec(z[nq + 3 : nq + 6]).as_matrix()
        tips = self.hand.tip_positions(z[:nq], PalmPose(z[nq : nq + 3], palm_R))
        values = nlp["values"]
        frames = np.asarray(values["frame"]).reshape(F, 3, 3)
        anchors = np.asarray(values["anchor"])
        r = self.hand.fingertip_radius
        for _ in range(20):
            normals = np.asarray(st["contact_normals"](z, nlp["p"]))
            offset = tips - r * normals - anchors
            z[nq + 6 :] = np.einsum("fkj,fj->fk", frames[:, :2, :], offset).ravel()
        return z

    def tracking(
        self, start: EvaluationResult, samples: int = 200, scale: float = 0.01, seed: int = 0
    ) -> tuple[float, int]:
        """How well the surrogate ranks grasps around ``start`` as the exact Q does.

        ``samples`` random joint perturbations (normal, ``scale`` [rad]) of the start, each
        mapped through the refinement's own re-projection and scored exactly; returns Spearman's
        rank correlation between surrogate and exact Q over the feasible ones, and their number.
        """
        from scipy.stats import spearmanr

        ev, nq = self.evaluator, self.hand.nq
        nlp = self.build(start)
        rng = np.random.default_rng(seed)
        surrogate, exact = [], []
        for _ in range(samples):
            z = nlp["z0"].copy()
            z[:nq] = np.clip(
                z[:nq] + rng.normal(scale=scale, size=nq), self.hand.lower, self.hand.upper
            )
            z = self.lift(nlp, z)  # the contacts where these fingertips touch the local surfaces
            result = ev.evaluate(np.clip(self._candidate(nlp, z), ev.lower, ev.upper))
            if result.feasible:
                surrogate.append(float(nlp["surrogate"](z)))
                exact.append(result.quality)
        if len(exact) < 3:
            return float("nan"), len(exact)
        return float(spearmanr(surrogate, exact).statistic), len(exact)

    def _candidate(self, nlp: dict, z: np.ndarray) -> np.ndarray:
        """NLP solution -> candidate vector of the exact evaluator (contacts re-projected)."""
        ev, nq = self.evaluator, self.hand.nq
        t, delta = z[nq : nq + 3], z[nq + 3 : nq + 6]
        palm = PalmPose(t, nlp["R0"] @ Rotation.from_rotvec(delta).as_matrix())
        # the mesh points closest to the NLP's fingertip centres: for a face-interior point, the
        # exact evaluator's fingertip (point + r * face normal) is then where the NLP put it, so
        # the IK reaches it even where the mesh's face normals differ from the smooth model's
        tips = self.hand.tip_positions(z[:nq], palm)
        surface, _ = ev.object.closest_points(tips)
        coords = ev.chart.inverse(surface.points, surface.faces)
        return ev.encode(coords, palm)

    def _solve(self, data: dict, x0: np.ndarray, out: RefinementResult) -> np.ndarray | None:
        """One IPOPT solve of the round's NLP from x0; None (and the error recorded) on failure."""
        try:
            solver = self._get_solver()
            sol = solver(
                x0=x0,
                p=data["p"],
                lbx=data["lbx"],
                ubx=data["ubx"],
                lbg=data["lbg"],
                ubg=data["ubg"],
            )
        except RuntimeError as exc:  # IPOPT failure: keep the best so far, record why
            out.ipopt_status.append(f"error: {exc}")
            return None
        stats = solver.stats()
        out.ipopt_status.append(str(stats.get("return_status")))
        out.ipopt_iterations.append(int(stats.get("iter_count", 0)))
        return np.asarray(sol["x"]).ravel()

    @staticmethod
    def _plane_distances(W: np.ndarray, members: np.ndarray) -> np.ndarray:
        """(K,) distances of the least-squares planes a . w = 1 of each member set (inf if none)."""
        out = np.full(len(members), np.inf)
        for k, row in enumerate(members):
            idx = np.flatnonzero(row)
            if len(idx):
                a = np.linalg.lstsq(W[idx], np.ones(len(idx)), rcond=None)[0]
                out[k] = 1.0 / max(np.linalg.norm(a), 1e-300)
        return out

    def exchange_facets(self, data: dict, z: np.ndarray) -> bool:
        """Add the facets that bind at ``z`` to the round's direction set (in place).

        The surrogate's soft-min over fixed facet normals bounds epsilon from above; where the
        NLP's solution moved the wrenches enough that another direction binds, the model's exact
        epsilon (the hull of the NLP's own wrenches at z) is lower than the surrogate. Then the
        closest facets of that hull go into the free rows (or replace the rows with the largest
        support values), as in an exchange method for semi-infinite programs. Returns whether
        the set changed (False: the surrogate agrees with the model's epsilon within 1 %).
        """
        st, values = self.structure, data["values"]
        W = np.asarray(st["wrenches"](z, data["p"]))
        try:
            hull = ConvexHull(W, qhull_options="QJ")
        except Exception:  # a degenerate model wrench set: nothing to add
            return False
        offsets = hull.equations[:, -1]
        eps_model = max(0.0, -float(offsets.max()))
        surrogate = float(st["epsilon_surrogate"](z, data["p"]))
        if surrogate <= eps_model + self.settings.exchange_gap * data["eps0"]:
            return False
        pad = values["pad"].reshape(-1)
        used = pad == 0.0
        changed = False
        if "members" in values:
            members = values["members"]
            known = {tuple(np.flatnonzero(row)) for row in members[used]}
            distances = self._plane_distances(W, members)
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
            data["p"] = st["packer"].pack(values)
        return changed

    def refine(self, x: np.ndarray) -> RefinementResult:
        """Refine the grasp of candidate ``x``; never returns a worse or infeasible grasp."""
        start_time = time.perf_counter()
        ev = self.evaluator
        best_x = np.asarray(x, dtype=float)
        best = ev.evaluate(best_x)
        exact = 1
        out = RefinementResult(best_x, best, False, exact)
        if not best.feasible:
            out.ipopt_status.append("skipped: the input grasp is infeasible")
            out.wall_time_s = time.perf_counter() - start_time
            return out
        # a trust-region loop of at most ``rounds`` exact re-scorings: a rejected step halves the
        # contacts' trust radius (and the other step bounds) for the next solve, an accepted one
        # restores them; two rejections in a row end the refinement
        shrink, rejected = 1.0, 0
        while exact - 1 < self.settings.rounds:
            data = self.round_data(best, shrink)
            z = self._solve(data, data["z0"], out)
            for _ in range(self.settings.exchanges):
                if z is None or not self.exchange_facets(data, z):
                    break
                z = self._solve(data, z, out)
            if z is None:
                break
            candidate = np.clip(self._candidate(data, z), ev.lower, ev.upper)
            trial = ev.evaluate(candidate)
            exact += 1
            radius_mm = 1000 * self.settings.trust_radius * shrink
            if trial.feasible and trial.quality > best.quality:
                best_x, best, out.improved = candidate, trial, True
                out.steps.append(f"accepted ({radius_mm:.3g} mm)")
                shrink, rejected = 1.0, 0
            else:
                out.steps.append(f"rejected ({radius_mm:.3g} mm): " + (_why(trial) or "not better"))
                shrink, rejected = shrink / 2, rejected + 1
                if rejected == 2:
                    break
        out.x, out.result, out.exact_evaluations = best_x, best, exact
        out.wall_time_s = time.perf_counter() - start_time
        return out

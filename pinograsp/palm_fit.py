"""A palm pose whose fingers reach given contacts, found without exact evaluations.

Given fingertip-centre targets c_i = p_i + r n_i (object frame, one per finger),
:meth:`PalmFitter.fit` searches the palm pose (CMA-ES, ``cma``, over 6 coordinates) that minimises a cheap cost:

- **reach**: the hand's IK residual [m] of each finger (:meth:`~pinograsp.hands.Hand.ik`, the
  closed form for the DLR/HIT II), squared, summed;
- **links** (``links=True``): points sampled on every link that is not a fingertip sphere
  (:class:`LinkSamples`: along each capsule's axis, the corners, edge and face centres of a box,
  a sphere's centre, the corners of another shape's bounding box) must stay a capsule's radius
  plus 1 mm outside the object (its signed distance interpolated on a grid, :class:`DistanceGrid`),
  and
  samples of different fingers a sum of radii plus 1 mm apart; the shortfalls [m], squared,
  summed. The distal link's half nearest the fingertip is left out: it sits beside the contact.
  With ``tips=True`` that half and the fingertip sphere's centre are sampled too, for the gaps
  between fingers only (not against the object they touch): a thumb tip in the index finger's
  links is the exact check's most frequent finger collision among fitted box candidates
  (``docs/best_known.md``, "Session 17");
- **comfort**: 0.01 × the mean squared joint excursion from mid-range, relative to half the
  range (prefers the middle of the reach among the poses that reach);
- the palm's origin at least 10 mm outside the object.

The costs are 10^4 per m² (1 per cm²), so a reach or penetration of 1 mm costs 0.01. It is a
proxy for the evaluator's checks (``docs/evaluation.md``), not a replacement: the candidates it
gives are scored by the full evaluator afterwards. The palm moves in grasp-centred coordinates
(:mod:`pinograsp.methods.coordinates`): an offset d from where the hand's mid-range fingertip
centroid sits on the targets' one, bounded by ``max_offset`` when the search will move it so,
and a rotation vector.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import coal
import numba as nb
import numpy as np
from scipy.spatial.transform import Rotation

from .kinematics_kernel import joint_poses

#: [m] the margin links keep from the object and from each other's samples in the cost
LINK_MARGIN = 1e-3
#: [m] the palm origin's least distance outside the object in the cost
PALM_MARGIN = 1e-2
#: cost per m² of reach, penetration or collision shortfall
COST_PER_M2 = 1e4
#: weight of the joints' mean squared relative excursion from mid-range
COMFORT = 0.01


@nb.njit(cache=True, nogil=True)
def _batch_joint_poses(Q, parent, placement, revolute, axis, q_index, scaling, offset, out):
    for k in range(Q.shape[0]):
        joint_poses(Q[k], parent, placement, revolute, axis, q_index, scaling, offset, out[k])


@nb.njit(cache=True, nogil=True)
def _pair_shortfalls_into(points, pair_a, pair_b, pair_gap, out):
    """out[n, k] = max(pair_gap[k] - |points[n, pair_a[k]] - points[n, pair_b[k]]|, 0): the
    gather, difference and norm of numpy's version without its (N, pairs, 3) temporaries, the
    same floating-point operations in the same order (bit for bit equal)."""
    for n in range(points.shape[0]):
        for k in range(pair_a.shape[0]):
            i, j = pair_a[k], pair_b[k]
            dx = points[n, i, 0] - points[n, j, 0]
            dy = points[n, i, 1] - points[n, j, 1]
            dz = points[n, i, 2] - points[n, j, 2]
            short = pair_gap[k] - np.sqrt(dx * dx + dy * dy + dz * dz)
            out[n, k] = short if short > 0.0 else 0.0


def _finger_of_joint(hand, joint_id: int) -> int:
    """The index of the finger whose chain holds ``joint_id`` (-1: the palm)."""
    model = hand.model
    names = [set(f.joint_names) for f in hand.fingers]
    j = joint_id
    while j > 0:
        for i, joint_names in enumerate(names):
            if model.names[j] in joint_names:
                return i
        j = model.parents[j]
    return -1


class DistanceGrid:
    """The object's signed distance [m] sampled on a regular grid and interpolated (trilinear,
    scipy's ``RegularGridInterpolator``): the link samples' distances at microseconds a point.

    The grid spans the object's bounding box padded by ``pad`` on every side with ``cells``
    intervals along its longest side (cubic cells); beyond it every point counts as ``pad``
    away (farther than any sample's clearance). Exact at the grid's nodes (the object's own
    :meth:`~pinograsp.objects.MeshObject.signed_distance`); between them off by up to about a
    cell's size where the surface bends (edges, corners), which the full evaluation, not this
    proxy, decides.
    """

    def __init__(self, obj, pad: float, cells: int = 48):
        from scipy.interpolate import RegularGridInterpolator

        self.object = obj
        lo, hi = obj.vertices.min(axis=0) - pad, obj.vertices.max(axis=0) + pad
        step = float((hi - lo).max()) / cells
        axes = [np.linspace(a, b, max(int(np.ceil((b - a) / step)), 1) + 1) for a, b in zip(lo, hi, strict=True)]
        nodes = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        values = obj.signed_distance(nodes.reshape(-1, 3)).reshape(nodes.shape[:3])
        self._interpolate = RegularGridInterpolator(
            axes, values, method="linear", bounds_error=False, fill_value=pad
        )

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """(N,) [m] the interpolated signed distance of points (N, 3), positive outside."""
        return self._interpolate(points)


class LinkSamples:
    """Points on the hand's non-fingertip collision shapes (module docstring), in their joints'
    frames, with the clearance each needs and the finger it belongs to (-1: the palm).

    Args:
        hand: the :class:`~pinograsp.hands.Hand` (its collision shapes, its compiled kinematic
            tree).
        per_capsule: samples along a capsule's axis (the distal link's keep the first half).
        tips: also sample the distal link's other half and each fingertip sphere's centre, as
            samples checked against other fingers' only (:attr:`against_object` False).

    Attributes:
        against_object: (m,) bool, the samples checked against the object (all but the ones
            ``tips`` adds).
    """

    def __init__(self, hand, per_capsule: int = 4, tips: bool = False):
        self.hand = hand
        self.tree = hand.compiled_tree
        if self.tree is None:
            raise NotImplementedError(
                "the palm fit needs the hand's compiled kinematics (revolute and prismatic "
                "joints, pinograsp.kinematics_kernel)"
            )
        tip_joints = {int(hand.model.frames[f.tip_frame_id].parentJoint) for f in hand.fingers}
        joints, local, radius, finger, against_object = [], [], [], [], []
        grid = np.stack(np.meshgrid(*[np.linspace(-1.0, 1.0, 3)] * 3, indexing="ij"), -1)
        for shape in hand.collision_shapes:
            P, g = shape.placement, shape.geometry
            touching = []  # per sample: checked against the object
            if shape.is_fingertip:
                if not tips or not isinstance(g, coal.Sphere):
                    continue
                pts, rads, touching = [P[:3, 3]], [float(g.radius)], [False]
            elif shape.capsule is not None:
                a, b, rad = shape.capsule
                fractions = np.linspace(0.0, 1.0, per_capsule)
                if shape.joint_id in tip_joints:  # beside the contact
                    if tips:
                        touching = list(fractions <= 0.5)
                    else:
                        fractions = fractions[fractions <= 0.5]
                pts = [a + f * (b - a) for f in fractions]
                rads = [rad] * len(pts)
            elif isinstance(g, coal.Box):
                pts = list(grid.reshape(-1, 3) * np.asarray(g.halfSide) @ P[:3, :3].T + P[:3, 3])
                rads = [0.0] * len(pts)
            elif isinstance(g, coal.Sphere):
                pts, rads = [P[:3, 3]], [float(g.radius)]
            else:
                g.computeLocalAABB()
                lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
                corners = lo + (grid.reshape(-1, 3)[::2] + 1) / 2 * (hi - lo)
                pts = list(corners @ P[:3, :3].T + P[:3, 3])
                rads = [0.0] * len(pts)
            joints += [shape.joint_id] * len(pts)
            local += pts
            radius += rads
            finger += [_finger_of_joint(hand, shape.joint_id)] * len(pts)
            against_object += touching or [True] * len(pts)
        self.joints = np.array(joints, dtype=int)
        self.against_object = np.array(against_object, dtype=bool)
        # the rows checked against the object (None: all, no copy on the cost's hot path)
        self._touching = None if self.against_object.all() else np.flatnonzero(self.against_object)
        self.local = np.array(local, dtype=float).reshape(-1, 3)
        self.radius = np.array(radius, dtype=float)
        self.finger = np.array(finger, dtype=int)
        self._touching_radius = self.radius[self.against_object]
        on_finger = np.flatnonzero(self.finger >= 0)
        a, b = np.meshgrid(on_finger, on_finger, indexing="ij")
        pair = (self.finger[a] != self.finger[b]) & (a < b)
        self.pair_a, self.pair_b = a[pair], b[pair]
        self.pair_gap = self.radius[self.pair_a] + self.radius[self.pair_b] + LINK_MARGIN

    def points_palm(self, Q: np.ndarray) -> np.ndarray:
        """(N, m, 3) [m] the samples in the palm frame at configurations Q (N, nq)."""
        t = self.tree
        poses = np.empty((len(Q), len(t.parent), 4, 4))
        _batch_joint_poses(
            np.ascontiguousarray(Q, dtype=float), t.parent, t.placement, t.revolute, t.axis,
            t.q_index, t.scaling, t.offset, poses,
        )
        M = poses[:, self.joints]
        return np.einsum("nmij,mj->nmi", M[:, :, :3, :3], self.local) + M[:, :, :3, 3]

    def _distance(self, obj) -> DistanceGrid:
        if getattr(self, "_grid", None) is None or self._grid.object is not obj:
            self._grid = DistanceGrid(obj, pad=float(self.radius.max()) + 0.01)
        return self._grid

    def shortfalls(self, obj, Q: np.ndarray, t: np.ndarray, R: np.ndarray) -> np.ndarray:
        """(N,) [m²] the summed squared shortfalls of the samples' clearance from the object and
        between fingers, at configurations Q (N, nq) and palm poses t (N, 3), R (N, 3, 3)."""
        pP = self.points_palm(Q)
        touching = pP if self._touching is None else pP[:, self._touching]
        pO = np.einsum("nij,nmj->nmi", R, touching) + t[:, None, :]
        sd = self._distance(obj)(pO.reshape(-1, 3)).reshape(pO.shape[:2])
        inside = np.maximum(self._touching_radius + LINK_MARGIN - sd, 0.0)
        close = np.empty((len(pP), len(self.pair_a)))
        _pair_shortfalls_into(pP, self.pair_a, self.pair_b, self.pair_gap, close)
        return (inside**2).sum(axis=1) + (close**2).sum(axis=1)


@dataclass(frozen=True)
class PalmFit:
    """:meth:`PalmFitter.fit`'s result.

    Attributes:
        cost: the cost at the pose (module docstring).
        position: (3,) [m] the palm's position, object frame; rotvec: (3,) [rad] its rotation
            (norm at most pi).
        residual: (F,) [m] each finger's IK residual there.
        coordinates: (6,) the pose's grasp-centred coordinates (:meth:`PalmFitter.poses`), a
            start for another fit of the same targets.
    """

    cost: float
    position: np.ndarray
    rotvec: np.ndarray
    residual: np.ndarray
    coordinates: np.ndarray


class PalmFitter:
    """Palm poses for fingertip targets (module docstring), for one evaluator.

    Args:
        evaluator: the run's evaluator (hand, object).
        max_offset: [m] the largest grasp-centred palm offset (along an axis) a pose may have;
            None: bounded by the evaluator's palm box only.
        tips: the link cost also keeps the fingertips and the distal links' outer halves off
            other fingers (:class:`LinkSamples`).
    """

    def __init__(self, evaluator, max_offset: float | None = None, tips: bool = False):
        self.evaluator, self.hand, self.object = evaluator, evaluator.hand, evaluator.object
        mid_tips, _ = self.hand.tip_jacobians(self.hand.neutral()[None])
        self.mid_tip_centroid = mid_tips[0].mean(axis=0)
        self.max_offset, self.tips = max_offset, bool(tips)
        self.links = LinkSamples(self.hand, tips=tips)
        lo = self.hand.model.lowerPositionLimit
        hi = self.hand.model.upperPositionLimit
        self._mid, self._half = (lo + hi) / 2, np.maximum((hi - lo) / 2, 1e-9)

    def poses(self, targets: np.ndarray, Y: np.ndarray):
        """Grasp-centred pose coordinates Y (N, 6) = [offset d, rotation vector] -> palm
        positions (N, 3) and rotations (N, 3, 3) for ``targets`` (F, 3)."""
        R = Rotation.from_rotvec(Y[:, 3:]).as_matrix().reshape(len(Y), 3, 3)
        t = Y[:, :3] + targets.mean(axis=0) - R @ self.mid_tip_centroid
        return t, R

    def cost(self, targets: np.ndarray, Y: np.ndarray, links: bool = True):
        """The cost (N,) of poses Y (N, 6) (:meth:`poses`) and each finger's residual (N, F)."""
        t, R = self.poses(targets, Y)
        targets_P = np.einsum("nji,nfj->nfi", R, targets[None] - t[:, None, :])
        q, reachable, residual = self.hand.ik(targets_P)
        residual = np.where(reachable, 0.0, residual)
        cost = COST_PER_M2 * (residual**2).sum(axis=1)
        cost += COST_PER_M2 * np.minimum(self.object.signed_distance(t) - PALM_MARGIN, 0.0) ** 2
        cost += COMFORT * (((q - self._mid) / self._half) ** 2).mean(axis=1)
        if links:
            cost += COST_PER_M2 * self.links.shortfalls(self.object, q, t, R)
        if self.max_offset is not None:  # outside the search's offset cube
            excess = np.maximum(np.abs(Y[:, :3]) - self.max_offset, 0.0)
            cost += COST_PER_M2 * (excess**2).sum(axis=1)
        return cost, residual

    def screen(
        self, targets: np.ndarray, assignments: np.ndarray, rng: np.random.Generator,
        rotations: int = 2000,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(A,) the reach cost (with comfort, without links) of each assignment (A, F) of
        ``targets`` (F, 3) to the fingers (finger i touches target ``assignments[a, i]``), the
        least over ``rotations`` random palm rotations at offset 0 (the same for all), and the
        rotation vectors (A, 3) where each assignment has it.

        Each finger's IK is solved once per rotation and target (rotations x F x F), and an
        assignment's cost is the sum of its fingers' terms.
        """
        F = len(targets)
        Y = np.concatenate([np.zeros((rotations, 3)), Rotation.random(
            rotations, random_state=rng).as_rotvec().reshape(rotations, 3)], axis=1)
        t, R = self.poses(targets, Y)
        targets_P = np.einsum("nji,nfj->nfi", R, targets[None] - t[:, None, :])  # (M, F, 3)
        # row (m, j): target j for every finger
        every = np.repeat(targets_P[:, :, None, :], F, axis=2).reshape(rotations * F, F, 3)
        q, reachable, residual = self.hand.ik(every)
        residual = np.where(reachable, 0.0, residual).reshape(rotations, F, F)  # [m, j, i]
        excursion = ((q - self._mid) / self._half) ** 2  # (M*F, nq)
        per_finger = np.stack(
            [excursion[:, f.q_indices].sum(axis=1) for f in self.hand.fingers], axis=1
        ).reshape(rotations, F, F) / self.hand.nq  # [m, j, i]
        term = COST_PER_M2 * residual**2 + COMFORT * per_finger
        palm = COST_PER_M2 * np.minimum(self.object.signed_distance(t) - PALM_MARGIN, 0.0) ** 2
        A = np.asarray(assignments, dtype=int)
        fingers = np.arange(F)
        cost = term[:, A, fingers[None, :]].sum(axis=2) + palm[:, None]  # (M, A)
        best = np.argmin(cost, axis=0)
        return cost[best, np.arange(len(A))], Y[best, 3:]

    def fit(
        self,
        targets: np.ndarray,
        rng: np.random.Generator,
        starts: int = 2,
        evaluations: int = 1000,
        links: bool = True,
        popsize: int = 24,
        start: np.ndarray | None = None,
    ) -> PalmFit:
        """The best palm pose for ``targets`` (F, 3) of ``starts`` CMA-ES climbs of
        ``evaluations`` cost evaluations each: the first from ``start`` (6,) (grasp-centred pose
        coordinates, :meth:`poses`) if given, the others from random rotations at offset 0."""
        return self.fit_drawn(targets, fit_draws(rng, starts, start is not None), evaluations,
                              links, popsize, start)

    def fit_drawn(
        self,
        targets: np.ndarray,
        draws: list[tuple[np.ndarray | None, int]],
        evaluations: int = 1000,
        links: bool = True,
        popsize: int = 24,
        start: np.ndarray | None = None,
    ) -> PalmFit:
        """:meth:`fit` with its random draws made (:func:`fit_draws`): one (rotation vector or
        None, ``cma`` seed) a climb."""
        import cma

        best: tuple[float, np.ndarray, np.ndarray] | None = None
        for rotvec, seed in draws:
            if rotvec is None:
                y0 = np.asarray(start, dtype=float)
            else:
                y0 = np.concatenate([np.zeros(3), rotvec])
            options = {
                "popsize": popsize, "verbose": -9, "maxfevals": evaluations,
                "seed": int(seed), "CMA_stds": [0.05] * 3 + [1.0] * 3,
            }
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                es = cma.CMAEvolutionStrategy(y0, 0.3, options)
                while not es.stop():
                    Y = np.array(es.ask())
                    c, residual = self.cost(targets, Y, links)
                    es.tell(Y, c.tolist())
                    i = int(np.argmin(c))
                    if best is None or c[i] < best[0]:
                        best = (float(c[i]), Y[i].copy(), residual[i])
        assert best is not None
        cost, y, residual = best
        if self.max_offset is not None:
            y[:3] = np.clip(y[:3], -self.max_offset, self.max_offset)
        t, R = self.poses(targets, y[None])
        return PalmFit(cost, t[0], Rotation.from_matrix(R[0]).as_rotvec(), residual, y)


def fit_draws(rng: np.random.Generator, starts: int, given_start: bool) -> list:
    """The random draws of a fit of ``starts`` climbs (:meth:`PalmFitter.fit`), in its order:
    for each climb a random rotation vector (3,) (None for the first with a ``given_start``)
    and a ``cma`` seed."""
    draws = []
    for k in range(starts):
        rotvec = None if k == 0 and given_start else Rotation.random(random_state=rng).as_rotvec()
        draws.append((rotvec, int(rng.integers(1, 2**31 - 1))))
    return draws


@dataclass(frozen=True)
class FitJob:
    """One palm fit to run in any of the run's processes (:func:`fit_of_job`): the fitter's
    settings (``max_offset``, ``tips``) and :meth:`PalmFitter.fit_drawn`'s arguments."""

    max_offset: float | None
    tips: bool
    targets: np.ndarray
    draws: list
    evaluations: int
    links: bool = True
    start: np.ndarray | None = None


def palm_fitter(evaluator, max_offset: float | None = None, tips: bool = False) -> PalmFitter:
    """The evaluator's :class:`PalmFitter` of these settings, made once a process (its distance
    grid costs about a second)."""
    fitters = evaluator.__dict__.setdefault("_palm_fitters", {})
    key = (max_offset, bool(tips))
    if key not in fitters:
        fitters[key] = PalmFitter(evaluator, max_offset, tips)
    return fitters[key]


def fit_of_job(evaluator, job: FitJob) -> PalmFit:
    """The fit of ``job``, by the evaluator's fitter of its settings (:func:`palm_fitter`)."""
    fitter = palm_fitter(evaluator, job.max_offset, job.tips)
    return fitter.fit_drawn(job.targets, job.draws, job.evaluations, job.links, start=job.start)

"""One candidate vector -> a scored, explained grasp.

The candidate is x = [chart coordinates of each finger's contact (F * dim), palm position (3) [m],
palm rotation vector (3) [rad]], all in the object frame. The pipeline (``docs/evaluation.md``):

1. contacts: the chart maps each finger's coordinates to a surface point p and outward normal n;
2. fingertip-centre targets c = p + r n (r the fingertip radius), moved to the palm frame;
3. IK of every finger within joint limits (closed form for the DLR finger, numeric otherwise);
4. checks, with coal: each fingertip sphere touches the surface (|sd(c) - r| <= contact tolerance,
   sd the exact signed distance), no link or palm penetrates the object beyond the penetration
   tolerance, no two fingers collide;
5. H = the contact-point Jacobians (a point fixed on the distal link at c - r n), n_c(H), epsilon;
6. Q by the objective.

Feasible = every check passes, the grasp is force closure (epsilon above a tolerance relative to
the wrench scale) and, when a planner is given, a balancing squeeze exists (``docs/validation.md``;
links and the palm keep ``link_clearance`` from the object). An infeasible
candidate scores ``floor - 1 - 1000 * violation`` with ``floor`` the lowest Q a feasible grasp can
have and ``violation`` [m] the sum of the violations' sizes, so it ranks below every feasible
grasp and falls as the violation grows; a kinematically valid grasp that is not force closure has
violation 0 (it ranks above every kinematically invalid one).
"""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import coal
import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from . import closest_facet
from .charts import Chart
from .contact import Contact
from .contact_models import ContactModel, PointContact
from .errors import PinograspError, UnknownNameError
from .hands import Hand
from .kinematics_kernel import CompiledTree
from .objectives import GraspMeasures, Objective, get_term
from .objects import GraspObject
from .quality import (
    FORCE_CLOSURE_RTOL,
    clears_force_closure,
    epsilon_of_wrenches,
    origin_distance_to_hull,
)
from .spatial import PalmPose

#: how epsilon is computed (``docs/quality.md``)
EPSILON_SOLVERS = ("expanding_polytope", "qhull")

#: violation kinds that are flags (size 1.0), not distances
_FLAGS = ("force_closure", "squeeze")


@dataclass(frozen=True)
class Violation:
    """One reason a candidate is infeasible.

    Attributes:
        kind: ``unreachable``, ``contact``, ``penetration`` (a shape inside the object),
            ``clearance`` (a link or the palm closer than ``link_clearance``),
            ``finger_collision``, ``force_closure`` or ``squeeze`` (no balancing squeeze).
        where: the finger, shape or pair concerned.
        size: [m] how far the candidate is from satisfying it (1.0 for the flags
            ``force_closure`` and ``squeeze``).
    """

    kind: str
    where: str
    size: float


@dataclass(frozen=True)
class EvaluationResult:
    """A scored grasp.

    Attributes:
        quality: the score (Q when feasible).
        feasible: every check passes and the grasp is force closure.
        epsilon: Ferrari-Canny epsilon (0 when not computed).
        condition_number: n_c(H) (inf when not computed or singular).
        objective: Q from epsilon and n_c (nan when not computed).
        palm: palm pose in the object frame.
        q: (nq,) joint coordinates.
        contacts: one :class:`~pinograsp.contact.Contact` per finger.
        violations: what makes it infeasible.
        x: (n,) the candidate vector it was decoded from (chart coordinates, palm), when known.
    """

    quality: float
    feasible: bool
    epsilon: float
    condition_number: float
    objective: float
    palm: PalmPose
    q: np.ndarray
    contacts: tuple[Contact, ...]
    violations: tuple[Violation, ...] = ()
    x: np.ndarray | None = None

    @property
    def contact_points(self) -> np.ndarray:
        """(F, 3) [m] the contact points (object frame)."""
        return np.array([c.point for c in self.contacts])

    @property
    def contact_normals(self) -> np.ndarray:
        """(F, 3) the outward unit normals at the contacts."""
        return np.array([c.normal for c in self.contacts])

    @property
    def violation(self) -> float:
        """[m] total size of the geometric violations."""
        return float(sum(v.size for v in self.violations if v.kind not in _FLAGS))


@dataclass
class BatchEvaluation:
    """Scores of N candidates (arrays of shape (N,))."""

    quality: np.ndarray
    feasible: np.ndarray
    epsilon: np.ndarray
    condition_number: np.ndarray
    violation: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Tolerances:
    """Feasibility tolerances.

    Attributes:
        contact: [m] |sd(fingertip centre) - r| allowed.
        penetration: [m] depth allowed to the link that carries a fingertip (and to every shape
            when ``link_clearance`` is ``None``).
        check_finger_collisions: check shapes of different fingers against each other.
        link_clearance: [m] least gap between the object and the palm and every link that
            carries no fingertip (``None``: the ``penetration`` rule for them too).
        force_closure: epsilon must exceed this times the largest primitive wrench norm.
        check_unreachable: how a candidate with an unreachable finger is scored: ``False``, by its
            reach shortfall alone (the other checks skipped); ``True``, by the shortfall plus every
            other check's violation at the configuration the IK gets closest with. It changes only
            infeasible scores (what guides a search towards feasibility), never a feasible Q.
        grade_force_closure: an infeasible candidate's score also falls by the distance from the
            origin to its contact wrench hull (:func:`~pinograsp.quality.origin_distance_to_hull`,
            0 for a force-closure grasp); without it every candidate that lacks force closure
            but passes the other checks scores ``floor - 1``. Infeasible scores only.
    """

    contact: float = 0.001
    penetration: float = 0.001
    check_finger_collisions: bool = True
    link_clearance: float | None = 0.0005
    force_closure: float = FORCE_CLOSURE_RTOL
    check_unreachable: bool = False
    grade_force_closure: bool = False

    def required_gap(self, on_fingertip_link: bool) -> float:
        """[m] the least signed distance a non-fingertip shape must keep (negative: a depth)."""
        if on_fingertip_link or self.link_clearance is None:
            return -self.penetration
        return self.link_clearance


def _bounding_radius(geometry: coal.CollisionGeometry) -> float:
    if isinstance(geometry, coal.Sphere):
        return float(geometry.radius)
    if isinstance(geometry, coal.Capsule):
        return float(geometry.halfLength + geometry.radius)
    if isinstance(geometry, coal.Box):
        return float(np.linalg.norm(geometry.halfSide))
    geometry.computeLocalAABB()  # a radius about the shape's own origin, not its AABB's centre
    return float(geometry.aabb_radius + np.linalg.norm(geometry.aabb_center))


_BOX_SAMPLES = np.stack(np.meshgrid(*[np.linspace(-1.0, 1.0, 3)] * 3, indexing="ij"), -1).reshape(
    -1, 3
)


def _shape_gap(
    obj: GraspObject,
    geometry: coal.CollisionGeometry,
    pose: np.ndarray,
    request: coal.DistanceRequest,
    result: coal.DistanceResult,
    identity: coal.Transform3s,
) -> float:
    """[m] signed gap of a shape that is neither a sphere nor a capsule at ``pose`` (4, 4):
    coal's distance when apart (the centre's depth when the shape lies wholly inside), the
    deepest of 27 sample points of a box that cuts in, else coal's (unreliable) depth."""
    result.clear()
    tf = coal.Transform3s(pose[:3, :3], pose[:3, 3])
    d = coal.distance(obj.bvh, identity, geometry, tf, request, result)
    if d > 0:  # apart from the surface, but possibly entirely inside: test its centre
        centre = obj.signed_distance(pose[:3, 3][None])[0]
        return float(d if centre > 0 else centre)
    if isinstance(geometry, coal.Box):
        pts = (_BOX_SAMPLES * np.asarray(geometry.halfSide)) @ pose[:3, :3].T + pose[:3, 3]
        return min(0.0, float(obj.signed_distance(pts).min()))
    return float(d)


def segment_distances(
    p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
) -> np.ndarray:
    """(K,) [m] the distance between segments p0 -> p1 and q0 -> q1 (K, 3 each; a segment of
    zero length is a point), in closed form (Ericson, *Real-Time Collision Detection*, 5.1.9)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    tiny = 1e-18
    point_p, point_q = a <= tiny, e <= tiny
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = a * e - b * b
        s = np.where(denom > tiny * np.maximum(a * e, tiny), (b * f - c * e) / denom, 0.0)
        s = np.clip(s, 0.0, 1.0)
        t = np.where(point_q, 0.0, (b * s + f) / e)
        s_low = np.clip(np.where(point_p, 0.0, -c / a), 0.0, 1.0)
        s_high = np.clip(np.where(point_p, 0.0, (b - c) / a), 0.0, 1.0)
        s = np.where(t < 0, s_low, np.where(t > 1, s_high, s))
        t = np.clip(t, 0.0, 1.0)
        # a point p: t from projecting it; a point q: s from projecting it
        t = np.where(point_p & ~point_q, np.clip(f / e, 0.0, 1.0), t)
        s = np.where(point_q & ~point_p, np.clip(-c / a, 0.0, 1.0), s)
        s = np.where(point_p, 0.0, s)
        t = np.where(point_q, 0.0, t)
    gap = (p0 + s[:, None] * d1) - (q0 + t[:, None] * d2)
    return np.sqrt(np.einsum("ij,ij->i", gap, gap))


def shape_distances(
    hand: Hand,
    obj: GraspObject,
    q: np.ndarray,
    palm: PalmPose,
    shapes: np.ndarray | None = None,
    cap: float = 0.05,
) -> np.ndarray:
    """(K,) [m] signed distance of the hand's collision shapes (all, or the indices ``shapes``)
    from the object; gaps beyond ``cap`` [m] are only certified to exceed it.

    Positive: the gap; negative: the penetration depth. Spheres and capsules are exact (the
    capsule's axis minimised by the branch and bound of
    :meth:`~pinograsp.objects.GraspObject.segments_min_signed_distance`, to 0.25 mm, for gaps
    below 5 cm; a larger gap is reported as some value above 5 cm); other
    shapes as the evaluator checks them (:func:`_shape_gap`). Used by the pre-grasp and the tests, not in the evaluator's hot path.
    """
    poses = hand.collision_poses(q, palm)
    index = np.arange(len(poses)) if shapes is None else np.asarray(shapes, int)
    out = np.empty(len(index))
    req, res, eye = coal.DistanceRequest(), coal.DistanceResult(), coal.Transform3s()
    for slot, k in enumerate(index):
        shape, pose = hand.collision_shapes[k], poses[k]
        g = shape.geometry
        if isinstance(g, coal.Sphere):
            out[slot] = obj.signed_distance(pose[:3, 3][None])[0] - g.radius
        elif isinstance(g, coal.Capsule):
            ends = pose[:3, :3] @ np.array([[0, 0, -g.halfLength], [0, 0, g.halfLength]]).T
            p0, p1 = ends.T + pose[:3, 3]
            limit = g.radius + cap
            out[slot] = obj.segments_min_signed_distance(p0, p1, limit, exact=True)[0] - g.radius
        else:
            out[slot] = _shape_gap(obj, g, pose, req, res, eye)
    return out


class GraspEvaluator:
    """Scores candidate vectors for one hand, object and chart.

    Args:
        hand, obj, chart: what is grasped, by what, and how contacts are searched.
        objective: the objective Q.
        contact_model: the contact model of the wrenches (default: point contacts with the
            paper's friction pyramid, :class:`~pinograsp.contact_models.PointContact`).
        torque_scale: L [m] for epsilon (``None``: the object's max radius); the objective may
            override it (``paper_rescaled`` uses 1 m).
        tolerances: feasibility tolerances.
        palm_range: [m] half-size of the box of palm positions around the COM (default: the
            object's max radius plus the hand's reach).
        threads: threads for epsilon (the expanding polytope's batch, or qhull's hulls).
        epsilon_solver: ``"expanding_polytope"`` (:mod:`pinograsp.closest_facet`: the nearest
            facet only, certified exact) or ``"qhull"`` (the full joggled hull, the reference;
            they agree to the joggle's ~5e-10).
        planner: a :class:`~pinograsp.plan.GraspPlanner`: a grasp is then feasible only if a
            balancing squeeze exists (violation ``squeeze``); ``None``: not checked.
    """

    def __init__(
        self,
        hand: Hand,
        obj: GraspObject,
        chart: Chart,
        objective: Objective | None = None,
        contact_model: ContactModel | None = None,
        torque_scale: float | None = None,
        tolerances: Tolerances | None = None,
        palm_range: float | None = None,
        threads: int = 2,
        planner=None,
        epsilon_solver: str = "expanding_polytope",
    ):
        if chart.object is not obj:
            raise PinograspError("the chart was built for another object")
        self.hand, self.object, self.chart = hand, obj, chart
        self.objective = objective or Objective()
        self.contact_model = contact_model or PointContact()
        self.torque_scale = self.objective.torque_scale(
            obj.torque_scale if torque_scale is None else torque_scale
        )
        self.tolerances = tolerances or Tolerances()
        self.planner = planner
        self.n_fingers = len(hand.fingers)
        self.dim = chart.dim
        reach = self._hand_reach()
        self.palm_range = float(palm_range if palm_range is not None else obj.max_radius + reach)
        self.lower = np.concatenate(
            [np.tile(chart.lower, self.n_fingers), np.full(3, -self.palm_range), np.full(3, -np.pi)]
        )
        self.upper = np.concatenate(
            [np.tile(chart.upper, self.n_fingers), np.full(3, self.palm_range), np.full(3, np.pi)]
        )
        self.floor = self.objective.lower_bound()
        self._data = hand.model.createData()
        self._eye = coal.Transform3s()
        self._dreq, self._dres = coal.DistanceRequest(), coal.DistanceResult()
        if epsilon_solver not in EPSILON_SOLVERS:
            raise UnknownNameError("epsilon solver", epsilon_solver, EPSILON_SOLVERS)
        self.epsilon_solver = epsilon_solver
        self.threads = threads
        self._pool = (
            ThreadPoolExecutor(max_workers=threads)
            if threads > 1 and epsilon_solver == "qhull"
            else None
        )
        #: cumulative seconds per stage (chart, ik, coal_fk, checks_other, hull) and evaluations
        self.timings: dict[str, float] = {}
        shapes = hand.collision_shapes
        self._link_shapes = [k for k, s in enumerate(shapes) if not s.is_fingertip]
        self._shape_finger = hand.shape_fingers
        self._shape_radius = np.array([_bounding_radius(s.geometry) for s in shapes])
        self._shape_joints = sorted({s.joint_id for s in shapes})
        fingers = self._shape_finger
        self._pair_mask = np.triu(
            (fingers[:, None] >= 0) & (fingers[None] >= 0) & (fingers[:, None] != fingers[None]), 1
        )
        self._pair_reach = self._shape_radius[:, None] + self._shape_radius[None]
        # capsules and spheres: segment ends in the shape's frame (a sphere's: its centre twice;
        # other shapes: their origin) and radius, for the link checks and the finger pairs
        self._round = np.array(
            [isinstance(sh.geometry, (coal.Capsule, coal.Sphere)) for sh in shapes], dtype=bool
        )
        self._round_ends = np.zeros((len(shapes), 2, 3))
        self._round_radius = np.zeros(len(shapes))
        for k, sh in enumerate(shapes):
            if isinstance(sh.geometry, coal.Capsule):
                half = sh.geometry.halfLength
                self._round_ends[k] = [[0.0, 0.0, -half], [0.0, 0.0, half]]
            if self._round[k]:
                self._round_radius[k] = sh.geometry.radius
        self._capsule_shapes = [k for k in self._link_shapes if shapes[k].capsule is not None]
        self._other_link_shapes = [k for k in self._link_shapes if shapes[k].capsule is None]
        self._capsule_radius = np.array([shapes[k].capsule[2] for k in self._capsule_shapes])
        tip_joints = {hand.model.frames[f.tip_frame_id].parentJoint for f in hand.fingers}
        self._required_gap = np.array(
            [self.tolerances.required_gap(s.joint_id in tip_joints) for s in shapes]
        )
        # capsules: the axis must stay radius + required gap away
        self._capsule_threshold = np.array(
            [shapes[k].capsule[2] + self._required_gap[k] for k in self._capsule_shapes]
        )
        if np.any(self._capsule_threshold < 0):
            raise PinograspError("penetration_tolerance exceeds a capsule's radius")
        #: "compiled" (pinograsp.check_kernel) or "python" (the reference, the same verdicts)
        self.check_backend = "compiled"
        self._kernel_setup()
        self.attach_helpers([])

    def _kernel_setup(self) -> None:
        """Constant arrays of :func:`pinograsp.check_kernel.check_batch` (the hand's tree, its
        fingertip frames and shapes, the finger pairs, capsules and other link shapes)."""
        shapes = self.hand.collision_shapes
        self._k_placements = np.ascontiguousarray([s.placement for s in shapes], dtype=float)
        pair_a, pair_b = np.nonzero(self._pair_mask)  # row-major: np.argwhere's order
        self._k_pair_a, self._k_pair_b = pair_a.astype(np.int64), pair_b.astype(np.int64)
        self._k_pair_reach = np.ascontiguousarray(self._pair_reach[pair_a, pair_b])
        self._k_caps = np.array(self._capsule_shapes, dtype=np.int64)
        self._k_cap_threshold = np.ascontiguousarray(self._capsule_threshold, dtype=float)
        self._k_others = np.array(self._other_link_shapes, dtype=np.int64)
        self._k_others_radius = self._shape_radius[self._k_others].copy()
        self._k_others_required = self._required_gap[self._k_others].copy()
        self._k_shape_joint = np.array([s.joint_id for s in shapes], dtype=np.int64)
        fingers = self.hand.fingers
        frames = self.hand.model.frames
        self._k_tip_joint = np.array([frames[f.tip_frame_id].parentJoint for f in fingers])
        self._k_tip_placement = np.ascontiguousarray(
            [frames[f.tip_frame_id].placement.homogeneous for f in fingers], dtype=float
        )
        self._tree = self.hand.compiled_tree  # None: Pinocchio's FK (a tree it does not support)
        nj = self.hand.model.njoints
        self._k_no_tree = CompiledTree(  # typed placeholders when the kernel reads the FK
            np.zeros(nj, dtype=np.int64), np.zeros((nj, 4, 4)), np.zeros(nj, dtype=np.bool_),
            np.zeros((nj, 3)), np.zeros(nj, dtype=np.int64), np.ones(nj), np.zeros(nj),
            self.hand.model.nv,
        )

    # ------------------------------------------------------------------ setup helpers
    def _hand_reach(self) -> float:
        """Largest distance from the palm origin to a fingertip centre over 200 random poses."""
        rng = np.random.default_rng(0)
        qs = self.hand.random_configuration(rng, 200)
        p, _ = self.hand.tip_jacobians(qs)
        return float(np.linalg.norm(p, axis=-1).max())

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __enter__(self) -> GraspEvaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ encoding
    @property
    def n_variables(self) -> int:
        return self.n_fingers * self.dim + 6

    def encode(self, coords: np.ndarray, palm: PalmPose) -> np.ndarray:
        """(F, dim) chart coordinates and a palm pose -> candidate vector."""
        return np.concatenate([np.asarray(coords, float).ravel(), palm.position, palm.rotvec])

    def decode(self, X: np.ndarray):
        """Candidates (N, n) -> surface points, palm positions (N, 3) and rotations (N, 3, 3)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        n = len(X)
        coords = X[:, : self.n_fingers * self.dim].reshape(n * self.n_fingers, self.dim)
        surface = self.chart.map(coords)
        positions = X[:, -6:-3]
        rotations = Rotation.from_rotvec(X[:, -3:]).as_matrix().reshape(n, 3, 3)
        return surface, positions, rotations

    # ------------------------------------------------------------------ evaluation
    def evaluate_batch(self, X: np.ndarray, stop_early: bool = False) -> BatchEvaluation:
        """Score N candidates (N, n) at once; see the module docstring.

        ``stop_early``: stop a candidate's checks at its first violated one (cheaper; its
        violation is then only a part of the total, so use it where only feasibility matters).
        """
        out = self._run(np.atleast_2d(X), details=False, stop_early=stop_early)
        return out  # type: ignore[return-value]

    def evaluate(self, x: np.ndarray) -> EvaluationResult:
        """Score one candidate (n,) with the full explanation."""
        return self._run(np.atleast_2d(x), details=True)[0]  # type: ignore[index]

    def evaluate_many(self, X: np.ndarray) -> list[EvaluationResult]:
        """Score N candidates (N, n) at once, each with the full explanation."""
        return self._run(np.atleast_2d(X), details=True)  # type: ignore[return-value]

    # ------------------------------------------------------------------ helper processes
    def attach_helpers(self, helpers: list) -> None:
        """Score part of every batch in these helper processes
        (:mod:`pinograsp.evaluation_pool`; an empty list: one process)."""
        self._helpers = list(helpers)
        self.helper_processes = len(self._helpers)
        if helpers:
            from .evaluation_pool import evaluator_signature

            self._signature = evaluator_signature(self)
        self.helper_candidates = 0
        self.helper_jobs = 0
        self.helper_failures: list[str] = []

    def detach_helpers(self) -> list:
        """Stop using helper processes; returns the ones still alive."""
        helpers = [h for h in self._helpers if h.alive]
        for helper in self._helpers:
            helper.in_use = False  # free for the next run
        self._helpers = []
        return helpers

    def _run(self, X: np.ndarray, details: bool, stop_early: bool = False):
        if not self._helpers:
            return self._run_local(X, details, stop_early)
        from .evaluation_pool import MIN_SPLIT, split_batch

        helpers = [h for h in self._helpers if h.ready(self._signature)]
        if len(X) < MIN_SPLIT or not helpers:
            self._note_failed_helpers()
            return self._run_local(X, details, stop_early)

        def collect(helper, idx):
            out, timings = helper.collect()
            self.helper_candidates += len(idx)
            for key, value in timings.items():
                self.timings[key] = self.timings.get(key, 0.0) + value
            return out

        scored = self._spread(
            helpers, split_batch(len(X), len(helpers) + 1),
            lambda helper, idx: helper.submit(X[idx], details, stop_early), collect,
            lambda idx: self._run_local(X[idx], details, stop_early, threads=1),
        )
        return _merge(len(X), scored, details)

    def _spread(self, helpers: list, parts: list, submit, collect, local) -> list:
        """Work split into index parts (``parts[0]`` this process's, one more a helper):
        ``submit(helper, idx)`` sends a part, ``local(idx)`` runs one here (the first, and any a
        helper cannot take or fails on: the same answer), ``collect(helper, idx)`` returns a
        helper's. (idx, result) for every part; on an interrupt a helper whose answer may still
        come is ended and dropped (not a failure)."""
        from .evaluation_pool import HelperFailed

        mine, sent = [parts[0]], []
        try:
            for helper, idx in zip(helpers, parts[1:], strict=False):  # parts may be fewer
                try:
                    submit(helper, idx)
                    sent.append((helper, idx))
                except HelperFailed:
                    mine.append(idx)  # run here
            done = [(idx, local(idx)) for idx in mine]
            for helper, idx in sent:
                try:
                    out = collect(helper, idx)
                except HelperFailed:  # run here instead: the same answer
                    out = local(idx)
                done.append((idx, out))
        except BaseException:
            for helper, _ in sent:  # an answer may still be on its way: not reusable
                if helper._pending:
                    helper.close()
                    self._helpers.remove(helper)  # ended on purpose, not a failure
            raise
        self._note_failed_helpers()
        return done

    def sharing_processes(self) -> int:
        """The processes that would share work now: this one and the helpers ready (never
        blocks); split work into this many jobs for :meth:`share`."""
        return 1 + sum(h.ready(self._signature) for h in self._helpers)

    def share(self, task: str, jobs: list) -> list:
        """A shared task's results for every job, in order
        (:data:`~pinograsp.evaluation_pool.SHARED_TASKS`): with helpers ready, the jobs are
        split into contiguous chunks, the first run here (epsilon in one thread) while the
        helpers run the others; a helper that fails has its chunk run here. Each job's result
        depends on the job alone, so the results are those of one process, bit for bit."""
        from .evaluation_pool import run_task

        helpers = [h for h in self._helpers if h.ready(self._signature)]
        if not helpers or len(jobs) < 2:
            self._note_failed_helpers()
            return run_task(self, task, jobs)

        def local(idx):
            threads, self.threads = self.threads, 1  # the other core is the helper's
            try:
                return run_task(self, task, [jobs[i] for i in idx])
            finally:
                self.threads = threads

        def collect(helper, idx):
            out = helper.collect_task()
            self.helper_jobs += len(idx)
            return out

        parts = [idx for idx in np.array_split(np.arange(len(jobs)), len(helpers) + 1)
                 if len(idx)]
        results = {}
        for idx, out in self._spread(
            helpers, parts, lambda helper, idx: helper.submit_task(task, [jobs[i] for i in idx]),
            collect, local,
        ):
            results.update(zip(idx, out, strict=True))
        return [results[i] for i in range(len(jobs))]

    def _note_failed_helpers(self) -> None:
        for helper in [h for h in self._helpers if not h.alive]:
            self.helper_failures.append(helper.error or "it exited")
            self._helpers.remove(helper)

    def _run_local(
        self, X: np.ndarray, details: bool, stop_early: bool = False, threads: int | None = None
    ):
        t0 = time.perf_counter()
        hand, F, r = self.hand, self.n_fingers, self.hand.fingertip_radius
        n = len(X)
        surface, positions, rotations = self.decode(X)
        p = surface.points.reshape(n, F, 3)
        nrm = surface.normals.reshape(n, F, 3)
        targets_O = p + r * nrm
        targets_P = np.einsum("nfj,nji->nfi", targets_O - positions[:, None, :], rotations)
        t1 = time.perf_counter()

        q, reachable, residual = hand.ik(targets_P)
        residual = np.where(reachable, 0.0, residual)
        t2 = time.perf_counter()

        violation = residual.sum(axis=1)
        reach_ok = violation == 0
        J_contact = np.zeros((n, F, 3, hand.model.nv))
        per_candidate_violations: list[list[Violation]] = [[] for _ in range(n)]
        if details:
            for k in range(n):
                for i, f in enumerate(hand.fingers):
                    if residual[k, i] > 0:
                        per_candidate_violations[k].append(
                            Violation("unreachable", f.name, float(residual[k, i]))
                        )
        tc = time.perf_counter()
        # unreachable fingers: the other checks at the IK's closest configuration, or skipped
        checked = np.arange(n) if self.tolerances.check_unreachable else np.flatnonzero(reach_ok)
        if len(checked):
            J_checked = np.zeros((len(checked), F, 3, hand.model.nv))
            found = self._check_many(
                q[checked], positions[checked], rotations[checked], nrm[checked], J_checked,
                stop_early,
            )
            J_contact[checked] = J_checked
            for k, vs in zip(checked, found, strict=True):
                if vs:
                    violation[k] += sum(v.size for v in vs)
                    if details:
                        per_candidate_violations[k] += vs
        t_coal = time.perf_counter() - tc
        t3 = time.perf_counter()

        kin_ok = violation == 0
        nc = np.full(n, np.inf)
        if kin_ok.any():
            nc[kin_ok] = hand.jacobian_condition_numbers(J_contact[kin_ok])
        eps = np.zeros(n)
        idx = np.flatnonzero(kin_ok)
        wrench_sets = np.empty((0, 0, 6))  # (K, g, 6): the kinematically valid candidates'
        if len(idx):  # a contact's wrenches are its own: every candidate's contacts in one call
            wrench_sets = self.contact_model.wrenches(
                p[idx].reshape(-1, 3), nrm[idx].reshape(-1, 3), self.torque_scale
            ).reshape(len(idx), -1, 6)
        fc = np.zeros(n, dtype=bool)
        if len(idx):
            eps[idx], fc[idx] = self.force_closure_epsilons(wrench_sets, threads)
        t4 = time.perf_counter()
        squeeze_ok = np.ones(n, dtype=bool)
        shortfall = np.zeros(n)  # [N] how far the best squeeze's forces leave the cones
        closing = np.flatnonzero(kin_ok & fc)
        if self.planner is not None and len(closing):
            J_O = np.einsum("kij,kfjv->kfiv", rotations[closing], J_contact[closing])
            shortfall[closing] = self.planner.shortfalls(q[closing], p[closing], nrm[closing], J_O)
            squeeze_ok[closing] = shortfall[closing] <= 1e-6
        t5 = time.perf_counter()
        feasible = kin_ok & fc & squeeze_ok
        terms = {name: get_term(name) for name in self.objective.extra_terms}  # beyond eps, 1/n_c
        extra = {name: np.zeros(n) for name in terms}
        for k, W in zip(idx, wrench_sets, strict=True) if terms else ():
            # one measures object a grasp, so terms that share a hull compute it once
            measures = GraspMeasures(
                p[k], nrm[k], W, eps[k], nc[k], self.contact_model, self.torque_scale
            )
            for name, term in terms.items():
                extra[name][k] = term.value(measures)
        t6 = time.perf_counter()
        objective = np.where(kin_ok, self.objective(eps, nc, extra), np.nan)
        # a force-closure grasp without a squeeze ranks above one that is not force closure:
        # floor - 1 + 0.5 / (1 + shortfall / 1 N), closer to the floor as the shortfall shrinks
        near = np.where(squeeze_ok, 0.0, 0.5 / (1.0 + shortfall))  # shortfall inf: 0
        deficit = np.zeros(n)  # how far the origin lies outside the wrench hull (graded only)
        if self.tolerances.grade_force_closure:
            deficit = self._force_closure_deficits(p, nrm, ~(kin_ok & fc))
        quality = np.where(
            feasible, objective, self.floor - 1.0 - 1000.0 * violation + near - deficit
        )
        timings = {
            "chart": t1 - t0,
            "ik": t2 - t1,
            "coal_fk": t_coal,
            "checks_other": (t3 - t2) - t_coal,
            "hull": t4 - t3,
            "squeeze": t5 - t4,
            "terms": t6 - t5,
        }
        for key, value in timings.items():
            self.timings[key] = self.timings.get(key, 0.0) + value
        self.timings["evaluations"] = self.timings.get("evaluations", 0) + n
        if not details:
            return BatchEvaluation(quality, feasible, eps, nc, violation, timings)
        results = []
        for k in range(n):
            vs = per_candidate_violations[k]
            if kin_ok[k] and eps[k] == 0:
                vs = [*vs, Violation("force_closure", "grasp", 1.0)]
            elif kin_ok[k] and not squeeze_ok[k]:
                vs = [*vs, Violation("squeeze", "grasp", 1.0)]
            results.append(
                EvaluationResult(
                    quality=float(quality[k]),
                    feasible=bool(feasible[k]),
                    epsilon=float(eps[k]),
                    condition_number=float(nc[k]),
                    objective=float(objective[k]),
                    palm=PalmPose(positions[k], rotations[k]),
                    q=q[k].copy(),
                    contacts=tuple(
                        Contact(f.name, p[k, i], nrm[k, i]) for i, f in enumerate(hand.fingers)
                    ),
                    violations=tuple(vs),
                    x=np.array(X[k], dtype=float),
                )
            )
        return results

    def force_closure_epsilons(
        self, wrench_sets: np.ndarray, threads: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """epsilon (B,) of each wrench set (B, g, 6) by the evaluator's solver, 0 where the set is
        not force closure, and that test (B,) bool: epsilon clearly above zero for the wrenches'
        scale (a grasp whose origin lies on the hull's boundary gets epsilon ~ 1e-11 from the
        joggled hull)."""
        if self.epsilon_solver == "expanding_polytope":
            eps = closest_facet.epsilons(wrench_sets, self.threads if threads is None else threads)
        elif self._pool is not None and len(wrench_sets) > 1:
            eps = np.array(list(self._pool.map(epsilon_of_wrenches, wrench_sets)), dtype=float)
        else:
            eps = np.array([epsilon_of_wrenches(W) for W in wrench_sets], dtype=float)
        fc = np.array(
            [clears_force_closure(e, W, self.tolerances.force_closure)
             for e, W in zip(eps, wrench_sets, strict=True)],
            dtype=bool,
        )
        return np.where(fc, eps, 0.0), fc

    def _force_closure_deficits(self, p: np.ndarray, nrm: np.ndarray, which: np.ndarray):
        """(n,) the origin's distance to each ``which`` candidate's wrench hull (0 elsewhere)."""
        deficit = np.zeros(len(p))
        todo = np.flatnonzero(which)
        if len(todo):
            W = self.contact_model.wrenches(
                p[todo].reshape(-1, 3), nrm[todo].reshape(-1, 3), self.torque_scale
            ).reshape(len(todo), -1, 6)
            deficit[todo] = [origin_distance_to_hull(w) for w in W]
        return deficit

    def check_configuration(
        self, q: np.ndarray, palm: PalmPose, normals: np.ndarray
    ) -> list[Violation]:
        """The contact, penetration, clearance and finger-collision checks of a hand
        configuration ``q`` (nq,) at ``palm`` whose fingertips touch where the outward
        ``normals`` (F, 3) point (object frame); IK and force closure are not part of it."""
        J = np.zeros((self.n_fingers, 3, self.hand.model.nv))
        return self._check(np.asarray(q, float), palm.position, palm.rotation, normals, J)

    def _check(
        self,
        q: np.ndarray,
        t: np.ndarray,
        R: np.ndarray,
        normals_O: np.ndarray,
        J_out: np.ndarray,
        stop_early: bool = False,
    ) -> list[Violation]:
        """Fingertip contact, penetration and finger-collision checks of one candidate
        (:meth:`_check_many` of one); fills ``J_out`` (F, 3, nv)."""
        return self._check_many(q[None], t[None], R[None], normals_O[None], J_out[None], stop_early)[0]

    def _check_many(
        self,
        q: np.ndarray,
        t: np.ndarray,
        R: np.ndarray,
        normals_O: np.ndarray,
        J_out: np.ndarray,
        stop_early: bool = False,
    ) -> list[list[Violation]]:
        """Fingertip contact, penetration and finger-collision checks of K candidates.

        Args:
            q: (K, nq) joint positions; t, R: (K, 3), (K, 3, 3) palm poses (object frame);
            normals_O: (K, F, 3) the contacts' outward normals (object frame).
            J_out: out (K, F, 3, nv) the contact-point Jacobians (palm axes).
            stop_early: a candidate's checks stop after the first stage with a violation.

        The kinematics and the geometry of the whole batch run in one compiled call
        (:func:`pinograsp.check_kernel.check_batch`; Pinocchio's FK first for a tree the
        compiled kinematics does not support), and only candidates with something to report go
        through Python; ``check_backend = "python"`` or an object answering with coal takes the
        reference path candidate by candidate.
        """
        if self.check_backend == "python" or self.object.closest_point_backend != "tree":
            return [
                self._check_python(*args, stop_early)
                for args in zip(q, t, R, normals_O, J_out, strict=True)
            ]
        from .check_kernel import check_batch

        hand, obj, tol = self.hand, self.object, self.tolerances
        K, F = len(q), self.n_fingers
        S, P = len(hand.collision_shapes), len(self._k_pair_a)
        normals_P = np.einsum("kfj,kji->kfi", normals_O, R)
        Ts = np.zeros((K, 4, 4))
        Ts[:, :3, :3], Ts[:, :3, 3], Ts[:, 3, 3] = R, t, 1.0
        oMi = np.empty((K, hand.model.njoints, 4, 4))
        tips_P = np.empty((K, F, 3))
        tree = self._tree
        if tree is None:  # Pinocchio's kinematics, candidate by candidate
            for k in range(K):
                tips_P[k] = self._kinematics(q[k], R[k], normals_O[k], J_out[k])
                oMi[k] = [m.homogeneous for m in self._data.oMi]
        poses = np.empty((K, S, 4, 4))
        pair_close, pair_gap = np.zeros((K, P), dtype=np.bool_), np.empty((K, P))
        tip_gap, cap_closest = np.empty((K, F)), np.empty((K, len(self._k_caps)))
        other_open = np.zeros((K, len(self._k_others)), dtype=np.bool_)
        stages = np.zeros(K, dtype=np.int64)
        ref = tree or self._k_no_tree
        normals, offsets = obj.hull_planes
        check_batch(
            tree is not None, np.ascontiguousarray(q, dtype=float), Ts, normals_P, ref.parent,
            ref.placement, ref.revolute, ref.axis, ref.q_index, ref.scaling, ref.offset,
            self._k_tip_joint, self._k_tip_placement, self._k_shape_joint, self._k_placements,
            self._round_ends, self._round, self._round_radius, self._k_pair_a, self._k_pair_b,
            self._k_pair_reach, bool(tol.check_finger_collisions), float(hand.fingertip_radius),
            float(tol.contact), self._k_caps, self._k_cap_threshold, 2.5e-4, self._k_others,
            self._k_others_radius, self._k_others_required, normals, offsets, *obj._compiled,
            bool(stop_early), oMi, tips_P, J_out, poses, pair_close, pair_gap, tip_gap,
            cap_closest, other_open, stages,
        )
        # a candidate reports nothing unless a pair may touch (or needs coal), a fingertip is off
        # the surface, a capsule comes too close, a shape needs coal, or its checks stopped early
        flagged = (
            (np.abs(tip_gap) - tol.contact > 0).any(axis=1)
            | (cap_closest < self._k_cap_threshold).any(axis=1)
            | other_open.any(axis=1)
            | (stages != 3)
        )
        if tol.check_finger_collisions:
            flagged |= (pair_close & ~(pair_gap > 0)).any(axis=1)
        out: list[list[Violation]] = [[] for _ in range(K)]
        for k in np.flatnonzero(flagged):
            out[k] = self._kernel_violations(
                pair_close[k], pair_gap[k], tip_gap[k], cap_closest[k], other_open[k], poses[k],
                int(stages[k]), stop_early,
            )
        return out

    def _kernel_violations(
        self, pair_close, pair_gap, tip_gap, cap_closest, other_open, poses, stage, stop_early
    ) -> list[Violation]:
        """The violations of one candidate from :func:`~pinograsp.check_kernel.check_batch`'s
        outputs (its row of each), in the reference path's order."""
        violations: list[Violation] = []
        if self.tolerances.check_finger_collisions:
            close = np.flatnonzero(pair_close)
            pairs = np.stack([self._k_pair_a[close], self._k_pair_b[close]], axis=1)
            violations += self._pair_violations(pairs, pair_gap[close], poses)
            if stop_early and violations:
                return violations
        violations += self._contact_violations(tip_gap)
        if stop_early and violations:
            return violations
        if stage != 3:  # the kernel stops early only on a violation found above
            raise PinograspError(f"the check kernel stopped at stage {stage} without a violation")
        violations += self._capsule_violations(cap_closest)
        return violations + self._coal_shape_violations(self._k_others[other_open], poses)

    def _pair_violations(
        self, pairs: np.ndarray, gaps: np.ndarray, poses: np.ndarray
    ) -> list[Violation]:
        """Finger collisions of the close shape pairs (P, 2) whose gaps (P,) [m] are known (NaN:
        a shape that is not round, coal decides at the poses (S, 4, 4))."""
        shapes, out = self.hand.collision_shapes, []
        for (a, b), d in zip(pairs, gaps, strict=True):
            if np.isnan(d):
                d = self._coal_pair_distance(poses, a, b)
            if d <= 0:
                name = f"{shapes[a].name}/{shapes[b].name}"
                out.append(Violation("finger_collision", name, float(max(-d, 1e-6))))
        return out

    def _contact_violations(self, tip_gap: np.ndarray) -> list[Violation]:
        """Fingertips whose sphere's signed distance (F,) [m] leaves the contact tolerance."""
        out = []
        for f, gap in zip(self.hand.fingers, tip_gap, strict=True):
            excess = abs(gap) - self.tolerances.contact
            if excess > 0:
                out.append(Violation("contact", f.name, float(excess)))
        return out

    def _capsule_violations(self, closest: np.ndarray) -> list[Violation]:
        """Link capsules whose axis comes closer (C,) [m] than radius + required gap."""
        shapes, threshold, out = self.hand.collision_shapes, self._capsule_threshold, []
        for j in np.flatnonzero(closest < threshold):
            kind = "penetration" if closest[j] < self._capsule_radius[j] else "clearance"
            size = float(threshold[j] - closest[j])
            out.append(Violation(kind, shapes[self._capsule_shapes[j]].name, size))
        return out

    def _coal_shape_violations(self, indices, poses: np.ndarray) -> list[Violation]:
        """Penetration / clearance of the link shapes ``indices`` that are neither spheres nor
        capsules, by coal (:func:`_shape_gap`), at their poses (S, 4, 4)."""
        shapes, out = self.hand.collision_shapes, []
        for k in indices:
            sh = shapes[k]
            gap = _shape_gap(self.object, sh.geometry, poses[k], self._dreq, self._dres, self._eye)
            required = self._required_gap[k]
            if gap < required:
                kind = "penetration" if gap < 0 else "clearance"
                out.append(Violation(kind, sh.name, float(required - gap)))
        return out

    def _kinematics(
        self, q: np.ndarray, R: np.ndarray, normals_O: np.ndarray, J_out: np.ndarray
    ) -> np.ndarray:
        """Pinocchio's FK at q (into the evaluator's data) and the contact-point Jacobians into
        ``J_out`` (F, 3, nv; palm axes: the fingertip centre's, moved to the contact r along
        -n); returns the fingertip centres (F, 3), palm frame."""
        hand, model, data = self.hand, self.hand.model, self._data
        r = hand.fingertip_radius
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        tips_P = np.array([data.oMf[f.tip_frame_id].translation for f in hand.fingers])
        normals_P = normals_O @ R
        for i, f in enumerate(hand.fingers):
            J6 = pin.getFrameJacobian(model, data, f.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
            nx, ny, nz = normals_P[i]
            skew = np.array([[0.0, -nz, ny], [nz, 0.0, -nx], [-ny, nx, 0.0]])
            J_out[i] = J6[:3] + r * (skew @ J6[3:])
        return tips_P

    def _coal_pair_distance(self, poses: np.ndarray, a: int, b: int) -> float:
        """[m] coal's distance of shapes a and b at their poses (4, 4) (not both round)."""
        shapes, res = self.hand.collision_shapes, self._dres
        pa, pb = poses[a], poses[b]
        res.clear()
        return coal.distance(
            shapes[a].geometry,
            coal.Transform3s(pa[:3, :3], pa[:3, 3]),
            shapes[b].geometry,
            coal.Transform3s(pb[:3, :3], pb[:3, 3]),
            self._dreq,
            res,
        )

    def _check_python(
        self,
        q: np.ndarray,
        t: np.ndarray,
        R: np.ndarray,
        normals_O: np.ndarray,
        J_out: np.ndarray,
        stop_early: bool = False,
    ) -> list[Violation]:
        """:meth:`_check` in numpy and coal, a candidate at a time (the reference)."""
        hand, data, obj = self.hand, self._data, self.object
        tol = self.tolerances
        r = hand.fingertip_radius
        violations: list[Violation] = []
        tips_P = self._kinematics(q, R, normals_O, J_out)
        tips_O = tips_P @ R.T + t

        # poses of every collision shape in the object frame
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, t
        omi = data.oMi
        shapes = hand.collision_shapes
        joint_T = {j: T @ omi[j].homogeneous for j in self._shape_joints}
        poses = np.array([joint_T[sh.joint_id] @ sh.placement for sh in shapes])

        # cheapest first: finger-finger collisions (a broad phase, then few coal calls)
        # every shape's axis ends in the object frame, (S, 2, 3)
        ends = np.einsum("kij,kej->kei", poses[:, :3, :3], self._round_ends)
        ends += poses[:, None, :3, 3]
        if tol.check_finger_collisions:
            violations += self._finger_collisions(poses, ends)
            if stop_early and violations:
                return violations

        # Links and palm against the object. Capsules: an exact branch and bound on the signed
        # distance along their axes (coal's capsule-to-mesh distance costs 0.1-0.4 ms a call,
        # and its depth into a triangle soup is unreliable). Other shapes: coal's distance, then
        # the exact signed distance of sample points for the depth.
        violations += self._contact_violations(obj.signed_distance(tips_O) - r)
        if stop_early and violations:
            return violations
        caps = self._capsule_shapes
        if caps:
            closest = obj.segments_min_signed_distance(
                ends[caps, 0], ends[caps, 1], self._capsule_threshold
            )
            violations += self._capsule_violations(closest)
        others = self._other_link_shapes
        if others:  # broad phase: shapes that a convex-hull plane keeps far enough need no query
            bound = obj.distance_lower_bound(poses[others, :3, 3]) - self._shape_radius[others]
            others = [k for k, b in zip(others, bound, strict=True) if b < self._required_gap[k]]
        return violations + self._coal_shape_violations(others, poses)

    def _finger_collisions(self, poses: np.ndarray, ends: np.ndarray) -> list[Violation]:
        """Shapes of different fingers that touch (broad phase on bounding spheres, then coal)."""
        centres = poses[:, :3, 3]
        dist = np.linalg.norm(centres[:, None] - centres[None], axis=-1)
        close = np.argwhere(self._pair_mask & (dist <= self._pair_reach))
        if not len(close):
            return []
        # capsules and spheres: the distance of their axes (a sphere's is a point) less the radii,
        # in closed form for every close pair at once; other shapes: coal, one pair at a time
        round_pair = self._round[close[:, 0]] & self._round[close[:, 1]]
        gaps = np.full(len(close), np.nan)
        if round_pair.any():
            a, b = close[round_pair, 0], close[round_pair, 1]
            gaps[round_pair] = (
                segment_distances(ends[a, 0], ends[a, 1], ends[b, 0], ends[b, 1])
                - self._round_radius[a]
                - self._round_radius[b]
            )
        return self._pair_violations(close, gaps, poses)


def _merge(n: int, parts: list, details: bool):
    """Reassemble a batch of ``n`` scored in parts: [(indices, BatchEvaluation or results)]."""
    if details:
        results: list = [None] * n
        for idx, out in parts:
            for k, r in zip(idx, out, strict=True):
                results[k] = r
        return results
    fields = ("quality", "feasible", "epsilon", "condition_number", "violation")
    arrays = {}
    for name in fields:
        first = getattr(parts[0][1], name)
        arrays[name] = np.empty(n, dtype=first.dtype)
        for idx, out in parts:
            arrays[name][idx] = getattr(out, name)
    timings: dict[str, float] = {}
    for _, out in parts:
        for key, value in out.timings.items():
            timings[key] = timings.get(key, 0.0) + value
    return BatchEvaluation(**arrays, timings=timings)

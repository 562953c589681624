"""The seed grasp: the first feasible grasp, from which the search starts.

Two methods (``seed_grasp.method``):

- ``approach`` (default; GraspIt!'s auto-grasp): a surface point is drawn, the palm approaches
  along its inward normal (the hand's approach axis — palm origin to the mid-range grasp centre —
  turned onto it, a random roll about it), is backed off until the palm clears the object, and
  every finger closes along its own joint path (each joint from its opening limit to its closing
  limit; joints that move the fingertip sideways stay at mid-range) until its fingertip sphere
  touches the surface; a closing in which fingers cross or a link cuts into the object is
  discarded (as GraspIt!'s auto-grasp stops at any collision). The touching contacts are scored by
  the full evaluator (one evaluation an approach).
- ``random`` (the paper's "initial force-closure grasp by trial and error", kept for the paper's
  configurations): see below.

For ``random``, palm poses are drawn around the object: a uniformly random orientation, and a position that puts
the hand's grasp centre (the mean fingertip centre at mid-range joints) near the object's COM, with
a random offset. For each pose, contact candidates are drawn uniformly *on the surface* (by area,
then turned into chart coordinates with the chart's inverse, so that a distorted chart does not
bias the seed), each finger keeps the ones it can reach, and a few random combinations are scored
by the full evaluator. The first feasible force-closure grasp is the seed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import PinograspError
from .evaluation import EvaluationResult, GraspEvaluator
from .spatial import PalmPose

#: the seed search's budget per call (config section ``seed_grasp``)
SEED_DEFAULTS = {
    "method": "approach",
    "max_poses": 2000,
    "samples_per_pose": 96,
    "combinations_per_pose": 8,
    "census_poses": 2000,
    "contact_sets": 4,
    "assignments": 4,
    # the hand-free search (pinograsp.hand_free.best_contact_sets): 400 samples, the 16 best
    # climbed 600 evaluations each, the contact_sets best of those polished 1,000 each from a
    # step of 0.01 (session 13: 200 samples, no brief climbs, 1,500 each from 0.1)
    "hand_free_evaluations": 1000,
    "hand_free_samples": 400,
    "hand_free_climbs": 16,
    "hand_free_climb_evaluations": 600,
    "hand_free_sigma": 0.01,
    # [deg] the last climbs keep each contact on its smooth patch (pinograsp.surface_patches)
    "hand_free_patches": None,
    # the brief climbs' best this many are polished, the contact_sets best of them fitted
    # (None: contact_sets, each polished set fitted)
    "hand_free_polished": None,
    "fit_evaluations": 500,
    # the palm fits (pinograsp.contacts_first): the best-screened assignments fitted briefly
    # first, the least brief-fit cost fitted again (None: the screen alone chooses), and the
    # fingertips kept off other fingers in the link cost (pinograsp.palm_fit)
    "fit_prefits": None,
    "fit_prefit_evaluations": 300,
    "fit_tips": False,
    # contacts_first: each contact set's mirror image through a principal plane of the object
    # (pinograsp.mirrors), where its epsilon stays, competes with it for the fits
    "fit_mirrors": False,
    # fit_mirrors: where no image keeps the set's epsilon, its best image climbed hand-free for
    # this many evaluations competes if it regains it (0: no climb)
    "fit_mirror_climb": 0,
    # [m] the largest total violation of a contacts-first start the search is left to repair
    # (None: any, the approach seed its fallback; session 13 had 2 mm, docs/best_known.md)
    "repairable_violation": None,
    # contacts_first: further candidates (other sets or assignments) an infeasible start's search
    # falls back on, one after the other, before the approach seed
    "alternatives": 2,
    # [m] contacts_first: the start is the candidate of the largest hand-free epsilon among the
    # feasible ones and those infeasible by at most this (None: the best-scored candidate)
    "near_feasible": None,
    # contacts_first with near_feasible: a candidate that passes every geometric check
    # (violation 0) and fails only the squeeze or force closure counts as near too
    "near_valid": False,
    # contacts_first: the start the other rule chooses (near_feasible 0 with near_valid when the
    # start is the best-scored candidate, else the best-scored) is a rival start, raced by the
    # search (pinograsp.methods.cmaes) when it differs
    "rival": False,
    # contacts_first: the best-scored candidates of this many other contact sets (the sharpest
    # first) are rival starts, raced by the search with the start (docs/best_known.md,
    # "Session 24"; 0: none)
    "rival_sets": 0,
    # contacts_first: independent hand-free searches, each with its contact_sets fitted; the
    # start rule chooses among all their candidates (docs/best_known.md, "Session 27")
    "draws": 1,
}

#: near_feasible: sets whose epsilons differ by less than this (relative) count as one set
SAME_EPSILON = 1e-6

#: the hand-free search's settings beyond ``hand_free_evaluations`` (``SEED_DEFAULTS`` and the
#: configuration name them ``hand_free_<name>``; :func:`pinograsp.hand_free.best_contact_sets`
#: takes them as ``<name>``)
HAND_FREE_SETTINGS = ("samples", "climbs", "climb_evaluations", "sigma", "patches", "polished")

#: the palm fits' settings beyond ``fit_evaluations`` (``SEED_DEFAULTS`` and the configuration
#: name them ``fit_<name>``; :func:`pinograsp.contacts_first.contacts_first_candidates` takes
#: them as ``fit={<name>: ...}``)
FIT_SETTINGS = ("prefits", "prefit_evaluations", "tips", "mirrors", "mirror_climb")


class NoFeasibleGraspError(PinograspError):
    """No feasible force-closure grasp was found within the budget.

    Attributes:
        evaluations: the exact evaluations the search spent before giving up.
    """

    def __init__(self, message: str, evaluations: int = 0):
        super().__init__(message)
        self.evaluations = evaluations


@dataclass(frozen=True)
class SeedResult:
    """The seed grasp, its candidate vector and the evaluations it took (``census``: the start,
    which may be infeasible, and the approach seed grasp to fall back on)."""

    x: np.ndarray
    result: EvaluationResult
    evaluations: int
    poses_tried: int
    fallback: np.ndarray | None = None  # census: the feasible approach seed, if x finds nothing
    #: (k, n) contacts_first: further starts to try, in order, before the fallback
    alternatives: np.ndarray | None = None
    #: (n,) contacts_first with ``rival``: a second start the search races against the first;
    #: (k, n) with ``rival_sets``: k further starts raced against it
    rival: np.ndarray | None = None
    #: (m, n) contacts_first: one candidate of every contact set and finger assignment other
    #: than the start's, best-scored first: where a run searches the further distinct grasps
    #: ``output.grasps`` asks for and its search did not find (``output.grasp_search``)
    pool: np.ndarray | None = None

    def seeds(self) -> np.ndarray:
        """(s, n) the search's seeds: the start, the alternatives, the fallback."""
        rows = [self.x[None]]
        if self.alternatives is not None:
            rows.append(self.alternatives)
        if self.fallback is not None:
            rows.append(self.fallback[None])
        return np.vstack(rows)


def surface_samples(evaluator: GraspEvaluator, rng: np.random.Generator, n: int):
    """n points uniform by area on the surface, with their chart coordinates (n, dim)."""
    obj = evaluator.object
    area = obj.mesh.area_faces
    faces = rng.choice(len(area), size=n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    tri = obj.vertices[obj.faces[faces]]
    points = tri[:, 0] + u[:, None] * (tri[:, 1] - tri[:, 0]) + v[:, None] * (tri[:, 2] - tri[:, 0])
    chart = evaluator.chart
    keep = chart.holds(faces)
    points, faces = points[keep], faces[keep]
    coords = chart.inverse(points, faces)
    return coords


def polish_towards_feasible(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    x: np.ndarray,
    quality: float,
    rounds: int,
    population: int,
) -> tuple[np.ndarray, float, int, bool]:
    """A (1 + lambda) local search with shrinking Gaussian steps; stops at the first feasible.

    Args:
        evaluator: scores the candidates (infeasible ones by their graded violation).
        rng: the random generator of the steps.
        x: (n,) the start, ``quality`` its score.
        rounds: at most this many rounds of ``population`` candidates (each counted).

    Returns:
        (the best candidate, its score, the evaluations spent, whether it is feasible).
    """
    span = evaluator.upper - evaluator.lower
    sigma = 0.03 * span
    sigma[-6:-3] = 0.005  # palm position [m]
    sigma[-3:] = 0.05  # palm rotation [rad]
    used = 0
    for _ in range(rounds):
        X = np.clip(
            x + rng.normal(size=(population, len(x))) * sigma, evaluator.lower, evaluator.upper
        )
        batch = evaluator.evaluate_batch(X)
        used += population
        k = int(np.argmax(batch.quality))
        if batch.feasible[k]:
            return X[k], float(batch.quality[k]), used, True
        if batch.quality[k] > quality:
            x, quality = X[k], float(batch.quality[k])
        else:
            sigma *= 0.7
    return x, quality, used, False


def find_seed_grasp(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    max_poses: int = SEED_DEFAULTS["max_poses"],
    method: str = SEED_DEFAULTS["method"],
    samples_per_pose: int = SEED_DEFAULTS["samples_per_pose"],
    combinations_per_pose: int = SEED_DEFAULTS["combinations_per_pose"],
    offset: float = 0.5,
    keep_per_finger: int | None = None,
    polish_every: int = 20,
    polish_rounds: int = 12,
    polish_population: int = 16,
    census_poses: int = SEED_DEFAULTS["census_poses"],
    max_palm_offset: float | None = None,
    contact_sets: int = SEED_DEFAULTS["contact_sets"],
    assignments: int = SEED_DEFAULTS["assignments"],
    hand_free_evaluations: int = SEED_DEFAULTS["hand_free_evaluations"],
    fit_evaluations: int = SEED_DEFAULTS["fit_evaluations"],
    repairable_violation: float | None = SEED_DEFAULTS["repairable_violation"],
    alternatives: int = SEED_DEFAULTS["alternatives"],
    hand_free: dict | None = None,
    fit: dict | None = None,
    near_feasible: float | None = SEED_DEFAULTS["near_feasible"],
    near_valid: bool = SEED_DEFAULTS["near_valid"],
    rival: bool = SEED_DEFAULTS["rival"],
    rival_sets: int = SEED_DEFAULTS["rival_sets"],
    draws: int = SEED_DEFAULTS["draws"],
) -> SeedResult:
    """The seed grasp by ``method``: ``approach`` (:func:`approach_seed_grasp`), ``census``
    (:func:`census_seed_grasp`), ``contacts_first`` (:func:`contacts_first_seed_grasp`) or
    ``random`` (palm poses and contacts at random until a feasible
    force-closure grasp appears).

    Args:
        evaluator: the grasp evaluator (hand, object, chart, checks).
        rng: the random generator (the same seed gives the same seed grasp).
        max_poses: palm poses (approaches) to try before giving up.
        method: ``approach`` or ``random``; the arguments below are ``random``'s.
        samples_per_pose: surface points drawn per pose.
        combinations_per_pose: contact combinations scored per pose.
        offset: random palm offset as a fraction of the object's max radius.
        polish_every: every this many poses, the best candidate seen since the last polish is
            improved by a local search on its graded score (infeasible scores fall with the
            violation, so the search walks towards feasibility).
        polish_rounds, polish_population: the local search's rounds and candidates a round.
        keep_per_finger: if given, the reachable samples kept per finger (nearest its mid-range
            fingertip); by default every reachable sample is a candidate.
        census_poses, max_palm_offset: ``census``'s palm poses and the palm offset bound
            (``census``, ``contacts_first``).
        contact_sets, assignments, hand_free_evaluations, fit_evaluations:
            ``contacts_first``'s hand-free contact sets, finger assignments fitted per set, and
            the cost evaluations of a set's hand-free climb and of each of a fit's two climbs.
        repairable_violation: [m] ``contacts_first``: the largest total violation of an
            infeasible start (None: any).
        alternatives: ``contacts_first``: the further candidates an infeasible start's search
            falls back on before the approach seed.
        hand_free: ``contacts_first``: more arguments of the hand-free search
            (:func:`pinograsp.hand_free.best_contact_sets`: ``samples``, ``climbs``,
            ``climb_evaluations``, ``sigma``, ``patches``).
        fit: ``contacts_first``: more settings of the palm fits (``prefits``,
            ``prefit_evaluations``, ``tips``, ``mirrors``, ``mirror_climb``;
            :data:`FIT_SETTINGS`).
        near_feasible: [m] ``contacts_first``: choose the start by its set's hand-free epsilon
            among the candidates feasible or infeasible by at most this
            (:func:`contacts_first_seed_grasp`).
        near_valid: ``contacts_first`` with ``near_feasible``: a candidate that passes every
            geometric check and fails only the squeeze or force closure counts as near.
        rival: ``contacts_first``: also return the start the other rule would choose, when it
            differs (:func:`contacts_first_seed_grasp`).
        rival_sets: ``contacts_first``: also return the best-scored candidates of this many
            other contact sets (:func:`contacts_first_seed_grasp`).
        draws: ``contacts_first``: independent hand-free searches, each with its
            ``contact_sets`` fitted (:func:`contacts_first_seed_grasp`).

    Raises:
        NoFeasibleGraspError: nothing feasible within ``max_poses``.
    """
    if method == "approach":
        return approach_seed_grasp(evaluator, rng, max_poses)
    if method == "census":
        return census_seed_grasp(evaluator, rng, max_poses, census_poses, max_palm_offset)
    if method == "contacts_first":
        return contacts_first_seed_grasp(
            evaluator, rng, max_poses, contact_sets, assignments, max_palm_offset,
            hand_free_evaluations, fit_evaluations, repairable_violation, alternatives,
            hand_free, fit, near_feasible, near_valid=near_valid, rival=rival,
            rival_sets=rival_sets, draws=draws,
        )
    if method != "random":
        from .errors import UnknownNameError

        raise UnknownNameError(
            "seed grasp method", method, ["approach", "census", "contacts_first", "random"]
        )
    hand, obj = evaluator.hand, evaluator.object
    r = hand.fingertip_radius
    tips_mid, _ = hand.tip_jacobians(hand.neutral()[None])
    centre_P = tips_mid[0].mean(axis=0)
    evaluations = 0
    best: tuple[float, np.ndarray] | None = None
    recent: tuple[float, np.ndarray] | None = None
    for pose in range(1, max_poses + 1):
        R = Rotation.random(random_state=rng).as_matrix()
        t = -R @ centre_P + rng.uniform(-offset, offset, 3) * obj.max_radius
        # palm inside the object: hopeless
        if evaluator.object.signed_distance(t[None])[0] < 0:
            continue
        coords = surface_samples(evaluator, rng, samples_per_pose)
        s = evaluator.chart.map(coords)
        targets_P = (s.points + r * s.normals - t) @ R
        # Each finger keeps its reachable samples (optionally only the ones nearest to where its
        # tip is at mid-range joints, like closing the hand on the object).
        reachable = []
        F = len(hand.fingers)
        every = hand.ik(np.broadcast_to(targets_P[:, None], (len(targets_P), F, 3)))[1]
        for i in range(F):
            ok = np.flatnonzero(every[:, i])
            if keep_per_finger is not None:
                dist = np.linalg.norm(targets_P[ok] - tips_mid[0][i], axis=1)
                ok = ok[np.argsort(dist)[:keep_per_finger]]
            reachable.append(ok)
        if any(len(rf) == 0 for rf in reachable):
            continue
        picks = np.stack([rng.choice(rf, size=combinations_per_pose) for rf in reachable], axis=1)
        palm = PalmPose(t, R)
        pose_part = np.concatenate([palm.position, palm.rotvec])  # evaluator.encode's layout
        X = np.hstack([coords[picks].reshape(len(picks), -1), np.tile(pose_part, (len(picks), 1))])
        batch = evaluator.evaluate_batch(X, stop_early=True)
        evaluations += len(X)
        k = int(np.argmax(batch.quality))
        if batch.feasible[k]:
            return SeedResult(X[k], evaluator.evaluate(X[k]), evaluations, pose)
        full = evaluator.evaluate_batch(X[k : k + 1])  # the whole violation, for comparisons
        evaluations += 1
        if recent is None or full.quality[0] > recent[0]:
            recent = (float(full.quality[0]), X[k])
        # a force-closure grasp that only lacks part of its squeeze (it scores above floor - 1,
        # see evaluation) is close: polish it now rather than at the next polish_every
        almost = full.quality[0] > evaluator.floor - 1.0
        if (almost or pose % polish_every == 0) and recent is not None:
            x, quality, used, feasible = polish_towards_feasible(
                evaluator,
                rng,
                recent[1],
                recent[0],
                2 * polish_rounds if almost else polish_rounds,
                polish_population,
            )
            evaluations += used
            if feasible:
                return SeedResult(x, evaluator.evaluate(x), evaluations, pose)
            if best is None or quality > best[0]:
                best = (quality, x)
            recent = None
    raise _no_seed(evaluator, best, f"{max_poses} palm poses", evaluations)


def census_seed_grasp(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    max_poses: int = SEED_DEFAULTS["max_poses"],
    census_poses: int = SEED_DEFAULTS["census_poses"],
    max_palm_offset: float | None = None,
) -> SeedResult:
    """The census start (:mod:`pinograsp.census`), with the approach seed grasp as its fallback.

    The approach seed comes first (``max_poses`` approaches; it raises as
    :func:`approach_seed_grasp` does); the census's ``census_poses`` poses then give the start.
    When no census pose has force-closure contacts, the approach seed is the start (no fallback).
    Evaluations: the approach seed's plus one (the start's).
    """
    from .census import census_start

    approach = approach_seed_grasp(evaluator, rng, max_poses)
    start = census_start(evaluator, rng, census_poses, max_palm_offset=max_palm_offset)
    if start is None or start.epsilon <= 0:
        return approach
    return SeedResult(
        start.x,
        evaluator.evaluate(start.x),
        approach.evaluations + 1,
        approach.poses_tried + start.poses,
        fallback=approach.x,
    )


def contacts_first_seed_grasp(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    max_poses: int = SEED_DEFAULTS["max_poses"],
    contact_sets: int = SEED_DEFAULTS["contact_sets"],
    assignments: int = SEED_DEFAULTS["assignments"],
    max_palm_offset: float | None = None,
    hand_free_evaluations: int = SEED_DEFAULTS["hand_free_evaluations"],
    fit_evaluations: int = SEED_DEFAULTS["fit_evaluations"],
    repairable_violation: float | None = SEED_DEFAULTS["repairable_violation"],
    alternatives: int = SEED_DEFAULTS["alternatives"],
    hand_free: dict | None = None,
    fit: dict | None = None,
    near_feasible: float | None = SEED_DEFAULTS["near_feasible"],
    near_valid: bool = SEED_DEFAULTS["near_valid"],
    rival: bool = SEED_DEFAULTS["rival"],
    rival_sets: int = SEED_DEFAULTS["rival_sets"],
    draws: int = SEED_DEFAULTS["draws"],
) -> SeedResult:
    """The contacts-first start (:mod:`pinograsp.contacts_first`), the approach seed grasp its
    fallback.

    The approach seed comes first (``max_poses`` approaches; it raises as
    :func:`approach_seed_grasp` does); then the candidates (``contact_sets`` x 2 pulls x
    ``assignments``) are scored by the full evaluator in one batch. The best of them is the
    start when it is feasible and scores above the approach seed, or when it is infeasible (by
    at most ``repairable_violation`` in all, if given): the search walks it to feasibility, the
    approach seed its fallback as the census's start has. An infeasible start also carries up to
    ``alternatives`` further candidates, the best-scored of other contact sets or finger
    assignments: while nothing is feasible, the search starts again from each in turn and then
    from the approach seed, ``optimizer.fallback_after`` evaluations each
    (:class:`~pinograsp.methods.cmaes.CmaesSearch`). Otherwise the approach seed is the start.
    On the box most runs' best candidates are infeasible by more than the 2 mm session 13
    allowed, and the search repairs them (``docs/best_known.md``, "Session 14"). Evaluations:
    the approach seed's, the candidates' and one for the start's explanation.

    With ``near_feasible`` [m], "the best" is chosen by the contact set instead: among the
    candidates that are feasible or violate the geometric checks by at most ``near_feasible``
    in all (a squeeze or force-closure failure alone does not count as near), those of the set
    with the largest hand-free epsilon, and of them the best-scored. A feasible candidate of a
    weaker set no longer wins over a 0.02 mm shortfall of a stronger one: on the box the
    strongest sets put the contacts on the corners of the 50 x 100 mm faces, where the best
    grasps known are, and their candidates miss by 0.01-0.3 mm in 4 of 14 seeds
    (``docs/best_known.md``, "Session 17"). With ``near_valid`` a candidate that passes every
    geometric check (violation 0) and fails only the squeeze or force closure counts as near
    too (``near_feasible`` 0: those and the feasible ones): on the duck a set sharper than every
    feasible candidate's, whose fingertips all fit, is repaired by the search (seed 104: its
    start fails the squeeze alone, and the run ends at Q 0.2579 against 0.2296 from the
    feasible start; ``docs/best_known.md``, "Session 21").

    With ``rival``, the candidate the other rule chooses (the strongest set's with
    ``near_feasible`` 0 and ``near_valid`` when the start is the best-scored one; the
    best-scored when ``near_feasible`` chose the start) is the result's ``rival`` when it
    differs from the start: the two rules win and lose on different duck seeds, and the better
    start after part of the budget is the better at the end (``docs/best_known.md``,
    "Session 22"), so the search races them (:mod:`pinograsp.methods.cmaes`).

    With ``rival_sets`` k, the rivals (k', n) are the best-scored candidates of the k sharpest
    contact sets (by hand-free epsilon) other than the start's, sharpest first (k' <= k: fewer
    where the run fitted fewer sets; None when there is no other set): a run's outcome is set
    by the contact set its search starts from, and the run's start is not of the best one in
    half of the duck's seeds and 3 of the box's 20 (``docs/best_known.md``, "Session 24").

    With ``draws`` d > 1 the hand-free search and the fits of its ``contact_sets`` are done d
    times, one after the other on ``rng``, and the candidates of all d draws compete as those
    of one (each set is its hand-free epsilon, so the start rule above chooses its sharpest
    near set among all the draws' sets): the seed stage costs d times as long. About one duck
    draw in five holds a contact set whose search comes within 5 % of the best grasp known, but
    four draws a run did not find one on duck seeds 110-119 (0 of 10 within 5 %, as with one
    draw; median +0.004, 9 of 10 better, p 0.03; the runs 2.2 times as long:
    ``docs/best_known.md``, "Session 27"), so one draw is the default.
    """
    from .contacts_first import contacts_first_candidates

    if draws < 1:
        raise PinograspError(f"seed_grasp.draws must be at least 1, got {draws}")
    approach = approach_seed_grasp(evaluator, rng, max_poses)
    candidates = []
    for _ in range(draws):
        candidates += contacts_first_candidates(
            evaluator, rng, contact_sets, assignments, max_palm_offset,
            fit_evaluations=fit_evaluations, hand_free_evaluations=hand_free_evaluations,
            hand_free=hand_free, fit=fit,
        )
    if not candidates:
        return approach
    X = np.stack([c.x for c in candidates])
    batch = evaluator.evaluate_batch(X)
    best_scored = int(np.argmax(batch.quality))
    k = best_scored
    if near_feasible is not None:
        k = _strongest_set_start(candidates, batch, near_feasible, near_valid, best_scored)
    other = None
    if rival:
        other = best_scored if near_feasible is not None else _strongest_set_start(
            candidates, batch, 0.0, True, best_scored
        )
    rival_x = X[other] if other is not None and other != k else None
    if rival_sets:
        rival_x = _other_sets(candidates, batch.quality, k, rival_sets)
    result = evaluator.evaluate(X[k])
    evaluations = approach.evaluations + len(X) + 1
    if (result.feasible and result.quality > approach.result.quality) or (
        not result.feasible
        and (repairable_violation is None or result.violation <= repairable_violation)
    ):
        pool = _alternatives(candidates, batch.quality, k, len(candidates))
        if result.feasible:
            return SeedResult(X[k], result, evaluations, approach.poses_tried, rival=rival_x,
                              pool=pool)
        return SeedResult(
            X[k], result, evaluations, approach.poses_tried, fallback=approach.x,
            alternatives=_alternatives(candidates, batch.quality, k, alternatives),
            rival=rival_x, pool=pool,
        )
    return SeedResult(approach.x, approach.result, evaluations, approach.poses_tried,
                      pool=_alternatives(candidates, batch.quality, None, len(candidates)))


def best_of_each_set(candidates, quality: np.ndarray) -> list[int]:
    """The index of the best-scored candidate (``quality`` (N,)) of each contact set, the
    sharpest set first; a set is its hand-free epsilon, as for :func:`_alternatives` (a mirror
    image, whose epsilon differs in its last digits, is a set of its own)."""
    return [
        max((i for i, c in enumerate(candidates) if c.epsilon == eps), key=lambda i: quality[i])
        for eps in sorted({c.epsilon for c in candidates}, reverse=True)
    ]


def _other_sets(candidates, quality: np.ndarray, k: int, count: int) -> np.ndarray | None:
    """(m, n) the best-scored candidate of each of the ``count`` sharpest contact sets other
    than candidate ``k``'s, sharpest first (None: no other set)."""
    rows = [i for i in best_of_each_set(candidates, quality)
            if candidates[i].epsilon != candidates[k].epsilon][:count]
    return np.stack([candidates[i].x for i in rows]) if rows else None


def _strongest_set_start(
    candidates, batch, near_feasible: float, near_valid: bool, otherwise: int
) -> int:
    """The index of the best-scored candidate of the largest hand-free epsilon among the near
    ones (feasible, or infeasible by at most ``near_feasible`` [m] in all; with ``near_valid``
    also those passing every geometric check), ``otherwise`` if none is near."""
    near = batch.feasible | ((batch.violation > 0) & (batch.violation <= near_feasible))
    if near_valid:  # every geometric check passed; the squeeze or force closure failed
        near |= batch.violation == 0
    if not near.any():
        return otherwise
    eps = np.array([c.epsilon for c in candidates])
    # the largest set's candidates, and its mirror image's (fit_mirrors: its epsilon differs by
    # about 1e-7 relative, the friction pyramids turned with the normals)
    eligible = np.flatnonzero(near & (eps >= eps[near].max() * (1 - SAME_EPSILON)))
    return int(eligible[np.argmax(batch.quality[eligible])])


def _alternatives(
    candidates, quality: np.ndarray, start: int | None, count: int
) -> np.ndarray | None:
    """(<= count, n) the best-scored candidates of contact sets or finger assignments other than
    the start's (None: no start among them) and each other's (a set's pulled twin is the same
    one), best first; None if there are none."""
    taken = set() if start is None else {(candidates[start].epsilon, candidates[start].assignment)}
    rows = []
    for i in np.argsort(-quality, kind="stable"):
        if len(rows) == count:
            break
        key = (candidates[i].epsilon, candidates[i].assignment)
        if key not in taken:
            taken.add(key)
            rows.append(candidates[i].x)
    return np.stack(rows) if rows else None


def _no_seed(evaluator: GraspEvaluator, best, tried: str, evaluations: int) -> NoFeasibleGraspError:
    """The error of a seed search that found nothing, with what the best candidate violated."""
    detail = ""
    if best is not None:
        kinds = sorted({v.kind for v in evaluator.evaluate(best[1]).violations})
        detail = f"; the best candidate still violated: {', '.join(kinds)}"
    return NoFeasibleGraspError(
        f"no feasible grasp of {evaluator.object.name} with {evaluator.hand.name} after {tried} "
        f"({evaluations} evaluations): the object may be too large or too small for the hand"
        f"{detail}",
        evaluations=evaluations,
    )


# ---------------------------------------------------------------------- approach and close
@dataclass(frozen=True)
class ClosingMotion:
    """How a hand closes: per joint an opening and a closing value, and the approach axis.

    Attributes:
        q_open, q_closed: (nq,) the path's ends (joints that move the fingertip sideways hold
            their mid-range value at both ends).
        centre_P: (3,) [m] the grasp centre (mean fingertip at mid-range), palm frame.
        axis_P: (3,) unit approach axis, palm origin -> grasp centre.
    """

    q_open: np.ndarray
    q_closed: np.ndarray
    centre_P: np.ndarray
    axis_P: np.ndarray


def closing_motion(hand, margin: float = 0.05, curl: float = 0.5) -> ClosingMotion:
    """Read the closing direction of every joint off the hand's Jacobians at mid-range.

    A joint closes its finger when it curls it: its fingertip velocity points back towards the
    palm origin (cosine with the tip's inward direction above ``curl``, as flexion joints do); a
    joint that mostly moves the tip sideways (an abduction) holds its mid-range value. ``margin``
    (fraction of the range) keeps the path's ends off the limits. The approach axis runs from the
    palm origin through the grasp centre (the mean fingertip at mid-range).
    """
    q_mid = hand.neutral()
    tips, J = hand.tip_jacobians(q_mid[None])
    centre = tips[0].mean(axis=0)
    norm = float(np.linalg.norm(centre))
    if norm < 1e-9:
        raise PinograspError(f"{hand.name}: the grasp centre is at the palm origin")
    q_open, q_closed = q_mid.copy(), q_mid.copy()
    span = hand.upper - hand.lower
    for i, finger in enumerate(hand.fingers):
        inward = -tips[0, i] / max(float(np.linalg.norm(tips[0, i])), 1e-12)
        for j in finger.q_indices:
            column = J[0, i, :, j]
            cos = float(column @ inward) / max(float(np.linalg.norm(column)), 1e-12)
            if abs(cos) < curl:
                continue
            lo, hi = hand.lower[j] + margin * span[j], hand.upper[j] - margin * span[j]
            q_open[j], q_closed[j] = (lo, hi) if cos > 0 else (hi, lo)
    return ClosingMotion(q_open, q_closed, centre, centre / norm)


def _rotation_onto(a: np.ndarray, b: np.ndarray, roll: float) -> np.ndarray:
    """A rotation R with R a = b (unit vectors), then rolled by ``roll`` [rad] about b."""
    v, c = np.cross(a, b), float(a @ b)
    if np.linalg.norm(v) < 1e-9:
        base = np.eye(3) if c > 0 else Rotation.from_rotvec(np.pi * _orthogonal(a)).as_matrix()
    else:
        base = Rotation.from_rotvec(v / np.linalg.norm(v) * np.arctan2(np.linalg.norm(v), c))
        base = base.as_matrix()
    return Rotation.from_rotvec(roll * b).as_matrix() @ base


def _orthogonal(a: np.ndarray) -> np.ndarray:
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    v = np.cross(a, helper)
    return v / np.linalg.norm(v)


def approach_and_close(
    evaluator: GraspEvaluator,
    motion: ClosingMotion,
    point: np.ndarray,
    normal: np.ndarray,
    roll: float,
    steps: int = 24,
    standoff_step: float = 0.006,
    clearance: float = 0.002,
    blocked_by_links: bool = True,
):
    """One approach: the candidate vector whose fingertips touch the object, or None.

    The palm's approach axis is turned onto -``normal`` at ``point`` and rolled by ``roll``. The
    palm then comes in along the normal in ``standoff_step`` [m] steps, from where the grasp
    centre is a hand's reach away from ``point`` to where it is an object's radius inside; at the
    first stand-off where the palm clears the object by ``clearance`` at the open hand and every
    finger, closing along its path, touches with its fingertip sphere, the touches are the
    contacts (the farthest such stand-off: the fingers reach out, their links stay clear).
    With ``blocked_by_links``, a closing in which fingers cross each other or a link cuts into
    the object (the evaluator's geometric checks of the touching configuration) is no grasp
    either. None when no stand-off works.
    """
    from .evaluation import shape_distances

    hand, obj = evaluator.hand, evaluator.object
    r = hand.fingertip_radius
    R = _rotation_onto(motion.axis_P, -normal, roll)
    palm_shapes = [k for k, s in enumerate(hand.collision_shapes) if s.joint_id == 0]
    s = np.linspace(0.0, 1.0, steps)
    Q = motion.q_open + s[:, None] * (motion.q_closed - motion.q_open)
    tips_P, _ = hand.tip_jacobians(Q)  # (S, F, 3), the same for every stand-off
    F = len(hand.fingers)
    reach = float(np.linalg.norm(motion.centre_P))
    for h in np.arange(reach, -obj.max_radius, -standoff_step):
        t = point + h * normal - R @ motion.centre_P  # grasp centre h along the normal
        palm = PalmPose(t, R)
        tips = palm.to_object(tips_P.reshape(-1, 3)).reshape(steps, F, 3)
        # exact distances only where the convex hull's planes cannot certify a gap: elsewhere
        # the bound is enough (the tip is at least that far out, so it does not touch)
        points = tips.reshape(-1, 3)
        distance = obj.distance_lower_bound(points)
        near = distance <= r
        distance[near] = obj.signed_distance(points[near])
        gap = distance.reshape(steps, F) - r
        touched = gap <= 0
        if not touched.any(axis=0).all():
            continue  # some finger does not reach yet: come closer
        first = touched.argmax(axis=0)
        if (first == 0).any():
            return None  # a finger touches while still open: closer only gets worse
        if palm_shapes and shape_distances(hand, obj, motion.q_open, palm, palm_shapes).min() < (
            clearance
        ):
            return None
        rows = np.arange(F)
        g0 = obj.signed_distance(tips[first - 1, rows]) - r  # exact (it may be a bound above)
        g1 = gap[first, rows]
        a = (g0 / (g0 - g1))[:, None]  # linear interpolation of each touch
        contact_tips = tips[first - 1, rows] + a * (tips[first, rows] - tips[first - 1, rows])
        surface, _ = obj.closest_points(contact_tips)
        chart = evaluator.chart
        if not np.all(chart.holds(surface.faces)):
            return None
        if blocked_by_links:
            # the closing as GraspIt!'s auto-grasp simulates it: a finger that crosses another or
            # pushes a link into the object has not closed onto its fingertip contact
            q_touch = Q[0].copy()
            for i, f in enumerate(hand.fingers):
                j = f.q_indices
                q_touch[j] = Q[first[i] - 1, j] + a[i, 0] * (Q[first[i], j] - Q[first[i] - 1, j])
            kinds = {v.kind for v in evaluator.check_configuration(q_touch, palm, surface.normals)}
            if kinds & {"finger_collision", "penetration"}:
                return None
        coords = chart.inverse(surface.points, surface.faces)
        return evaluator.encode(coords, palm)
    return None


def approach_seed_grasp(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    max_poses: int = SEED_DEFAULTS["max_poses"],
    polish_every: int = 40,
    polish_rounds: int = 12,
    polish_population: int = 16,
    progress: bool | None = None,
    blocked_by_links: bool = True,
) -> SeedResult:
    """Approach-and-close seed grasps until one is feasible (see the module docstring).

    Every ``polish_every`` approaches (and at once for a force-closure grasp that only lacks its
    squeeze) the best candidate so far is polished by the local search of the random method.
    Approaches cost no evaluation until one touches with every fingertip; polishing a candidate
    that is not force closure rarely succeeds (2 of 11 on the duck), hence the long interval
    (``docs/performance.md``: 10 -> 40 took the DLR duck's median from 213 to 162 evaluations).

    Raises:
        NoFeasibleGraspError: nothing feasible within ``max_poses`` approaches.
    """
    import sys

    hand, obj = evaluator.hand, evaluator.object
    motion = closing_motion(hand)
    show = sys.stderr.isatty() if progress is None else progress
    area = obj.mesh.area_faces
    evaluations = 0
    best: tuple[float, np.ndarray] | None = None
    recent: tuple[float, np.ndarray] | None = None
    try:
        for pose in range(1, max_poses + 1):
            face = int(rng.choice(len(area), p=area / area.sum()))
            u, v = rng.random(2)
            if u + v > 1:
                u, v = 1 - u, 1 - v
            tri = obj.vertices[obj.faces[face]]
            point = tri[0] + u * (tri[1] - tri[0]) + v * (tri[2] - tri[0])
            x = approach_and_close(
                evaluator,
                motion,
                point,
                obj.face_normals[face],
                roll=float(rng.uniform(-np.pi, np.pi)),
                blocked_by_links=blocked_by_links,
            )
            if show and pose % 10 == 0:
                sys.stderr.write(f"\rseed grasp: {pose} approaches, {evaluations} evaluations")
                sys.stderr.flush()
            if x is None:
                continue
            x = np.clip(x, evaluator.lower, evaluator.upper)
            batch = evaluator.evaluate_batch(x[None])
            evaluations += 1
            if batch.feasible[0]:
                return SeedResult(x, evaluator.evaluate(x), evaluations, pose)
            quality = float(batch.quality[0])
            if recent is None or quality > recent[0]:
                recent = (quality, x)
            almost = quality > evaluator.floor - 1.0
            if (almost or pose % polish_every == 0) and recent is not None:
                xp, qp, used, feasible = polish_towards_feasible(
                    evaluator, rng, recent[1], recent[0], polish_rounds, polish_population
                )
                evaluations += used
                if feasible:
                    return SeedResult(xp, evaluator.evaluate(xp), evaluations, pose)
                if best is None or qp > best[0]:
                    best = (qp, xp)
                recent = None
    finally:
        if show:
            sys.stderr.write("\n")
    raise _no_seed(evaluator, best, f"{max_poses} palm poses, each approached and closed", evaluations)

"""The seed grasp: the paper's "initial force-closure grasp by trial and error".

Palm poses are drawn around the object: a uniformly random orientation, and a position that puts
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
SEED_DEFAULTS = {"max_poses": 2000, "samples_per_pose": 96, "combinations_per_pose": 8}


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
    """The seed grasp, its candidate vector and the evaluations it took."""

    x: np.ndarray
    result: EvaluationResult
    evaluations: int
    poses_tried: int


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
    if getattr(chart, "removed_face", None) is not None:
        keep = faces != chart.removed_face
        points, faces = points[keep], faces[keep]
    coords = chart.inverse(points, faces)
    return coords


def _polish(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    x: np.ndarray,
    quality: float,
    rounds: int,
    population: int,
) -> tuple[np.ndarray, float, int, bool]:
    """A (1 + lambda) local search with shrinking Gaussian steps; stops at the first feasible."""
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
    samples_per_pose: int = SEED_DEFAULTS["samples_per_pose"],
    combinations_per_pose: int = SEED_DEFAULTS["combinations_per_pose"],
    offset: float = 0.5,
    keep_per_finger: int | None = None,
    polish_every: int = 20,
    polish_rounds: int = 12,
    polish_population: int = 16,
) -> SeedResult:
    """Search palm poses and contacts at random until a feasible force-closure grasp appears.

    Args:
        evaluator: the grasp evaluator (hand, object, chart, checks).
        rng: the random generator (the same seed gives the same seed grasp).
        max_poses: palm poses to try before giving up.
        samples_per_pose: surface points drawn per pose.
        combinations_per_pose: contact combinations scored per pose.
        offset: random palm offset as a fraction of the object's max radius.
        polish_every: every this many poses, the best candidate seen since the last polish is
            improved by a local search on its graded score (infeasible scores fall with the
            violation, so the search walks towards feasibility).
        polish_rounds, polish_population: the local search's rounds and candidates a round.
        keep_per_finger: if given, the reachable samples kept per finger (nearest its mid-range
            fingertip); by default every reachable sample is a candidate.

    Raises:
        NoFeasibleGraspError: nothing feasible within ``max_poses``.
    """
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
        for i in range(len(hand.fingers)):
            ok = np.flatnonzero(hand.finger_ik(i, targets_P).reachable)
            if keep_per_finger is not None:
                dist = np.linalg.norm(targets_P[ok] - tips_mid[0][i], axis=1)
                ok = ok[np.argsort(dist)[:keep_per_finger]]
            reachable.append(ok)
        if any(len(rf) == 0 for rf in reachable):
            continue
        picks = np.stack([rng.choice(rf, size=combinations_per_pose) for rf in reachable], axis=1)
        palm = PalmPose(t, R)
        X = np.array([evaluator.encode(coords[row], palm) for row in picks])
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
            x, quality, used, feasible = _polish(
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
    detail = ""
    if best is not None:
        kinds = sorted({v.kind for v in evaluator.evaluate(best[1]).violations})
        detail = f"; the best candidate still violated: {', '.join(kinds)}"
    raise NoFeasibleGraspError(
        f"no feasible grasp of {obj.name} with {hand.name} after {max_poses} palm poses "
        f"({evaluations} evaluations): the object may be too large or too small for the hand"
        f"{detail}",
        evaluations=evaluations,
    )

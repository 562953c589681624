"""The census start: the best hand-free grasp among many palm poses drawn at random.

The approach seed (:mod:`pinograsp.seed`) closes the fingers onto the object, so its grasps hold
the object in front of the palm, the thumb against the fingers; on the paper's parallelepiped no
such start leads the search to the best grasps known, whose fingers straddle the box (thumb, index
and middle against ring and little, ``docs/best_known.md``). The census looks wider:

1. ``poses`` palm poses are drawn as the ``random`` seed method draws them: a uniformly random
   orientation, and a position that puts the hand's grasp centre (the mean fingertip centre at
   mid-range joints) at the object's COM plus a uniform offset of up to half the object's radius;
2. each finger's contact is the surface point nearest its fingertip centre at mid-range joints
   (no IK, no collision check: where the hand, held still, would touch);
3. each pose's contacts are scored by their Ferrari-Canny epsilon alone (the run's contact model,
   torques over the contacts' own radius, the largest ||p_i||, as :func:`~pinograsp.quality.
   ferrari_canny` does by default; 0 without force closure), with no hand in the score. With the
   object's torque scale instead, the chosen starts led to worse grasps on the parallelepiped
   (``docs/best_known.md``, "The census start");
4. the start is the pose with the largest epsilon: typically infeasible (fingertips off the
   surface, links in the object), so the search starts by walking it to feasibility.

Poses whose palm origin lies inside the object, whose contacts fall on a chart's removed face, or
whose palm lies farther than ``max_palm_offset`` from where grasp-centred coordinates put it
(:mod:`pinograsp.methods.coordinates`) are not candidates. The census costs no exact evaluation
(one for the chosen start); its epsilons are computed in one batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .evaluation import GraspEvaluator
from .spatial import PalmPose


@dataclass(frozen=True)
class CensusStart:
    """The census's choice.

    Attributes:
        x: (n,) the start's candidate vector (inside the evaluator's box).
        epsilon: the start's hand-free epsilon (0: no pose gave force-closure contacts).
        poses: palm poses drawn; candidates: how many of them were candidates.
    """

    x: np.ndarray
    epsilon: float
    poses: int
    candidates: int


def census_start(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    poses: int,
    offset: float = 0.5,
    max_palm_offset: float | None = None,
) -> CensusStart | None:
    """The census start (module docstring), or None when no pose is a candidate.

    Args:
        evaluator: the run's evaluator (hand, object, chart, contact model, tolerances).
        rng: the random generator of the poses.
        poses: palm poses to draw.
        offset: the grasp centre's random offset, a fraction of the object's max radius.
        max_palm_offset: [m] if given, the largest palm offset (along an axis) from the
            grasp-centred position a candidate may have.
    """
    hand, obj, chart = evaluator.hand, evaluator.object, evaluator.chart
    F, r = evaluator.n_fingers, hand.fingertip_radius
    tips_P = hand.tip_jacobians(hand.neutral()[None])[0][0]  # (F, 3) [m], palm frame
    centre_P = tips_P.mean(axis=0)
    R = Rotation.random(poses, random_state=rng).as_matrix().reshape(poses, 3, 3)
    t = -R @ centre_P + rng.uniform(-offset, offset, (poses, 3)) * obj.max_radius
    tips = t[:, None, :] + np.einsum("nij,fj->nfi", R, tips_P)  # (N, F, 3), object frame
    surface, _ = obj.closest_points(tips.reshape(-1, 3))
    points = surface.points.reshape(poses, F, 3)
    normals = surface.normals.reshape(poses, F, 3)
    faces = surface.faces.reshape(poses, F)
    keep = obj.signed_distance(t) >= 0  # a palm inside the object: hopeless
    keep &= np.all(chart.holds(faces), axis=1)
    if max_palm_offset is not None:
        targets = points + r * normals
        d = t - (targets.mean(axis=1) - R @ centre_P)
        keep &= np.abs(d).max(axis=1) <= max_palm_offset
    index = np.flatnonzero(keep)
    if len(index) == 0:
        return None
    # torques over each pose's own contact radius (the largest ||p_i||, ferrari_canny's default)
    W = evaluator.contact_model.wrenches(
        points[index].reshape(-1, 3), normals[index].reshape(-1, 3), 1.0
    ).reshape(len(index), -1, 6)
    radius = np.linalg.norm(points[index], axis=2).max(axis=1)
    W[:, :, 3:] /= np.maximum(radius, 1e-12)[:, None, None]
    eps, _ = evaluator.force_closure_epsilons(W)
    k = int(index[int(np.argmax(eps))])
    coords = chart.inverse(points[k], faces[k])
    x = np.clip(evaluator.encode(coords, PalmPose(t[k], R[k])), evaluator.lower, evaluator.upper)
    return CensusStart(x, float(eps.max()), poses, len(index))


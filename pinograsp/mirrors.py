"""Mirror images of a hand-free contact set through the object's principal planes.

A contact set's epsilon depends on the contacts alone; the hand decides which sets it can
reach. Where the object is symmetric about a plane through its centre of mass (the paper's
parallelepiped about three, a bottle about many), the set's mirror image has the same contacts
seen from the other side, with (nearly) the same epsilon, but a right hand reaches it
differently: a rotation of the object carries the hand along with it, a reflection does not.
On the parallelepiped's best hand-free sets, which the hand reaches in only one of the two
chiralities, the mirror image is the other (``docs/best_known.md``, "Session 19").

:func:`mirror_images`: the set reflected through each of the three planes through the centre
of mass normal to the principal axes of inertia, each reflected contact moved onto the nearest
surface point (an asymmetric object's reflected contacts miss its surface) and scored again;
the images whose epsilon stays within ``tolerance`` of the set's are returned, the best first.
Two images that a rotation of the object carries onto each other are the same for the hand; on
a box all three reflections are, so callers usually keep one (the first).

:func:`climbed_mirror_image`: on an object without such a plane (the paper's duck: its images
keep 10-80 % of the set's epsilon) the best image is climbed hand-free from where it landed, and
kept when it regains the set's epsilon: a set of the other chirality near the mirrored
contacts.
"""

from __future__ import annotations

import numpy as np

from .evaluation import GraspEvaluator
from .hand_free import ContactSet, climb_contact_sets, contact_set_at, hand_free_epsilons

#: an image is kept when its epsilon is at least (1 - this) of the set's
MIRROR_TOLERANCE = 0.01
#: the climb of :func:`climbed_mirror_image`: its first step (a fraction of the chart's box)
#: and population
CLIMB_SIGMA, CLIMB_POPSIZE = 0.01, 16


def principal_planes(evaluator: GraspEvaluator) -> np.ndarray:
    """(3, 3) unit normals (rows) of the object's principal planes: its principal axes of
    inertia (the object frame's origin is its centre of mass, the area centroid of an open
    mesh: :func:`pinograsp.objects.load_object`)."""
    axes = np.asarray(evaluator.object.mesh.principal_inertia_vectors, float)
    return axes / np.linalg.norm(axes, axis=1, keepdims=True)


def reflected(points: np.ndarray, normals: np.ndarray, plane: np.ndarray):
    """Points and normals (F, 3) reflected through the plane through the origin with unit
    normal ``plane`` (3,)."""
    plane = np.asarray(plane, float)
    return (points - 2.0 * (points @ plane)[:, None] * plane,
            normals - 2.0 * (normals @ plane)[:, None] * plane)


def mirror_images(
    evaluator: GraspEvaluator, contact_set: ContactSet, tolerance: float = MIRROR_TOLERANCE,
) -> list[ContactSet]:
    """The set's mirror images (module docstring) whose epsilon is at least ``(1 - tolerance)``
    of the set's, largest epsilon first (stable: plane order); each image's contacts in the
    set's order (contact i of the image is contact i's reflection)."""
    if contact_set.epsilon <= 0:
        return []
    images = []
    for plane in principal_planes(evaluator):
        points, _ = reflected(contact_set.points, contact_set.normals, plane)
        near, _ = evaluator.object.closest_points(points)
        if not np.all(evaluator.chart.holds(near.faces)):
            continue  # the chart cannot hold the image
        coords = evaluator.chart.inverse(near.points, near.faces)
        epsilon = float(hand_free_epsilons(evaluator, coords.reshape(1, -1))[0])
        if epsilon >= (1.0 - tolerance) * contact_set.epsilon:
            images.append(contact_set_at(evaluator, coords, epsilon))
    return sorted(images, key=lambda s: -s.epsilon)


def climbed_mirror_image(
    evaluator: GraspEvaluator, contact_set: ContactSet, rng: np.random.Generator,
    evaluations: int, patches: float | None = None, tolerance: float = MIRROR_TOLERANCE,
) -> ContactSet | None:
    """The set's image of the largest epsilon (any), climbed hand-free for ``evaluations``
    (:func:`~pinograsp.hand_free.climb_contact_sets`: CMA-ES from a step of
    :data:`CLIMB_SIGMA`, ``patches`` [deg] keeping its contacts on their smooth patches), if it
    reaches ``(1 - tolerance)`` of the set's epsilon; else None."""
    images = mirror_images(evaluator, contact_set, tolerance=1.0)
    if not images or images[0].epsilon <= 0:
        return None
    coords, eps = climb_contact_sets(
        evaluator, images[0].coords.reshape(1, -1), np.array([images[0].epsilon]), rng,
        evaluations, CLIMB_POPSIZE, CLIMB_SIGMA, patches,
    )
    if eps[0] < (1.0 - tolerance) * contact_set.epsilon:
        return None
    return contact_set_at(evaluator, coords[0], eps[0])

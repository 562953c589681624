"""Smooth patches of a mesh, and a search that keeps each contact on its own patch.

A *smooth patch* is a largest set of faces connected across edges whose dihedral angle (between
the two faces' normals) is below a threshold: the paper's parallelepiped has six (its faces; its
edges are 90 degrees), the duck one large patch and a few single faces at its beak and tail at
60 degrees. Epsilon's maxima on a box put contacts on its edges (``docs/best_known.md``,
"Session 15": moving the best-known box grasp's contacts by 0.6 mm drops the median epsilon
from 0.3095 to 0.014, because a step across an edge turns a contact's normal by 90 degrees), so a
search that moves contacts in a chart's coordinates spends half of its steps near an edge on
candidates that fall off it.

:class:`PatchKeeper` is a repair of those steps (``optimizer.contact_patches``,
:mod:`pinograsp.methods.cmaes`): given the patch each finger's contact starts on, a candidate
whose contact the chart maps onto another patch gets that contact moved to the nearest point of
its own patch (on the edge, then :data:`INSET` into the face, so that the chart maps the new
coordinates back onto the same face), and nothing else changes. The candidate stays an ordinary
one: the evaluator scores it as any other, and its result re-scores bit for bit.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .mesh_distance import build_tree, closest_points
from .objects import GraspObject

#: [m] how far a contact moved onto its patch's edge is put back inside the face (towards the
#: face's centroid): the chart's inverse of a point on an edge may map onto the other face
INSET = 1e-5


def smooth_patches(obj: GraspObject, max_angle_deg: float) -> np.ndarray:
    """(m,) the smooth patch of each face: faces connected across edges whose dihedral angle is
    below ``max_angle_deg`` [deg] share a label (0 .. patches - 1)."""
    mesh = obj.mesh
    pairs = mesh.face_adjacency[mesh.face_adjacency_angles < np.radians(max_angle_deg)]
    n = len(obj.faces)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(graph, directed=False)[1]


class PatchKeeper:
    """Keeps each finger's contact on the smooth patch it starts on.

    Args:
        evaluator: the run's :class:`~pinograsp.evaluation.GraspEvaluator` (its chart, object and
            box).
        start: (n,) the candidate whose contacts define each finger's patch.
        max_angle_deg: [deg] the dihedral angle from which an edge bounds a patch.
        labels: (m,) precomputed :func:`smooth_patches` of the same angle (optional).
    """

    def __init__(self, evaluator, start: np.ndarray, max_angle_deg: float,
                 labels: np.ndarray | None = None):
        self.evaluator = evaluator
        self.labels = smooth_patches(evaluator.object, max_angle_deg) if labels is None else labels
        F, dim = evaluator.n_fingers, evaluator.dim
        surface = evaluator.chart.map(np.asarray(start, float)[: F * dim].reshape(F, dim))
        #: (F,) the patch of each finger's contact
        self.finger_patches = self.labels[surface.faces]
        self._trees = {}
        for patch in np.unique(self.finger_patches):
            faces = np.flatnonzero(self.labels == patch)
            self._trees[int(patch)] = (faces, build_tree(evaluator.object.vertices,
                                                         evaluator.object.faces[faces]))
        #: contacts moved back onto their patch so far
        self.moved = 0

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """Candidates (N, n) -> the same (a new array), each contact the chart maps off its
        finger's patch moved to the nearest point of the patch (:data:`INSET` inside it)."""
        ev = self.evaluator
        F, dim = ev.n_fingers, ev.dim
        X = np.array(X, dtype=float, ndmin=2)
        n = len(X)
        coords = X[:, : F * dim].reshape(n * F, dim)
        surface = ev.chart.map(coords)
        wanted = np.tile(self.finger_patches, n)
        off = self.labels[surface.faces] != wanted
        if not off.any():
            return X
        self.moved += int(off.sum())
        rows = np.flatnonzero(off)
        points = np.empty((len(rows), 3))
        faces = np.empty(len(rows), dtype=np.int64)
        for patch in np.unique(wanted[rows]):
            here = wanted[rows] == patch
            patch_faces, tree = self._trees[int(patch)]
            near, _, local = closest_points(tree, surface.points[rows[here]])
            face = patch_faces[local]
            inward = ev.object.vertices[ev.object.faces[face]].mean(axis=1) - near
            inward /= np.linalg.norm(inward, axis=1, keepdims=True)
            points[here] = near + INSET * inward
            faces[here] = face
        coords = coords.copy()
        coords[rows] = ev.chart.inverse(points, faces)
        X[:, : F * dim] = np.clip(coords.reshape(n, F * dim), ev.lower[: F * dim],
                                  ev.upper[: F * dim])
        return X

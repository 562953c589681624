"""The coordinates a search moves the palm in: the object frame, or relative to the grasp centre.

A candidate is x = [chart coordinates of the contacts (F·dim), palm position t (3) [m], palm
rotation vector w (3) [rad]] in the object frame (``docs/evaluation.md``). In those coordinates a
step in w turns the hand about the palm's origin, which swings every fingertip target by the
distance from the palm to the fingers (about 0.1 m for the DLR hand: 12 mm for a 7° step) while
the contacts stay put, so almost every rotation leaves the fingers' reach unless t moves with it;
and sliding the whole grasp along the object needs the contacts and t to move together. A search
has to learn those couplings first (CMA-ES's covariance does, over hundreds of generations).

``grasp_centre`` coordinates z = [contacts, d, w] take them out: the palm position is

    t(z) = d + c̄(contacts) − R(w) m,

with c̄ the mean of the fingertip-centre targets c_i = p_i + r n_i of the contacts and m the mean
fingertip centre of the hand at mid-range in the palm frame. At d = 0 the hand's mid-range
fingertip centroid sits on the contacts' one, a step in w turns the hand about that centroid, and
moving every contact by δ moves the palm by δ. d lives in a cube of half-size
``optimizer.palm_offset_range``. The map is invertible wherever t stays inside the candidate box
(:meth:`GraspCentredCoordinates.candidates` clips it there).
"""

from __future__ import annotations

import numpy as np

from ..errors import PinograspError

#: the values of ``optimizer.palm_coordinates``
PALM_COORDINATES = ("object", "grasp_centre")


class GraspCentredCoordinates:
    """Candidates x of a grasp evaluator in grasp-centred coordinates z (module docstring).

    Args:
        evaluator: the :class:`~pinograsp.evaluation.GraspEvaluator` (its chart, hand, box).
        offset_range: [m] half-size of the cube of the palm offset d.

    Attributes:
        lower, upper: (n,) the box of z (the evaluator's, with d in the offset cube).
        mid_tip_centroid: (3,) [m] m, the hand's mid-range fingertip centroid, palm frame.
    """

    def __init__(self, evaluator, offset_range: float):
        if not offset_range > 0:
            raise PinograspError(f"the palm offset range must be positive, got {offset_range}")
        self.evaluator = evaluator
        hand = evaluator.hand
        tips, _ = hand.tip_jacobians(hand.neutral()[None])
        self.mid_tip_centroid = tips[0].mean(axis=0)
        self.lower = np.array(evaluator.lower, float)
        self.upper = np.array(evaluator.upper, float)
        self.lower[-6:-3], self.upper[-6:-3] = -offset_range, offset_range

    def _centre(self, Y: np.ndarray) -> np.ndarray:
        """(N, 3) [m] c̄ − R m for candidates or z vectors Y (N, n) (both share contacts and w)."""
        ev = self.evaluator
        surface, _, rotations = ev.decode(Y)
        targets = surface.points + ev.hand.fingertip_radius * surface.normals
        centroid = targets.reshape(len(Y), ev.n_fingers, 3).mean(axis=1)
        return centroid - rotations @ self.mid_tip_centroid

    def candidates(self, Z: np.ndarray) -> np.ndarray:
        """z vectors (N, n) -> candidates (N, n), the palm position clipped to the box."""
        Z = np.atleast_2d(np.asarray(Z, float))
        X = Z.copy()
        X[:, -6:-3] = Z[:, -6:-3] + self._centre(Z)
        X[:, -6:-3] = np.clip(X[:, -6:-3], self.evaluator.lower[-6:-3], self.evaluator.upper[-6:-3])
        return X

    def coordinates(self, X: np.ndarray) -> np.ndarray:
        """Candidates (N, n) -> z vectors (N, n) (d is not clipped to its cube)."""
        X = np.atleast_2d(np.asarray(X, float))
        Z = X.copy()
        Z[:, -6:-3] = X[:, -6:-3] - self._centre(X)
        return Z

    def require_inside(self, z: np.ndarray) -> None:
        """Raise :class:`PinograspError` when the palm offset of z (n,) lies outside its cube
        (a search started there would start elsewhere, clipped to the cube)."""
        d = np.asarray(z, float)[-6:-3]
        reach = float(np.abs(d).max())
        if reach > self.upper[-4]:
            raise PinograspError(
                f"the start's palm is {reach:.3f} m (along an axis) from where grasp-centred "
                f"coordinates put it, outside optimizer.palm_offset_range = {self.upper[-4]:g} m; "
                f"set it to at least {reach:.3f}, or optimizer.palm_coordinates: object"
            )


def search_coordinates(problem, settings) -> GraspCentredCoordinates | None:
    """The coordinates ``settings.palm_coordinates`` asks for on ``problem``: None for the
    candidate's own (``object``), else :class:`GraspCentredCoordinates` of the problem's evaluator.

    Raises:
        PinograspError: ``grasp_centre`` on a problem without a grasp evaluator.
    """
    kind = getattr(settings, "palm_coordinates", "object")
    if kind == "object":
        return None
    if kind != "grasp_centre":
        raise PinograspError(
            f"unknown palm coordinates {kind!r}; available: {', '.join(PALM_COORDINATES)}"
        )
    if problem.evaluator is None:
        raise PinograspError("grasp_centre palm coordinates need the problem's grasp evaluator")
    return GraspCentredCoordinates(problem.evaluator, settings.palm_offset_range)

"""What objective terms are computed from: one grasp's wrenches, epsilon and n_c, cached."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..contact_models import ContactModel


@dataclass
class GraspMeasures:
    """The numbers of one kinematically valid grasp that the objective terms read.

    Attributes:
        points: (F, 3) [m] contact points (object frame, origin at the COM).
        normals: (F, 3) outward unit normals.
        wrenches: (F * g, 6) the contact model's generator wrenches (torques / L).
        epsilon: Ferrari-Canny L1 epsilon (0 when not force closure).
        condition_number: n_c(H) of the hand Jacobian (inf when singular).
        contact_model: the model that made ``wrenches``.
        torque_scale: L [m].
    """

    points: np.ndarray
    normals: np.ndarray
    wrenches: np.ndarray
    epsilon: float
    condition_number: float
    contact_model: ContactModel
    torque_scale: float
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def wrenches_per_contact(self) -> np.ndarray:
        """(F, g, 6)."""
        return self.wrenches.reshape(len(self.points), -1, 6)

    def cached(self, key: str, compute):
        """``compute()`` once per grasp (terms sharing a hull, say)."""
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

"""Soft-finger contact: a point contact plus torsional friction about the normal.

The contact transmits forces in the friction pyramid and a moment tau_n about the normal with
|tau_n| <= gamma f_n (gamma [m], the torsional friction coefficient). Linearised as GraspIt! and
Dex-Net do: the wrench set at unit normal force is the pyramid times the interval [-gamma, gamma]
of normal moments, whose vertices are the m edges each with +gamma and with -gamma (2 m
generators). With gamma = 0 the interval is a point and the model is the point contact (the same
m generators). For a fingertip pressed over a contact patch of radius a with uniform pressure,
gamma = 2 mu a / 3: the default 1 mm is a patch of about 4 mm at mu = 0.4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import QualityInputError
from .base import ContactModel

#: [m] the default torsional friction coefficient gamma
DEFAULT_TORSION = 0.001


@dataclass(frozen=True)
class SoftFingerContact(ContactModel):
    """Point contact plus torsional friction |tau_n| <= torsion * f_n.

    Attributes:
        torsion: gamma [m] >= 0.
    """

    torsion: float = DEFAULT_TORSION
    name = "soft_finger"

    def __post_init__(self) -> None:
        super().__post_init__()
        if not (np.isfinite(self.torsion) and self.torsion >= 0):
            raise QualityInputError(f"torsion must be a finite number >= 0 [m], got {self.torsion}")

    def simulated_torsional_friction(self) -> float:
        return float(self.torsion)

    def generators(self) -> np.ndarray:
        c, s = self._angles()
        if self.torsion == 0:
            return np.column_stack([c, s, np.zeros_like(c)])
        plus = np.column_stack([c, s, np.full_like(c, self.torsion)])
        minus = np.column_stack([c, s, np.full_like(c, -self.torsion)])
        return np.vstack([plus, minus])

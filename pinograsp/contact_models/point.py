"""Point contact with Coulomb friction: the m edges of the friction pyramid (``docs/quality.md``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import ContactModel


@dataclass(frozen=True)
class PointContact(ContactModel):
    """A point contact: forces in the pyramid of m edges, no moment about the normal."""

    name = "point"

    def generators(self) -> np.ndarray:
        c, s = self._angles()
        return np.column_stack([c, s, np.zeros_like(c)])

"""The contact-model interface: one table of wrench generators, read by numpy and by CasADi.

A contact model describes the wrenches one contact can apply at unit normal force (the L1
convention of ``docs/quality.md``) as the convex hull of ``g`` generators. Each generator is a row
(c, s, e) of :meth:`ContactModel.generators`: its force is f = d + mu (c t1 + s t2) and its torque
about the object's origin is (p x f + e d) / L, with d = -n the inward normal, (t1, t2) the
contact's tangents (:func:`pinograsp.contact.contact_frames`), e [m] a moment about the normal per
unit normal force and L the torque scale. :func:`pinograsp.contact.assemble` writes that formula once; the evaluator
calls it on numpy arrays (:meth:`ContactModel.wrenches`) and the refinement on CasADi symbols
(:meth:`ContactModel.symbolic_wrenches`), so the two cannot disagree.

Adding a model is one file in this package that subclasses :class:`ContactModel`, plus one line in
the registry (``pinograsp/contact_models/__init__.py``); ``docs/architecture.md`` walks through
the soft-finger model as the example.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..contact import (
    DEFAULT_MU,
    DEFAULT_NUM_EDGES,
    assemble,
    friction_pyramid,
    generator_wrenches,
)
from ..errors import QualityInputError


@dataclass(frozen=True)
class ContactModel(ABC):
    """A linearised contact model (see the module docstring).

    Attributes:
        mu: Coulomb friction coefficient (>= 0; 0: frictionless).
        num_edges: m >= 1 edges of the friction pyramid.
    """

    mu: float = DEFAULT_MU
    num_edges: int = DEFAULT_NUM_EDGES

    #: the name in the registry and in ``contact.model``
    name: ClassVar[str] = ""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.mu) and self.mu >= 0):
            raise QualityInputError(f"mu must be a finite number >= 0, got {self.mu}")
        if int(self.num_edges) != self.num_edges or self.num_edges < 1:
            raise QualityInputError(f"num_edges must be a positive integer, got {self.num_edges}")

    @abstractmethod
    def generators(self) -> np.ndarray:
        """(g, 3) rows (c, s, e): tangent weights of the friction edge and moment [m] about the
        normal, per unit normal force."""

    @property
    def generators_per_contact(self) -> int:
        return len(self.generators())

    def _angles(self) -> tuple[np.ndarray, np.ndarray]:
        angle = 2 * np.pi * np.arange(int(self.num_edges)) / int(self.num_edges)
        return np.cos(angle), np.sin(angle)

    def friction_edges(self, normals: np.ndarray) -> np.ndarray:
        """(k, m, 3) edges of the friction pyramids (the forces; what the squeeze balances)."""
        return friction_pyramid(normals, self.mu, self.num_edges)

    def wrenches(self, points: np.ndarray, normals: np.ndarray, torque_scale: float) -> np.ndarray:
        """Generator wrenches of k contacts; a contact's depend on that contact alone (the
        evaluator passes the contacts of a whole batch of candidates in one call).

        Args:
            points: (k, 3) [m] contact points (object frame, origin at the COM).
            normals: (k, 3) outward unit normals.
            torque_scale: L [m].

        Returns:
            (k * g, 6) wrenches [f, tau / L], contact-major (the g generators of contact 0 first).
        """
        return generator_wrenches(points, normals, self.generators(), self.mu, torque_scale)

    def symbolic_wrenches(self, points, normals, tangents, torque_scale):
        """The same wrenches as CasADi expressions (the refinement's surrogate).

        Args:
            points, normals: lists of k SX 3-vectors (outward unit normals).
            tangents: list of k 3-vectors near the first tangent t1 (projected onto the tangent
                plane here, so the pyramid turns with the normal).
            torque_scale: L [m].

        Returns:
            SX (k * g, 6), rows as in :meth:`wrenches`.
        """
        import casadi as ca

        rows = []
        table = self.generators()
        for p, n, hint in zip(points, normals, tangents, strict=True):
            d = -n
            t1 = hint - ca.dot(hint, d) * d
            t1 = t1 / ca.norm_2(t1)
            t2 = ca.cross(d, t1)
            for c, s, e in table:
                f, tau = assemble(p, d, t1, t2, c, s, e, self.mu, torque_scale, ca.cross)
                rows.append(ca.horzcat(f.T, tau.T))
        return ca.vertcat(*rows)

    def simulated_torsional_friction(self) -> float:
        """[m] the torsional friction the MuJoCo validation gives these contacts (0: point
        contacts with friction, condim 3; > 0: condim 4). A model MuJoCo cannot express
        should raise :class:`~pinograsp.errors.PinograspError` here."""
        return 0.0

    def describe(self) -> dict:
        """The model's parameters, as written to result.json."""
        from dataclasses import asdict

        return {"model": self.name, **asdict(self)}

"""Objective terms: named grasp measures with their exact value and, where one exists, the
symbolic surrogate the IPOPT refinement optimises in their place (``docs/quality.md``).

A term is registered in :data:`TERMS`. Its ``value`` maps :class:`GraspMeasures` to a float; its
``surrogate`` names the smooth measure of the refinement NLP that stands in for it
(``"epsilon"``: the facet-plane soft-min of ``docs/refinement.md``; ``"inverse_condition"``: the
closed-form sigma_min / sigma_max of the finger blocks), or is ``None`` (the refinement then refuses
an objective that weights it). ``lower``/``upper`` bound the value over all grasps; they give the
objective's floor (the infeasible scores rank below it).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import UnknownNameError
from .measures import GraspMeasures


@dataclass(frozen=True)
class ObjectiveTerm:
    """One named term of an objective (see the module docstring)."""

    name: str
    description: str
    value: Callable[[GraspMeasures], float]
    lower: float = 0.0
    upper: float = math.inf
    surrogate: str | None = None
    #: True when the evaluator computes it for the whole batch itself (epsilon, 1 / n_c)
    batched: bool = False


def _inverse_condition(m: GraspMeasures) -> float:
    return float(1.0 / m.condition_number)  # inf -> 0


def _epsilon_linf(m: GraspMeasures) -> float:
    from ..quality import epsilon_linf

    return epsilon_linf(m.wrenches_per_contact) if m.epsilon > 0 else 0.0


def _isotropy(m: GraspMeasures) -> float:
    from ..quality import isotropy_index_G

    return isotropy_index_G(m.points, m.torque_scale)


def _volume(m: GraspMeasures) -> float:
    from ..quality import wrench_space_volume

    return m.cached("volume", lambda: wrench_space_volume(m.wrenches))


TERMS: dict[str, ObjectiveTerm] = {
    t.name: t
    for t in (
        ObjectiveTerm(
            "epsilon",
            "Ferrari-Canny L1 epsilon (rho): the largest ball in the wrench hull",
            lambda m: float(m.epsilon),
            surrogate="epsilon",
            batched=True,
        ),
        ObjectiveTerm(
            "inverse_condition",
            "1 / n_c(H): sigma_min / sigma_max of the hand Jacobian (0 when singular)",
            _inverse_condition,
            upper=1.0,
            surrogate="inverse_condition",
            batched=True,
        ),
        ObjectiveTerm(
            "epsilon_linf",
            "Ferrari-Canny Linf epsilon (each normal force <= 1); a few ms a grasp, see "
            "docs/quality.md",
            _epsilon_linf,
        ),
        ObjectiveTerm(
            "isotropy",
            "sigma_min(G) / sigma_max(G) of the grasp matrix (Q_IGI)",
            _isotropy,
            upper=1.0,
        ),
        ObjectiveTerm(
            "volume",
            "6-D volume of the grasp wrench space conv(W) (GraspIt!'s second metric)",
            _volume,
        ),
    )
}


def get_term(name: str) -> ObjectiveTerm:
    """The registered term ``name`` (:class:`UnknownNameError` listing the terms otherwise)."""
    if name not in TERMS:
        raise UnknownNameError("objective term", name, TERMS)
    return TERMS[name]


def term_values(names, measures: GraspMeasures) -> np.ndarray:
    """(len(names),) exact values of the named terms on one grasp."""
    return np.array([get_term(n).value(measures) for n in names], dtype=float)

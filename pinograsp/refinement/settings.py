"""The refinement's settings and result, and the smooth stand-in of the objective Q."""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..errors import PinograspError, UnknownNameError
from ..evaluation import EvaluationResult
from ..objectives import TERMS, Objective, get_term


@dataclass(frozen=True)
class RefinementSettings:
    rounds: int = 3
    trust_radius: float = 0.004  # [m]
    facets: int = 32  # facet slots of the epsilon surrogate (half filled at the start)
    beta: float = 50.0  # soft-min sharpness, relative: the temperature is epsilon_0 / beta
    max_iterations: int = 40  # IPOPT iterations a solve
    hessian: str = "limited-memory"  # or "exact" (5x slower to build and to run, see docs)
    palm_step: float = 0.01  # [m] palm translation bound a round
    rotation_step: float = 0.1  # [rad] palm rotation bound a round
    joint_step: float = 0.3  # [rad] joint move bound a round
    limit_margin: float = 0.02  # [rad] the NLP stays this far inside the joint limits, so that the
    # exact IK still reaches the re-projected fingertip targets (they move by up to ~0.1 mm)
    link_samples: int = 5  # points along each capsule axis kept out of the object
    surface_model: str = "quadric"  # local model at each contact: "quadric" fit or face "plane"
    fit_radius: float = 0.008  # [m] mesh vertices within this distance shape the quadric
    exchanges: int = 1  # re-solves a round that add the facets binding at the NLP's solution
    exchange_gap: float = (
        0.05  # ... when the surrogate exceeds the model's epsilon by this (x eps0)
    )
    epsilon_model: str = "facet_planes"  # or "support": how the surrogate follows epsilon

    def __post_init__(self) -> None:
        if self.surface_model not in ("quadric", "plane"):
            raise UnknownNameError("surface model", self.surface_model, ["plane", "quadric"])
        if self.epsilon_model not in ("facet_planes", "support"):
            raise UnknownNameError("epsilon model", self.epsilon_model, ["facet_planes", "support"])


@dataclass
class RefinementResult:
    """The refined grasp (or the input when nothing better was found) and what it cost."""

    x: np.ndarray
    result: EvaluationResult
    improved: bool
    exact_evaluations: int
    ipopt_status: list[str] = field(default_factory=list)
    ipopt_iterations: list[int] = field(default_factory=list)
    steps: list[str] = field(default_factory=list)  # what became of each re-scored step
    wall_time_s: float = 0.0


class RefinementError(PinograspError):
    """The refinement cannot optimise this objective (a term without a smooth surrogate)."""


def check_refinable(objective: Objective) -> None:
    """Raise :class:`RefinementError` when a weighted term of ``objective`` has no surrogate."""
    missing = [
        name
        for name, w in objective.term_weights.items()
        if w != 0 and get_term(name).surrogate is None
    ]
    if missing:
        smooth = sorted(n for n, t in TERMS.items() if t.surrogate is not None)
        raise RefinementError(
            f"objective term {missing[0]!r} has no smooth surrogate, so the IPOPT refinement "
            f"(methods hybrid, pswarm_hybrid, memetic) cannot optimise it; terms it can: "
            f"{', '.join(smooth)} (or use pso / pswarm)"
        )


def objective_surrogate(objective: Objective, measures: dict):
    """The smooth stand-in of Q: sum of weight x the symbolic measure each term names."""
    check_refinable(objective)
    total = None
    for name, w in objective.term_weights.items():
        if w == 0:
            continue
        x = measures[get_term(name).surrogate]
        part = x if w == 1.0 else w * x
        total = part if total is None else total + part
    return total if total is not None else ca.SX(0)


def _why(result: EvaluationResult) -> str:
    """The kinds of violation of an infeasible result ('' when feasible)."""
    return ", ".join(sorted({v.kind for v in result.violations}))

"""The grasp objective Q (to maximise): a weighted sum of named terms (``docs/quality.md``).

Presets (``kind``), the objective's kinds before terms existed, with the same numbers:

- ``paper``: Q = epsilon - 1000 / n_c(H), the paper's formula read literally (maximising it
  rewards a *large* condition number);
- ``paper_rescaled``: Q = 1000 epsilon - 1 / n_c(H) with epsilon computed at torque scale 1 m
  (torques in metres about the COM): the reading that fits the paper's range;
- ``weighted`` (default): Q = rho_weight * epsilon + isotropy_weight / n_c(H), rewarding isotropy;
- ``terms``: Q = sum of ``weights[name] * term(name)`` over registered terms
  (:mod:`pinograsp.objectives.terms`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, UnknownNameError
from .measures import GraspMeasures
from .terms import TERMS, get_term

#: the default weights of the ``weighted`` preset
DEFAULT_RHO_WEIGHT = 1.0
DEFAULT_ISOTROPY_WEIGHT = 0.1


@dataclass(frozen=True)
class Objective:
    """The objective Q of one preset ``kind`` or of explicit term ``weights``.

    Attributes:
        kind: ``paper``, ``paper_rescaled``, ``weighted`` or ``terms``.
        rho_weight, isotropy_weight: the ``weighted`` preset's weights.
        weights: ``terms``: term name -> weight (in this order).
    """

    kind: str = "weighted"
    rho_weight: float = DEFAULT_RHO_WEIGHT
    isotropy_weight: float = DEFAULT_ISOTROPY_WEIGHT
    weights: dict[str, float] = field(default_factory=dict)

    KINDS = ("paper", "paper_rescaled", "weighted", "terms")

    def __post_init__(self) -> None:
        if self.kind not in self.KINDS:
            raise UnknownNameError("objective kind", self.kind, self.KINDS)
        if self.kind == "terms" and not self.weights:
            raise ConfigError("objective kind 'terms' needs weights {term name: weight}")
        if self.kind != "terms" and self.weights:
            raise ConfigError(f"objective kind {self.kind!r} takes no weights (kind 'terms' does)")
        for name, weight in self.term_weights.items():
            term = get_term(name)
            if not math.isfinite(weight):
                raise ConfigError(f"objective term {name!r}: weight must be finite, got {weight}")
            if (weight < 0 and term.upper == math.inf) or (weight > 0 and term.lower == -math.inf):
                raise ConfigError(
                    f"objective term {name!r} is unbounded, so weight {weight} gives no "
                    "lowest Q for infeasible candidates to rank below"
                )

    @classmethod
    def from_terms(cls, weights: dict[str, float]) -> Objective:
        return cls("terms", weights=dict(weights))

    @property
    def term_weights(self) -> dict[str, float]:
        """Term name -> weight of this objective (presets spelled out)."""
        if self.kind == "paper":
            return {"epsilon": 1.0, "inverse_condition": -1000.0}
        if self.kind == "paper_rescaled":
            return {"epsilon": 1000.0, "inverse_condition": -1.0}
        if self.kind == "weighted":
            return {"epsilon": self.rho_weight, "inverse_condition": self.isotropy_weight}
        return dict(self.weights)

    @property
    def extra_terms(self) -> list[str]:
        """The weighted terms that the evaluator does not compute batch-wise."""
        return [n for n, w in self.term_weights.items() if w != 0 and not TERMS[n].batched]

    def lower_bound(self) -> float:
        """The lowest Q a grasp can have: sum of min(w lower, w upper) over the terms."""
        total = 0.0
        for name, w in self.term_weights.items():
            t = TERMS[name]
            if w != 0:  # a weight is never negative on an unbounded term (checked above)
                total += min(w * t.lower, w * t.upper)
        return total

    def torque_scale(self, configured: float) -> float:
        """The torque scale [m] that epsilon must use for this objective."""
        return 1.0 if self.kind == "paper_rescaled" else float(configured)

    def combine(self, values: dict[str, np.ndarray]) -> np.ndarray:
        """Q from term values (name -> (N,) arrays), summed in the objective's term order."""
        total = None
        for name, w in self.term_weights.items():
            v = np.asarray(values[name], dtype=float)
            part = v if w == 1.0 else w * v
            total = part if total is None else total + part
        return total

    def __call__(self, rho, condition_number, extra: dict | None = None):
        """Q from epsilon and n_c (and ``extra`` term values for the other terms)."""
        inv = 1.0 / np.asarray(condition_number, dtype=float)  # inf -> 0
        return self.combine({"epsilon": rho, "inverse_condition": inv, **(extra or {})})

    def value(self, measures: GraspMeasures) -> float:
        """Q of one grasp from its measures."""
        return float(
            self.combine({n: get_term(n).value(measures) for n in self.term_weights})
        )

    def describe(self) -> dict:
        """The objective as written to result.json."""
        out = {"kind": self.kind, "terms": self.term_weights}
        if self.kind == "weighted":
            out.update(rho_weight=self.rho_weight, isotropy_weight=self.isotropy_weight)
        return out

"""The objective Q as a weighted sum of registered terms (:mod:`.terms`), with presets."""

from .measures import GraspMeasures
from .objective import DEFAULT_ISOTROPY_WEIGHT, DEFAULT_RHO_WEIGHT, Objective
from .terms import TERMS, ObjectiveTerm, get_term, term_values

__all__ = [
    "DEFAULT_ISOTROPY_WEIGHT",
    "DEFAULT_RHO_WEIGHT",
    "TERMS",
    "GraspMeasures",
    "Objective",
    "ObjectiveTerm",
    "get_term",
    "term_values",
]

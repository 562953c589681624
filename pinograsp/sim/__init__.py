"""MuJoCo validation of grasps: the scene (:mod:`.mjcf`), the object's convex pieces
(:mod:`.decomposition`), the protocol (:mod:`.protocol`) and the validator that ties them to a
hand and an object (:mod:`.validator`). See ``docs/validation.md``."""

from .protocol import DIRECTIONS, ProtocolSettings, ValidationResult
from .validator import GraspValidator, ValidatorSettings, validator_for

__all__ = [
    "DIRECTIONS",
    "GraspValidator",
    "ProtocolSettings",
    "ValidationResult",
    "ValidatorSettings",
    "validator_for",
]

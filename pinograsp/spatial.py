"""Rigid transforms: the palm pose in the object frame.

Conventions: a point ``p_P`` in the palm frame is ``p_O = R_OP @ p_P + t_OP`` in the object frame.
Rotation vectors are axis * angle [rad]; quaternions are ``(x, y, z, w)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import InvalidInputError


@dataclass(frozen=True)
class PalmPose:
    """Pose of the palm frame P in the object frame O.

    Attributes:
        position: (3,) [m] origin of P in O.
        rotation: (3, 3) rotation matrix R_OP (columns: P's axes in O).
    """

    position: np.ndarray
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __post_init__(self) -> None:
        p = np.asarray(self.position, dtype=float).reshape(3)
        r = np.asarray(self.rotation, dtype=float).reshape(3, 3)
        if not np.all(np.isfinite(p)) or not np.all(np.isfinite(r)):
            raise InvalidInputError("palm pose has non-finite entries")
        if np.abs(r.T @ r - np.eye(3)).max() > 1e-6 or np.linalg.det(r) < 0:
            raise InvalidInputError("palm rotation is not a rotation matrix")
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "rotation", r)

    @classmethod
    def identity(cls) -> PalmPose:
        return cls(np.zeros(3), np.eye(3))

    @classmethod
    def from_rotvec(cls, position, rotvec) -> PalmPose:
        """From a position (3,) [m] and a rotation vector (3,) [rad]."""
        return cls(np.asarray(position, float), Rotation.from_rotvec(rotvec).as_matrix())

    @classmethod
    def from_quaternion_xyzw(cls, position, quaternion_xyzw) -> PalmPose:
        return cls(np.asarray(position, float), Rotation.from_quat(quaternion_xyzw).as_matrix())

    @property
    def rotvec(self) -> np.ndarray:
        return Rotation.from_matrix(self.rotation).as_rotvec()

    @property
    def quaternion_xyzw(self) -> np.ndarray:
        return Rotation.from_matrix(self.rotation).as_quat()

    def to_object(self, p_P: np.ndarray) -> np.ndarray:
        """Palm-frame points (..., 3) -> object-frame points (..., 3)."""
        return np.asarray(p_P) @ self.rotation.T + self.position

    def to_palm(self, p_O: np.ndarray) -> np.ndarray:
        """Object-frame points (..., 3) -> palm-frame points (..., 3)."""
        return (np.asarray(p_O) - self.position) @ self.rotation


def segment_closest_parameters(p0, p1, q0, q1) -> tuple[float, float]:
    """Parameters (s, t) in [0, 1] of the closest points of segments p0-p1 and q0-q1 (3,)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = float(d1 @ d1), float(d2 @ d2), float(d2 @ r)
    if a <= 1e-18 and e <= 1e-18:
        return 0.0, 0.0
    if a <= 1e-18:
        return 0.0, float(np.clip(f / e, 0.0, 1.0))
    c = float(d1 @ r)
    if e <= 1e-18:
        return float(np.clip(-c / a, 0.0, 1.0)), 0.0
    b = float(d1 @ d2)
    denom = a * e - b * b
    s_ = float(np.clip((b * f - c * e) / denom, 0.0, 1.0)) if denom > 1e-18 else 0.0
    t_ = (b * s_ + f) / e
    if t_ < 0.0:
        return float(np.clip(-c / a, 0.0, 1.0)), 0.0
    if t_ > 1.0:
        return float(np.clip((b - c) / a, 0.0, 1.0)), 1.0
    return s_, float(t_)

"""Contact geometry: contacts, their frames, friction pyramids, point-contact wrenches, G.

The conventions of ``docs/quality.md``; contact models (point, soft finger, ...) build on these in
:mod:`pinograsp.contact_models`.

At a contact with outward normal n the finger pushes along the inward normal d = -n. The pyramid of
m edges and coefficient mu: a = x-axis unless |d_x| >= 0.9 (then the y-axis), t1 = (d x a)/|d x a|,
t2 = d x t1, edge j = d + mu (cos(2 pi j/m) t1 + sin(2 pi j/m) t2), j = 0..m-1 (normal component 1,
edges not normalised). The primitive wrench of edge f at point p is w = [f, (p x f) / L], L the
torque scale [m].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import QualityInputError

#: the default Coulomb friction coefficient (the paper's) and friction-pyramid edge count
DEFAULT_MU = 0.4
DEFAULT_NUM_EDGES = 8


@dataclass(frozen=True)
class Contact:
    """A fingertip contact on the object.

    Attributes:
        finger: the finger's name.
        point: (3,) [m] contact point in the object frame.
        normal: (3,) outward unit surface normal there.
    """

    finger: str
    point: np.ndarray
    normal: np.ndarray

    def __post_init__(self) -> None:
        p = np.asarray(self.point, dtype=float).reshape(3)
        n = np.asarray(self.normal, dtype=float).reshape(3)
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(n))):
            raise QualityInputError(f"contact of {self.finger!r} has non-finite entries")
        if abs(np.linalg.norm(n) - 1) > 1e-6:
            raise QualityInputError(f"contact normal of {self.finger!r} is not a unit vector")
        object.__setattr__(self, "point", p)
        object.__setattr__(self, "normal", n)


def check_contacts(points, normals) -> tuple[np.ndarray, np.ndarray]:
    """Validate contact arrays: both (k, 3), finite, unit normals. Returns float copies."""
    p = np.asarray(points, dtype=float)
    n = np.asarray(normals, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or n.shape != p.shape:
        raise QualityInputError(
            f"points and normals must both have shape (k, 3); got {p.shape} and {n.shape}"
        )
    if len(p) == 0:
        raise QualityInputError("no contacts given")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(n))):
        raise QualityInputError("contact points or normals contain NaN or infinity")
    norms = np.linalg.norm(n, axis=1)
    if np.any(np.abs(norms - 1) > 1e-6):
        raise QualityInputError(f"normals must be unit vectors (norms {norms.round(6).tolist()})")
    return p, n


def contact_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pyramids' frames: inward normals d = -n and tangents t1, t2, each (k, 3).

    a = x-axis unless |d_x| >= 0.9 (then the y-axis), t1 = (d x a)/|d x a|, t2 = d x t1.
    """
    d = -np.asarray(normals, dtype=float)
    a = np.where(np.abs(d[:, :1]) >= 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    t1 = np.cross(d, a)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return d, t1, np.cross(d, t1)


def friction_pyramid(
    normals: np.ndarray, mu: float = DEFAULT_MU, num_edges: int = DEFAULT_NUM_EDGES
) -> np.ndarray:
    """Edges of the linearised friction cones.

    Args:
        normals: (k, 3) outward unit normals.
        mu: Coulomb friction coefficient (>= 0; 0 gives frictionless contacts).
        num_edges: m >= 1 edges per pyramid.

    Returns:
        (k, m, 3) edge forces, normal component 1 along the inward normal.
    """
    if mu < 0 or not np.isfinite(mu):
        raise QualityInputError(f"mu must be a finite number >= 0, got {mu}")
    if int(num_edges) != num_edges or num_edges < 1:
        raise QualityInputError(f"num_edges must be a positive integer, got {num_edges}")
    d, t1, t2 = contact_frames(normals)
    angle = 2 * np.pi * np.arange(int(num_edges)) / int(num_edges)
    c, s = np.cos(angle)[None, :, None], np.sin(angle)[None, :, None]
    return d[:, None, :] + mu * (c * t1[:, None, :] + s * t2[:, None, :])


def primitive_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float = DEFAULT_MU,
    num_edges: int = DEFAULT_NUM_EDGES,
    torque_scale: float = 1.0,
) -> np.ndarray:
    """Primitive point-contact wrenches w = [f, (p x f) / L] (the ``point`` contact model's).

    Args:
        points: (k, 3) [m] contact points (object frame, origin at the COM).
        normals: (k, 3) outward unit normals.
        mu, num_edges: the friction pyramid.
        torque_scale: L [m].

    Returns:
        (k * m, 6) wrenches, contact-major (the m edges of contact 0 first).
    """
    if int(num_edges) != num_edges or num_edges < 1:
        raise QualityInputError(f"num_edges must be a positive integer, got {num_edges}")
    angle = 2 * np.pi * np.arange(int(num_edges)) / int(num_edges)
    table = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(len(angle))])
    return generator_wrenches(points, normals, table, mu, torque_scale)


def assemble(p, d, t1, t2, c, s, e, mu, torque_scale, cross):
    """The generator wrench (f, tau) at contact point p for table entries (c, s, e):
    f = d + mu (c t1 + s t2), tau = (p x f + e d) / L (``docs/quality.md``).

    Works on numpy arrays (broadcasting) and on CasADi SX 3-vectors alike; ``cross`` is
    ``np.cross`` or ``casadi.cross``. Every contact model's wrenches come from here.
    """
    f = d + mu * (c * t1 + s * t2)
    tau = (cross(p, f) + e * d) / torque_scale
    return f, tau


def generator_wrenches(
    points: np.ndarray, normals: np.ndarray, table: np.ndarray, mu: float, torque_scale: float
) -> np.ndarray:
    """(k * g, 6) wrenches of k contacts for a (g, 3) generator table of rows (c, s, e)."""
    if not torque_scale > 0:
        raise QualityInputError(f"torque_scale must be > 0, got {torque_scale}")
    if mu < 0 or not np.isfinite(mu):
        raise QualityInputError(f"mu must be a finite number >= 0, got {mu}")
    d, t1, t2 = contact_frames(normals)
    c, s, e = (table[None, :, j, None] for j in range(3))
    p = np.asarray(points, dtype=float)[:, None, :]
    f, tau = assemble(
        p, d[:, None], t1[:, None], t2[:, None], c, s, e, mu, torque_scale, np.cross
    )
    return np.concatenate([f, tau], axis=-1).reshape(-1, 6)


def grasp_matrix(points: np.ndarray, torque_scale: float = 1.0) -> np.ndarray:
    """Grasp matrix G (6, 3k) of point contacts with friction: column block i = [I; [p_i]x / L]."""
    p = np.asarray(points, dtype=float)
    k = len(p)
    G = np.zeros((6, 3 * k))
    for i, (x, y, z) in enumerate(p):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]]) / torque_scale
    return G

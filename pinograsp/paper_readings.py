"""The paper's quality, read as the one normalisation that reaches its values
(``docs/paper_reproduction.md``).

The paper writes Q = rho - 1000 [1/n_c(H)] and reports 11.08 -> 26.38 (parallelepiped) and
13.036 -> 21.85 (duck) without saying how rho is normalised. Read literally (the ``paper``
objective) every grasp scores below zero. Of the readings evaluated on the same grasps, only
**1000 eps_Linf(L = 1 m) - 1/n_c** — the Ferrari-Canny radius of the L-infinity wrench set (each
contact's normal force at most 1), torques in newton-metres, the condition number's reciprocal —
puts the paper's four values inside what our grasps reach. It is printed beside the literal Q of
a run with the ``paper`` objective; it is a reading consistent with the paper, not a proof of it.
"""

from __future__ import annotations

import math

import numpy as np

#: the paper's reported initial and final Q of its two case studies
PAPER_VALUES = {"parallelepiped": (11.08, 26.38), "duck": (13.036, 21.85)}


def linf_reading(
    points: np.ndarray, normals: np.ndarray, condition_number: float, mu: float, num_edges: int
) -> float:
    """1000 eps_Linf(L = 1 m) - 1/n_c of a grasp: points, normals (F, 3) in the object frame
    (origin at the COM), n_c its hand Jacobian's condition number (inf: the term is 0)."""
    from .quality import ferrari_canny

    eps = ferrari_canny(points, normals, mu, num_edges, torque_scale=1.0, norm="Linf")
    inverse = 0.0 if not math.isfinite(condition_number) else 1.0 / condition_number
    return 1000.0 * eps - inverse

"""The DLR finger's closed-form IK compiled (numba), for :meth:`pinograsp.hands.Hand.ik`.

:func:`dlr_ik_into` is :func:`pinograsp.ik.dlr_finger_ik` (``docs/dlr_finger_ik.md``) as one loop
over the targets: the same eight candidates in the same order, the same validity test, the same
choice (the first valid candidate that reaches the target, else the closest). numpy's vectorised
trigonometry and libm's differ in the last bit, so angles may differ by ~1e-15 rad
(``tests/test_ik.py`` checks the choices and the reach verdicts equal and the angles to 1e-12);
``pinograsp.ik.dlr_finger_ik`` stays the reference. About 1 µs a target against numpy's
0.16 ms a call plus 1.5 µs a target.
"""

from __future__ import annotations

import cmath
import math

import numba as nb
import numpy as np


@nb.njit(cache=True)
def _wrap(angle: float) -> float:
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


@nb.njit(cache=True)
def dlr_ik_into(p, lengths, lower, upper, tol, tolerance, q_out, residual_out):
    """Closed-form IK of M targets p (M, 3) (finger base frames), each with its finger's
    lengths (M, 3) and limits lower/upper (M, 3) [rad]; ``tol`` the slack on the limits and on
    |cos q3| <= 1, ``tolerance`` [m] the reach tolerance. Writes q_out (M, 3), residual_out (M,)."""
    c = np.empty(3)
    for m in range(p.shape[0]):
        l1, l2, l3 = lengths[m, 0], lengths[m, 1], lengths[m, 2]
        x, y, z = p[m, 0], p[m, 1], p[m, 2]
        r = np.hypot(x, y)
        phi = np.arctan2(y, x)
        a2 = 4 * l1 * l3
        a1 = 2 * l2 * (l1 + l3)
        a0 = l1**2 + l2**2 + l3**2 - 2 * l1 * l3 - (r**2 + z**2)
        disc = a1**2 - 4 * a2 * a0
        sqrt_disc = np.sqrt(max(disc, 0.0))
        best = np.inf
        for reach in range(2):  # positive reach first (the numpy version's order)
            q1 = phi if reach == 0 else _wrap(phi + np.pi)
            base = np.arctan2(z, r if reach == 0 else -r)
            for sign in (1.0, -1.0):
                for k in range(2):
                    root = (-a1 + sqrt_disc) / (2 * a2) if k == 0 else (-a1 - sqrt_disc) / (2 * a2)
                    ok = disc >= -tol and abs(root) <= 1 + tol
                    q3 = sign * np.arccos(min(max(root, -1.0), 1.0))
                    w = l1 + l2 * cmath.exp(1j * q3) + l3 * cmath.exp(2j * q3)
                    q2 = _wrap(base - math.atan2(w.imag, w.real))
                    for d, v in enumerate((q1, q2, q3)):
                        if v < lower[m, d] - tol or v > upper[m, d] + tol:
                            ok = False
                        c[d] = min(max(v, lower[m, d]), upper[m, d])
                    tip = cmath.exp(1j * c[1]) * (
                        l1 + l2 * cmath.exp(1j * c[2]) + l3 * cmath.exp(2j * c[2])
                    )
                    ex = tip.real * np.cos(c[0]) - x
                    ey = tip.real * np.sin(c[0]) - y
                    ez = tip.imag - z
                    res = np.sqrt(ex * ex + ey * ey + ez * ez)
                    score = -1.0 if (ok and res <= tolerance) else res
                    if score < best:
                        best = score
                        q_out[m, 0], q_out[m, 1], q_out[m, 2] = c[0], c[1], c[2]
                        residual_out[m] = res

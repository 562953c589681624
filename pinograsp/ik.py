"""Inverse kinematics of one finger: the DLR finger's closed form and a generic numerical solver.

Both work on batches of targets and report, for each target, whether it is reachable within the
joint limits and the residual distance [m] of the best configuration found. A target they call
unreachable has no solution within limits as far as the solver can tell; one they call reachable
comes with a configuration whose fingertip is within the tolerance of the target.

The closed form (``dlr_finger_ik``) is derived in ``docs/dlr_finger_ik.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FingerIKResult:
    """IK of one finger for N targets.

    Attributes:
        q: (N, n) [rad or m] joint coordinates of the finger (the best found when unreachable).
        reachable: (N,) bool, a solution within limits reaches the target.
        residual: (N,) [m] distance from the fingertip at ``q`` to the target.
    """

    q: np.ndarray
    reachable: np.ndarray
    residual: np.ndarray


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Wrap angles to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


def dlr_finger_fk(q: np.ndarray, lengths: tuple[float, float, float]) -> np.ndarray:
    """Fingertip of a DLR finger in its base frame.

    The base frame B is the frame of the abduction joint. With the standard DH chain
    Rz(q1) Rx(pi/2) . Rz(q2) Tx(l1) . Rz(q3) Tx(l2) . Rz(q3) Tx(l3) (the distal joint equals the
    middle one), the fingertip is ``x1 (cos q1, sin q1, 0) + y1 (0, 0, 1)`` with the in-plane
    coordinates ``x1 + i y1 = e^{i q2} (l1 + l2 e^{i q3} + l3 e^{2 i q3})``.

    Args:
        q: (..., 3) [rad] abduction, mcp and pip angles.
        lengths: (l1, l2, l3) [m].

    Returns:
        (..., 3) [m] fingertip position in B.
    """
    l1, l2, l3 = _split_lengths(lengths)
    q = np.asarray(q, dtype=float)
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    w = np.exp(1j * q2) * (l1 + l2 * np.exp(1j * q3) + l3 * np.exp(2j * q3))
    return np.stack([w.real * np.cos(q1), w.real * np.sin(q1), w.imag], axis=-1)


def _split_lengths(lengths):
    """(l1, l2, l3): three floats, or three arrays from a (..., 3) array (one row a target)."""
    if isinstance(lengths, np.ndarray) and lengths.ndim > 1:
        return lengths[..., 0], lengths[..., 1], lengths[..., 2]
    return lengths


def dlr_finger_ik_all(
    p_B: np.ndarray,
    lengths: tuple[float, float, float],
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray]:
    """Every closed-form IK solution of a DLR finger (see :func:`dlr_finger_fk`).

    For each target there are at most 8 candidates: two abduction angles (``atan2(y, x)`` and that
    plus pi, the in-plane reach ``x1 = +-r``), two roots of the quadratic in ``c = cos q3``

        4 l1 l3 c^2 + 2 l2 (l1 + l3) c + (l1^2 + l2^2 + l3^2 - 2 l1 l3 - L^2) = 0,

    ``L^2 = x1^2 + y1^2``, and ``q3 = +-acos(c)``; then ``q2 = arg(x1 + i y1) - arg(w(q3))``.

    Args:
        p_B: (N, 3) [m] fingertip targets in the finger's base frame.
        lengths: (l1, l2, l3) [m], all positive; or (N, 3), each target's finger (several
            fingers in one call, as :meth:`pinograsp.hands.Hand.ik` does).
        lower, upper: (3,) joint limits [rad]; or (N, 3), each target's.
        tol: slack on the limits and on |c| <= 1 [rad, -].

    Returns:
        ``q`` (N, 8, 3) candidates (angles wrapped to (-pi, pi], clipped to the limits within
        ``tol``) and ``valid`` (N, 8), true for the candidates that exist and respect the limits.
    """
    l1, l2, l3 = _split_lengths(lengths)
    p = np.atleast_2d(np.asarray(p_B, dtype=float))
    r = np.hypot(p[:, 0], p[:, 1])
    y1 = p[:, 2]
    phi = np.arctan2(p[:, 1], p[:, 0])
    a2 = 4 * l1 * l3
    a1 = 2 * l2 * (l1 + l3)
    a0 = l1**2 + l2**2 + l3**2 - 2 * l1 * l3 - (r**2 + y1**2)
    disc = a1**2 - 4 * a2 * a0
    sqrt_disc = np.sqrt(np.maximum(disc, 0.0))
    roots = np.stack([(-a1 + sqrt_disc) / (2 * a2), (-a1 - sqrt_disc) / (2 * a2)], axis=1)
    root_ok = (disc >= -tol)[:, None] & (np.abs(roots) <= 1 + tol)
    theta = np.arccos(np.clip(roots, -1.0, 1.0))  # (N, 2)

    q_all, ok_all = [], []
    for sign_reach, q1 in ((1.0, phi), (-1.0, _wrap(phi + np.pi))):
        x1 = sign_reach * r
        for sign_theta in (1.0, -1.0):
            q3 = sign_theta * theta  # (N, 2)
            w = _col(l1) + _col(l2) * np.exp(1j * q3) + _col(l3) * np.exp(2j * q3)
            q2 = _wrap(np.arctan2(y1, x1)[:, None] - np.angle(w))
            q = np.stack([np.broadcast_to(q1[:, None], q3.shape), q2, q3], axis=-1)
            q_all.append(q)
            ok_all.append(root_ok)
    q = np.concatenate(q_all, axis=1)  # (N, 8, 3)
    valid = np.concatenate(ok_all, axis=1)
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    if lo.ndim > 1:  # one row a target
        lo, hi = lo[:, None, :], hi[:, None, :]
    valid &= np.all((q >= lo - tol) & (q <= hi + tol), axis=-1)
    return np.clip(q, lo, hi), valid


def _col(length):
    """A per-target length (N,) as a column (N, 1); a float as it is."""
    return length[:, None] if isinstance(length, np.ndarray) else length


def dlr_finger_ik(
    p_B: np.ndarray,
    lengths: tuple[float, float, float],
    lower: np.ndarray,
    upper: np.ndarray,
    tolerance: float = 1e-9,
) -> FingerIKResult:
    """Closed-form IK of a DLR finger, one solution per target.

    Among the valid candidates of :func:`dlr_finger_ik_all` the first is returned (the order
    prefers positive reach and positive q3). For an unreachable target the candidate closest to
    the target after clamping to the limits is returned with its residual, an upper bound on the
    distance from the target to the finger's workspace.

    Args:
        p_B: (N, 3) [m] targets in the finger's base frame.
        lengths: (l1, l2, l3) [m], or (N, 3) each target's (see :func:`dlr_finger_ik_all`).
        lower, upper: (3,) [rad] joint limits, or (N, 3) each target's.
        tolerance: [m] a solution counts as reaching the target within this distance.
    """
    p = np.atleast_2d(np.asarray(p_B, dtype=float))
    q_all, valid = dlr_finger_ik_all(p, lengths, lower, upper)
    per_row = lengths[:, None, :] if isinstance(lengths, np.ndarray) and lengths.ndim > 1 else (
        lengths
    )
    residual_all = np.linalg.norm(dlr_finger_fk(q_all, per_row) - p[:, None, :], axis=-1)
    # Valid candidates first, then the closest: argmin of (not valid, residual).
    score = np.where(valid & (residual_all <= tolerance), -1.0, residual_all)
    best = np.argmin(score, axis=1)
    rows = np.arange(len(p))
    q = q_all[rows, best]
    residual = residual_all[rows, best]
    return FingerIKResult(q=q, reachable=residual <= tolerance, residual=residual)


class _RestartDraws:
    """The random restart configurations of a numeric IK call, per target.

    With a caller's generator, draws come from it in call order (they depend on the batch);
    without, each target's come from a generator seeded by its own coordinates, drawn on first
    use: ``count`` configurations a target, the restarts first, then the polish's starts.
    """

    def __init__(self, targets, lower, upper, count: int, rng: np.random.Generator | None):
        self.targets, self.lower, self.upper, self.count, self.rng = (
            targets, lower, upper, count, rng,
        )
        self._own: dict[int, np.ndarray] = {}

    def _of(self, t: int) -> np.ndarray:
        block = self._own.get(t)
        if block is None:
            seed = np.frombuffer(np.ascontiguousarray(self.targets[t]).tobytes(), np.uint32)
            gen = np.random.default_rng(seed.tolist())
            block = gen.uniform(self.lower, self.upper, size=(self.count, len(self.lower)))
            self._own[t] = block
        return block

    def take(self, todo: np.ndarray, attempt: int) -> np.ndarray:
        """(len(todo), n) the configurations of restart ``attempt`` (0-based) of ``todo``."""
        if self.rng is not None:
            return self.rng.uniform(self.lower, self.upper, size=(len(todo), len(self.lower)))
        return np.array([self._of(int(t))[attempt] for t in todo]).reshape(len(todo), -1)

    def take_polish(self, t: int, restarts: int, starts: int) -> np.ndarray:
        """(starts, n) the polish's random starts for target ``t``."""
        if self.rng is not None:
            return self.rng.uniform(self.lower, self.upper, size=(starts, len(self.lower)))
        return self._of(int(t))[restarts : restarts + starts]


def _dls_step(jac: np.ndarray, err: np.ndarray, damping: float) -> np.ndarray:
    """Damped least-squares steps J^T (J J^T + lambda^2 I)^-1 e for (M, 3, n) J and (M, 3) e."""
    jjt = jac @ jac.transpose(0, 2, 1) + damping**2 * np.eye(3)
    return (jac.transpose(0, 2, 1) @ np.linalg.solve(jjt, err[..., None]))[..., 0]


def _bounded_least_squares(fk_jacobian, target, lower, upper, q0) -> tuple[np.ndarray, float]:
    """scipy's trust-region-reflective least squares on one target; returns (q, residual)."""
    from scipy.optimize import least_squares

    def fun(q):
        return np.asarray(fk_jacobian(q)[0]).ravel() - target

    def jac(q):
        return np.asarray(fk_jacobian(q)[1])

    q0 = np.clip(q0, lower, upper)
    span = upper - lower
    q0 = np.clip(q0, lower + 1e-9 * span, upper - 1e-9 * span)  # strictly inside for 'trf'
    sol = least_squares(
        fun,
        q0,
        jac=jac,
        bounds=(lower, upper),
        method="trf",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        max_nfev=200,
    )
    q = np.clip(sol.x, lower, upper)
    return q, float(np.linalg.norm(fun(q)))


def numeric_finger_ik(
    fk_jacobian: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    q0: np.ndarray | None = None,
    rng: np.random.Generator | None = None,
    restarts: int = 30,
    max_iterations: int = 60,
    damping: float = 1e-4,
    tolerance: float = 1e-6,
    polish_starts: int = 8,
    polish_radius: float = 0.001,
    reach: tuple[np.ndarray, float] | None = None,
) -> FingerIKResult:
    """Damped least-squares IK with joint limits, batched over targets.

    Each iteration solves ``dq = J^T (J J^T + lambda^2 I)^-1 (target - p)`` for every unfinished
    target at once and projects ``q + dq`` onto the limits. Targets still unsolved after
    ``max_iterations`` restart from random configurations within the limits (``restarts`` times).

    Args:
        fk_jacobian: ``Q (n, M) -> (P (3, M), J (3, n M))``, the fingertip position and its
            Jacobian for M configurations (a CasADi function of the finger's joints).
        targets: (N, 3) [m] fingertip targets in the frame of ``fk_jacobian``.
        lower, upper: (n,) joint limits.
        q0: (N, n) or (n,) initial guesses (default: the middle of the limits).
        rng: random generator for the restarts. Default: every target draws its restarts from
            its own generator, seeded by the target's coordinates, so a target's answer does not
            depend on the other targets of the batch (a batch split between processes gives the
            same answers as the whole batch).
        restarts: number of random restarts for unsolved targets.
        max_iterations: iterations per start.
        damping: lambda [m].
        tolerance: [m] the residual under which a target counts as reached (iterations aim at
            1 % of it).
        polish_starts: random starts of the bounded least-squares polish for targets that the
            batched iterations leave unsolved.
        polish_radius: [m] only targets missed by at most this are polished (the others are
            reported unreachable with their residual).
        reach: (origin (3,), radius [m]) a ball that holds every fingertip position
            (:func:`chain_reach`): a target outside it by more than ``tolerance`` is out of
            reach whatever the start, so it gets no restarts (its residual is the first
            start's).
    """
    targets = np.atleast_2d(np.asarray(targets, dtype=float))
    n_targets, n = len(targets), len(lower)
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    draws = _RestartDraws(targets, lower, upper, restarts + polish_starts, rng)
    if q0 is None:
        q0 = np.broadcast_to((lower + upper) / 2, (n_targets, n))
    best_q = np.array(np.broadcast_to(q0, (n_targets, n)), dtype=float)
    best_res = np.full(n_targets, np.inf)

    def evaluate(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p, jac = fk_jacobian(q.T)
        p = np.asarray(p).T  # (M, 3)
        jac = np.asarray(jac).reshape(3, len(q), n).transpose(1, 0, 2)  # (M, 3, n)
        return p, jac

    todo = np.arange(n_targets)
    beyond = _beyond_reach(targets, reach, tolerance)
    q = best_q.copy()
    for attempt in range(restarts + 1):
        if attempt > 0:
            q = draws.take(todo, attempt - 1)
        else:
            q = q[todo]
        active = np.arange(len(todo))
        for _ in range(max_iterations):
            p, jac = evaluate(q[active])
            err = targets[todo[active]] - p
            res = np.linalg.norm(err, axis=1)
            done = res <= tolerance * 1e-2
            dq = _dls_step(jac, err, damping)
            # Joints at a limit that the step pushes outwards are frozen and the step re-solved
            # without them (one active-set pass), so the other joints do the work.
            qa = q[active]
            blocked = ((qa <= lower) & (dq < 0)) | ((qa >= upper) & (dq > 0))
            if blocked.any():
                dq = _dls_step(jac * ~blocked[:, None, :], err, damping)
            q[active[~done]] = np.clip(q[active[~done]] + dq[~done], lower, upper)
            active = active[~done]
            if len(active) == 0:
                break
        p, _ = evaluate(q)
        res = np.linalg.norm(targets[todo] - p, axis=1)
        better = res < best_res[todo]
        best_q[todo[better]] = q[better]
        best_res[todo[better]] = res[better]
        todo = todo[(best_res[todo] > tolerance) & ~beyond[todo]]
        if len(todo) == 0:
            break
    _polish(fk_jacobian, targets, lower, upper, best_q, best_res, todo, draws, restarts,
            polish_starts, polish_radius, tolerance)
    return FingerIKResult(q=best_q, reachable=best_res <= tolerance, residual=best_res)


def chain_reach(placements: np.ndarray, tip: np.ndarray, travel: np.ndarray) -> tuple:
    """A ball holding every position of a serial chain's tip: (centre (3,), radius [m]).

    ``placements`` (c, 4, 4) are the chain's joint placements from the root (the first one's
    origin is the centre: it does not move), ``tip`` (4, 4) the tip frame on the last joint,
    ``travel`` (c,) [m] each prismatic joint's largest |coordinate| (0 for revolute ones).
    Every later joint origin and the tip sit at fixed distances from the joint before them,
    turned by the joints in between, and a prismatic joint adds at most its travel, so the tip
    is within the sum of those distances (the triangle inequality).
    """
    lengths = [np.linalg.norm(p[:3, 3]) for p in placements[1:]] + [np.linalg.norm(tip[:3, 3])]
    return np.asarray(placements[0][:3, 3], float), float(sum(lengths) + np.sum(travel))


def _beyond_reach(targets: np.ndarray, reach, tolerance: float) -> np.ndarray:
    """(N,) the targets outside the ``reach`` ball by more than ``tolerance``."""
    if reach is None:
        return np.zeros(len(targets), dtype=bool)
    centre, radius = reach
    return np.linalg.norm(targets - centre, axis=1) > radius + tolerance


def _polish(
    fk_jacobian, targets, lower, upper, best_q, best_res, todo, draws, restarts, polish_starts,
    polish_radius, tolerance,
) -> None:
    """The targets ``todo`` left near reach (corners of the joint box, near-singular poses) get
    a bounded trust-region least-squares polish, which handles active bounds exactly; a target
    that every start missed by more than ``polish_radius`` is out of reach (the polish would
    cost tens of milliseconds a target for nothing). Updates best_q, best_res in place."""
    for t in todo[best_res[todo] <= polish_radius]:
        for start in [best_q[t], *draws.take_polish(t, restarts, polish_starts)]:
            q_t, res_t = _bounded_least_squares(fk_jacobian, targets[t], lower, upper, start)
            if res_t < best_res[t]:
                best_q[t], best_res[t] = q_t, res_t
            if best_res[t] <= tolerance:
                break


def compiled_numeric_finger_ik(
    finger,
    targets: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    restarts: int = 30,
    max_iterations: int = 60,
    damping: float = 1e-4,
    tolerance: float = 1e-6,
    polish_starts: int = 8,
    polish_radius: float = 0.001,
    reach: tuple[np.ndarray, float] | None = None,
) -> FingerIKResult:
    """:func:`numeric_finger_ik` (its per-target restarts, no caller's generator) with the
    damped least squares in one compiled call (:func:`pinograsp.numeric_ik_kernel.dls_starts`)
    and the polish on the compiled fingertip; ``finger`` a
    :class:`~pinograsp.numeric_ik_kernel.CompiledFinger`."""
    from .numeric_ik_kernel import dls_starts

    targets = np.ascontiguousarray(np.atleast_2d(np.asarray(targets, dtype=float)))
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    n_targets, n = len(targets), len(lower)
    draws = _RestartDraws(targets, lower, upper, restarts + polish_starts, None)
    best_q = np.tile((lower + upper) / 2, (n_targets, 1))
    best_res = np.full(n_targets, np.inf)
    settings = (lower, upper, max_iterations, float(damping), float(tolerance))
    dls_starts(targets, best_q[:, None, :].copy(), *settings, *finger.args(), best_q, best_res)
    todo = np.flatnonzero((best_res > tolerance) & ~_beyond_reach(targets, reach, tolerance))
    if len(todo) and restarts > 0:
        starts = np.array([draws._of(int(t))[:restarts] for t in todo]).reshape(len(todo), -1, n)
        q_todo, res_todo = best_q[todo], best_res[todo]
        dls_starts(targets[todo], starts, *settings, *finger.args(), q_todo, res_todo)
        best_q[todo], best_res[todo] = q_todo, res_todo
        todo = todo[res_todo > tolerance]
    _polish(finger.fk_jacobian, targets, lower, upper, best_q, best_res, todo, draws, restarts,
            polish_starts, polish_radius, tolerance)
    return FingerIKResult(q=best_q, reachable=best_res <= tolerance, residual=best_res)

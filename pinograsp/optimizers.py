"""The particle-swarm loop and its settings; the methods built on it are in :mod:`pinograsp.methods`.

``pso``: global-best particle swarm (Kennedy & Eberhart) with the paper's defaults: 42 particles,
c1 = c2 = 0.5, inertia falling linearly from 0.9 to 0.4 over the evaluation budget, 10,000
evaluations, a velocity clamp, and the seed grasp as one particle (the others uniform in the box).

The velocity update is a pure function (:func:`pso_velocity`); :func:`run_pso` is the loop that
drives it, counts exact evaluations, keeps the history of the best value against evaluations and
wall time, draws a progress bar on a terminal, and stops cleanly on Ctrl-C (status
``interrupted``, everything computed so far kept).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .errors import ConfigError


@dataclass(frozen=True)
class PSOSettings:
    """Particle-swarm settings (the paper's defaults)."""

    swarm_size: int = 42
    max_evaluations: int = 10_000
    c1: float = 0.5  # cognitive
    c2: float = 0.5  # social
    inertia_start: float = 0.9
    inertia_end: float = 0.4
    velocity_clamp: float = 0.2  # fraction of each variable's range
    initial_velocity: float = 0.1  # fraction of the range, uniform in [-v, v]

    def __post_init__(self) -> None:
        if self.swarm_size < 2:
            raise ConfigError("swarm_size must be at least 2")
        if self.max_evaluations < self.swarm_size:
            raise ConfigError("max_evaluations must be at least swarm_size")


@dataclass(frozen=True)
class PatternSearchSettings:
    """The poll step of PSwarm (Vaz & Vicente 2007): a coordinate pattern search around the leader.

    After a swarm iteration that did not improve the best point, the leader is polled along the
    positive basis [I, -I] with steps ``alpha * (upper - lower)`` per coordinate (all 2n points in
    one batch; the best improving one is taken). Success multiplies alpha by ``expand``, failure
    by ``contract``; below ``alpha_min`` the poll is skipped.
    """

    alpha_start: float = 0.05
    expand: float = 2.0
    contract: float = 0.5
    alpha_min: float = 1e-6
    alpha_max: float = 0.5


@dataclass
class HistoryPoint:
    evaluations: int
    wall_time_s: float
    best_quality: float


@dataclass
class OptimizationResult:
    """What an optimiser returns.

    Attributes:
        x: (n,) the best candidate found.
        quality: its score.
        evaluations: exact number of objective evaluations spent.
        wall_time_s: [s] time spent.
        status: ``completed`` or ``interrupted`` (a stage may add its own, e.g. IPOPT's).
        history: best quality so far against evaluations and wall time.
        method: the optimiser's name.
        info: method-specific extras.
    """

    x: np.ndarray
    quality: float
    evaluations: int
    wall_time_s: float
    status: str
    history: list[HistoryPoint]
    method: str
    info: dict = field(default_factory=dict)
    swarm_x: np.ndarray | None = None  # (P, n) personal bests at the end (PSO family)
    swarm_quality: np.ndarray | None = None  # (P,)


def inertia(evaluations: int, settings: PSOSettings) -> float:
    """Linear inertia schedule from ``inertia_start`` to ``inertia_end`` over the budget."""
    frac = min(max(evaluations / settings.max_evaluations, 0.0), 1.0)
    return settings.inertia_start + (settings.inertia_end - settings.inertia_start) * frac


def pso_velocity(
    v: np.ndarray,
    x: np.ndarray,
    personal_best: np.ndarray,
    global_best: np.ndarray,
    w: float,
    c1: float,
    c2: float,
    rng: np.random.Generator,
    v_max: np.ndarray,
) -> np.ndarray:
    """The PSO velocity update, clamped: v' = w v + c1 r1 (p - x) + c2 r2 (g - x), |v'| <= v_max.

    Args:
        v, x, personal_best: (P, n) velocities, positions, personal bests.
        global_best: (n,) the swarm's best position.
        w, c1, c2: inertia and acceleration coefficients.
        rng: draws r1, r2 ~ U(0, 1) per particle and variable.
        v_max: (n,) velocity clamp.
    """
    r1 = rng.random(x.shape)
    r2 = rng.random(x.shape)
    new = w * v + c1 * r1 * (personal_best - x) + c2 * r2 * (global_best - x)
    return np.clip(new, -v_max, v_max)


def pso_move(
    x: np.ndarray, v: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Positions x + v kept in the box; a particle that would leave it stops at the wall, its
    velocity along that axis set to 0 (the other axes keep theirs).

    Args:
        x, v: (P, n) positions and velocities.
        lower, upper: (n,) the box.

    Returns:
        the new positions and velocities, (P, n) each.
    """
    x_new = x + v
    hit = (x_new < lower) | (x_new > upper)
    return np.clip(x_new, lower, upper), np.where(hit, 0.0, v)


class _Progress:
    """A one-line progress bar on stderr, drawn only when stderr is a terminal."""

    def __init__(self, total: int, label: str):
        self.total, self.label = total, label
        self.enabled = sys.stderr.isatty()

    def update(self, done: int, best: float) -> None:
        if not self.enabled:
            return
        frac = done / self.total
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r{self.label} [{bar:<30s}] {done}/{self.total}  best Q {best:.4g}")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def run_pso(
    evaluate_batch: Callable[[np.ndarray], np.ndarray],
    lower: np.ndarray,
    upper: np.ndarray,
    settings: PSOSettings,
    rng: np.random.Generator,
    seeds: np.ndarray | None = None,
    progress_label: str = "pso",
    on_iteration: Callable[[OptimizationResult], None] | None = None,
    pattern_search: PatternSearchSettings | None = None,
    local_search: Callable[[np.ndarray], tuple[np.ndarray, float, int]] | None = None,
    local_interval: int = 1000,
    local_cost: int = 4,
) -> OptimizationResult:
    """Maximise ``evaluate_batch`` (candidates (P, n) -> qualities (P,)) within the box.

    Args:
        evaluate_batch: the batched objective to maximise.
        lower, upper: (n,) box bounds.
        settings: swarm settings; exactly ``max_evaluations`` evaluations are spent.
        rng: the only source of randomness (the same seed gives the same run).
        seeds: (s, n) particles to start from (the seed grasp); the rest are uniform in the box.
        progress_label: text before the progress bar.
        on_iteration: called with the result so far after every iteration (for checkpoints).
        pattern_search: with settings, the PSwarm variant: a poll step around the leader after
            every iteration that did not improve it (its evaluations count in the budget).
        local_search: the memetic variant: ``leader -> (x, quality, evaluations used)``, run on
            the leader after an iteration that did not improve it, at most once every
            ``local_interval`` evaluations and only while ``local_cost`` (its most evaluations)
            fit in the budget; a better result becomes the leader.
    """
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    span = upper - lower
    P, n = settings.swarm_size, len(lower)
    x = rng.uniform(lower, upper, size=(P, n))
    if seeds is not None:
        seeds = np.atleast_2d(seeds)[:P]
        x[: len(seeds)] = np.clip(seeds, lower, upper)
    v = rng.uniform(-1, 1, size=(P, n)) * settings.initial_velocity * span
    v_max = settings.velocity_clamp * span
    start = time.perf_counter()
    history: list[HistoryPoint] = []
    progress = _Progress(settings.max_evaluations, progress_label)
    evaluations = 0
    personal_best = x.copy()
    personal_q = np.full(P, -np.inf)
    g_best, g_q = x[0].copy(), -np.inf
    status = "completed"
    method = "pso" if pattern_search is None else "pswarm"
    if local_search is not None:
        method = "memetic"
    alpha = pattern_search.alpha_start if pattern_search is not None else 0.0
    polls = {"polls": 0, "successful_polls": 0}
    locals_done = {"local_searches": 0, "successful_local_searches": 0}
    last_local = 0

    def snapshot() -> OptimizationResult:
        return OptimizationResult(
            x=g_best.copy(),
            quality=float(g_q),
            evaluations=evaluations,
            wall_time_s=time.perf_counter() - start,
            status=status,
            history=list(history),
            method=method,
            info={
                **(dict(polls, alpha=alpha) if pattern_search is not None else {}),
                **(locals_done if local_search is not None else {}),
            },
            swarm_x=personal_best.copy(),
            swarm_quality=personal_q.copy(),
        )

    try:
        active = np.arange(P)
        while evaluations < settings.max_evaluations:
            remaining = settings.max_evaluations - evaluations
            active = np.arange(min(P, remaining))  # the last iteration may be partial
            q = np.asarray(evaluate_batch(x[active]), dtype=float)
            evaluations += len(active)
            better = q > personal_q[active]
            personal_best[active[better]] = x[active[better]]
            personal_q[active[better]] = q[better]
            k = int(np.argmax(personal_q))
            improved = personal_q[k] > g_q
            if improved:
                g_q, g_best = float(personal_q[k]), personal_best[k].copy()
            history.append(HistoryPoint(evaluations, time.perf_counter() - start, g_q))
            if (
                pattern_search is not None
                and not improved
                and alpha >= pattern_search.alpha_min
                and evaluations < settings.max_evaluations
            ):
                steps = np.vstack([np.eye(n), -np.eye(n)]) * (alpha * span)
                trial = np.clip(g_best + steps, lower, upper)
                trial = trial[: settings.max_evaluations - evaluations]
                tq = np.asarray(evaluate_batch(trial), dtype=float)
                evaluations += len(trial)
                polls["polls"] += 1
                j = int(np.argmax(tq))
                if tq[j] > g_q:
                    g_q, g_best = float(tq[j]), trial[j].copy()
                    personal_best[k], personal_q[k] = g_best, g_q  # the leader moves
                    alpha = min(alpha * pattern_search.expand, pattern_search.alpha_max)
                    polls["successful_polls"] += 1
                else:
                    alpha *= pattern_search.contract
                history.append(HistoryPoint(evaluations, time.perf_counter() - start, g_q))
            if (
                local_search is not None
                and not improved
                and evaluations - last_local >= local_interval
                and settings.max_evaluations - evaluations >= local_cost
            ):
                x_local, q_local, used = local_search(g_best.copy())
                evaluations += int(used)
                last_local = evaluations
                locals_done["local_searches"] += 1
                if q_local > g_q:
                    k = int(np.argmax(personal_q))
                    g_q, g_best = float(q_local), np.clip(x_local, lower, upper)
                    personal_best[k], personal_q[k] = g_best, g_q  # the leader moves
                    locals_done["successful_local_searches"] += 1
                history.append(HistoryPoint(evaluations, time.perf_counter() - start, g_q))
            progress.update(evaluations, g_q)
            if on_iteration is not None:
                on_iteration(snapshot())
            w = inertia(evaluations, settings)
            v = pso_velocity(v, x, personal_best, g_best, w, settings.c1, settings.c2, rng, v_max)
            x, v = pso_move(x, v, lower, upper)
    except KeyboardInterrupt:
        status = "interrupted"
    finally:
        progress.close()
    return snapshot()

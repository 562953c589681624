"""``cmaes``: the external baseline, CMA-ES from the ``cma`` package, with IPOP restarts.

The search runs in the box scaled to [0, 1]^n (``cma`` keeps candidates inside with its bound
handling), from the seed grasp with step size ``optimizer.cma_sigma`` (a fraction of the box) and
``optimizer.swarm_size`` candidates a generation. When ``cma`` stops a run (its own convergence
tests) before the budget is spent, a new one starts from the best grasp so far with twice the
population (IPOP, Auger & Hansen 2005). Every exact evaluation counts: the last generation is cut
to what the budget leaves (those candidates are scored, not told to ``cma``). Deterministic under
the run's seed (``cma`` is seeded from the run's generator).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..optimizers import HistoryPoint, OptimizationResult
from .problem import BoxProblem

#: candidates the run keeps (the best of all it scored) for a refinement after it
ARCHIVE_SIZE = 64


def cmaes(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """CMA-ES with IPOP restarts on ``problem``, maximising (``cma`` minimises -Q)."""
    return run_cmaes(problem, settings, rng, problem.budget, "cmaes")


def run_cmaes(
    problem: BoxProblem, settings, rng: np.random.Generator, budget: int, method: str
) -> OptimizationResult:
    """CMA-ES with IPOP restarts on ``budget`` evaluations; the result's ``swarm_x`` /
    ``swarm_quality`` hold the :data:`ARCHIVE_SIZE` best candidates scored (for a refinement)."""
    import cma

    lower, span = problem.lower, problem.span
    n = len(lower)
    start = time.perf_counter()
    t0 = problem.start_time if problem.start_time is not None else start
    centre = (
        (np.asarray(problem.seeds[0], float) - lower) / span
        if problem.seeds is not None
        else np.full(n, 0.5)
    )
    best_u, best_q = np.clip(centre, 0.0, 1.0), -np.inf
    evaluations, history, restarts = 0, [], 0
    kept_x, kept_q = np.empty((0, n)), np.empty(0)
    popsize = int(settings.swarm_size)
    status = "completed"

    def snapshot() -> OptimizationResult:
        return OptimizationResult(
            x=lower + best_u * span,
            quality=float(best_q),
            evaluations=evaluations,
            wall_time_s=time.perf_counter() - start,
            status=status,
            history=list(history),
            method=method,
            info={"restarts": restarts, "final_popsize": popsize},
            swarm_x=lower + kept_x * span,
            swarm_quality=kept_q.copy(),
        )

    try:
        while evaluations < budget:
            options = {
                "bounds": [0.0, 1.0],
                "popsize": popsize,
                "seed": int(rng.integers(1, 2**31 - 1)),
                "verbose": -9,
                "maxfevals": budget - evaluations,
            }
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # cma's notes on its own settings
                es = cma.CMAEvolutionStrategy(best_u, settings.cma_sigma, options)
            while evaluations < budget and not es.stop():
                U = np.array(es.ask())
                U = U[: budget - evaluations]
                q = np.asarray(problem.objective(lower + np.clip(U, 0.0, 1.0) * span), float)
                evaluations += len(U)
                k = int(np.argmax(q))
                if q[k] > best_q:
                    best_q, best_u = float(q[k]), np.clip(U[k], 0.0, 1.0)
                kept_x = np.vstack([kept_x, np.clip(U, 0.0, 1.0)])
                kept_q = np.concatenate([kept_q, q])
                order = np.argsort(-kept_q, kind="stable")[:ARCHIVE_SIZE]
                kept_x, kept_q = kept_x[order], kept_q[order]
                history.append(HistoryPoint(evaluations, time.perf_counter() - t0, best_q))
                if len(U) == es.popsize:
                    es.tell(list(U), list(-q))
                if problem.on_iteration is not None:
                    problem.on_iteration(snapshot())
            if evaluations < budget:
                restarts += 1
                popsize *= 2
    except KeyboardInterrupt:
        status = "interrupted"
    return snapshot()

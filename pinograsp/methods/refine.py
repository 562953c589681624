"""The hybrid methods: a swarm, then IPOPT from its best distinct particles (``docs/refinement.md``).

``hybrid`` = ``pso`` then refinements; ``pswarm_hybrid`` = ``pswarm`` then refinements;
``cmaes_hybrid`` = ``cmaes`` then refinements. The
refinements' exact re-scorings come out of the same budget: the swarm gets
``budget - refine_starts * (refine_rounds + 1)``.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..optimizers import HistoryPoint, OptimizationResult
from .cmaes import run_cmaes
from .local import make_refiner, refinement_reserve
from .problem import BoxProblem
from .swarm import pattern_settings, swarm

#: particles closer than this fraction of the box (max norm) count as one start
DISTINCT_FRACTION = 0.02


def refine_swarm(
    problem: BoxProblem,
    result: OptimizationResult,
    settings,
    method: str,
    search_key: str = "pso_evaluations",
) -> OptimizationResult:
    """IPOPT from the best distinct feasible particles of a finished swarm (or candidates of a
    finished search); ``info[search_key]`` records the evaluations before the refinements."""
    ev = problem.evaluator
    refiner = make_refiner(ev, settings)
    start = problem.start_time if problem.start_time is not None else time.perf_counter()
    span = problem.span
    order = np.argsort(-result.swarm_quality)
    starts: list[tuple[np.ndarray, float]] = []
    for k in order:
        x, qk = result.swarm_x[k], float(result.swarm_quality[k])
        if qk < ev.floor:
            break  # the rest are infeasible
        if all(np.abs((x - y) / span).max() > DISTINCT_FRACTION for y, _ in starts):
            starts.append((x, qk))
        if len(starts) == settings.refine_starts:
            break
    best_x, best_q = result.x, result.quality
    history = list(result.history)
    evaluations = result.evaluations
    records = []
    status = result.status
    for x, qk in starts:
        try:
            out = refiner.refine(x)
        except KeyboardInterrupt:  # Ctrl-C / SIGTERM during IPOPT: keep the best so far
            status = "interrupted"
            break
        evaluations += out.exact_evaluations  # the start's re-scoring and one per round
        records.append(
            {
                "start_quality": qk,
                "final_quality": float(out.result.quality),
                "improved": out.improved,
                "ipopt_status": out.ipopt_status,
                "ipopt_iterations": out.ipopt_iterations,
                "steps": out.steps,
                "wall_time_s": out.wall_time_s,
            }
        )
        if out.result.quality > best_q:
            best_x, best_q = out.x, out.result.quality
        history.append(HistoryPoint(evaluations, time.perf_counter() - start, best_q))
    info = dict(result.info, **{search_key: result.evaluations}, refinements=records)
    return OptimizationResult(
        x=best_x,
        quality=best_q,
        evaluations=evaluations,
        wall_time_s=result.wall_time_s + sum(r["wall_time_s"] for r in records),
        status=status,
        history=history,
        method=method,
        info=info,
    )


def _then_refine(problem, settings, rng, method: str, **extra) -> OptimizationResult:
    make_refiner(problem.evaluator, settings)  # refuses now, before the swarm runs
    result = swarm(problem, settings, rng, problem.budget - refinement_reserve(settings), **extra)
    if result.status != "completed":
        return result
    return refine_swarm(problem, result, settings, method)


def hybrid(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """PSO, then IPOPT from the ``refine_starts`` best distinct feasible particles."""
    return _then_refine(problem, settings, rng, "hybrid")


def pswarm_hybrid(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """PSwarm, then IPOPT as in ``hybrid``."""
    return _then_refine(
        problem, settings, rng, "pswarm_hybrid", pattern_search=pattern_settings(settings)
    )


def cmaes_hybrid(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """CMA-ES (``cmaes``), then IPOPT from the ``refine_starts`` best distinct candidates it
    scored."""
    make_refiner(problem.evaluator, settings)  # refuses now, before the search runs
    budget = problem.budget - refinement_reserve(settings)
    seed_x = seed_q = None
    if problem.seeds is not None:  # the seed grasp is a start too (one evaluation of the budget)
        seed_x = np.asarray(problem.seeds[:1], float)
        seed_q = np.asarray(problem.objective(seed_x), float)
        budget -= 1
    result = run_cmaes(problem, settings, rng, budget, "cmaes_hybrid")
    if seed_x is not None:
        quality = np.concatenate([seed_q, result.swarm_quality])
        order = np.argsort(-quality, kind="stable")
        search_won = result.quality >= seed_q[0]
        result = replace(
            result,
            evaluations=result.evaluations + 1,
            swarm_x=np.vstack([seed_x, result.swarm_x])[order],
            swarm_quality=quality[order],
            x=result.x if search_won else seed_x[0],
            quality=result.quality if search_won else float(seed_q[0]),
        )
    if result.status != "completed":
        return result
    return refine_swarm(problem, result, settings, "cmaes_hybrid", "cmaes_evaluations")

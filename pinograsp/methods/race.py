"""``cmaes_race``: CMA-ES from several distinct seed grasps, the budget then given to the best.

A 10,000-evaluation CMA-ES run ends in the basin of its seed grasp (``docs/best_known.md``: the
spread across seeds is the basin, and IPOPT cannot leave it). This method draws
``optimizer.race_starts`` seed grasps (the run's own and more from the approach search, whose
evaluations count in the budget), runs a :class:`~pinograsp.methods.cmaes.CmaesSearch` from each
on an equal part of ``race_share`` of the budget left, and then advances the one with the best
grasp so far, with its adapted step size and covariance, to the end of the budget. Deterministic
under the run's seed.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..errors import PinograspError
from ..optimizers import HistoryPoint, OptimizationResult
from .cmaes import CmaesSearch
from .problem import BoxProblem


def cmaes_race(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """CMA-ES from ``race_starts`` seed grasps, then the best search to the end of the budget."""
    from ..seed import find_seed_grasp

    if problem.evaluator is None:
        raise PinograspError("cmaes_race needs the problem's grasp evaluator (its seed grasps)")
    started = time.perf_counter()
    t0 = problem.start_time if problem.start_time is not None else started
    state = {"evaluations": 0, "best_q": -np.inf, "best_x": None, "history": []}

    def counted(X: np.ndarray) -> np.ndarray:
        q = np.asarray(problem.objective(X), float)
        state["evaluations"] += len(X)
        k = int(np.argmax(q))
        if q[k] > state["best_q"]:
            state["best_q"], state["best_x"] = float(q[k]), np.array(X[k], float)
        state["history"].append(
            HistoryPoint(state["evaluations"], time.perf_counter() - t0, state["best_q"])
        )
        return q

    starts = [np.asarray(problem.seeds[0], float)] if problem.seeds is not None else []
    seed_evaluations = []
    status = "completed"
    searches: list[CmaesSearch] = []
    try:
        while len(starts) < settings.race_starts:
            found = find_seed_grasp(problem.evaluator, rng)
            seed_evaluations.append(found.evaluations)
            state["evaluations"] += found.evaluations  # they count in the budget
            starts.append(np.clip(found.x, problem.lower, problem.upper))
        left = problem.budget - state["evaluations"]
        if left < len(starts) * settings.swarm_size:
            raise PinograspError(
                f"cmaes_race: the seed grasps took {state['evaluations']} of the "
                f"{problem.budget} evaluations; too few are left for {len(starts)} searches"
            )
        inner = replace(problem, objective=counted, on_iteration=None)
        searches = [
            CmaesSearch(inner, settings, rng, left, "cmaes_race", start=x) for x in starts
        ]
        share = int(settings.race_share * left) // len(starts)
        for search in searches:
            search.advance(share)
        leader = max(range(len(searches)), key=lambda i: searches[i].best_q)
        used = sum(s.evaluations for s in searches)
        searches[leader].advance(searches[leader].evaluations + (left - used))
    except KeyboardInterrupt:
        status = "interrupted"
        leader = None
    best_x = state["best_x"] if state["best_x"] is not None else (starts[0] if starts else None)
    if best_x is None:
        raise PinograspError("cmaes_race stopped before it scored a candidate")
    return OptimizationResult(
        x=np.asarray(best_x, float),
        quality=float(state["best_q"]),
        evaluations=int(state["evaluations"]),
        wall_time_s=time.perf_counter() - started,
        status=status,
        history=list(state["history"]),
        method="cmaes_race",
        info={
            "starts": len(starts),
            "seed_evaluations": seed_evaluations,
            "first_phase_best": [float(s.best_q) for s in searches],
            "leader": leader,
            "search_evaluations": [int(s.evaluations) for s in searches],
        },
    )

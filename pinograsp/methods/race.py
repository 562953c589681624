"""Races of CMA-ES searches from distinct starts, the rest of the budget then given to the best.

A 10,000-evaluation CMA-ES run ends in the basin of its seed grasp (``docs/best_known.md``: the
spread across seeds is the basin, and IPOPT cannot leave it).

``cmaes_race`` draws ``optimizer.race_starts`` seed grasps (the run's own and more from the
approach search, whose evaluations count in the budget), runs a
:class:`~pinograsp.methods.cmaes.CmaesSearch` from each on an equal part of ``race_share`` of the
budget left, and then advances the one with the best grasp so far, with its adapted step size and
covariance, to the end of the budget.

:func:`rival_race` is ``cmaes`` with a rival start (``seed_grasp.rival``: the contacts-first
start the other rule chooses; or ``seed_grasp.rival_sets``: the best-scored candidates of other
contact sets): the search from the run's seeds (its alternatives and fallback kept) and the
search from each rival get an equal part of ``race_share`` of the budget, and the best then the
rest. Both deterministic under the run's seed.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..errors import PinograspError
from ..optimizers import HistoryPoint, OptimizationResult
from .cmaes import CmaesSearch
from .problem import BoxProblem


class CountedObjective:
    """``problem.objective`` counted across the searches of a race: the evaluations, the best
    candidate and the history (times from ``t0``, ``time.perf_counter()``)."""

    def __init__(self, problem: BoxProblem, t0: float):
        self.objective, self.t0 = problem.objective, t0
        self.evaluations, self.best_q, self.best_x = 0, -np.inf, None
        self.history: list[HistoryPoint] = []

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """Candidates (N, n) -> their scores (N,), N evaluations counted."""
        q = np.asarray(self.objective(X), float)
        self.evaluations += len(X)
        k = int(np.argmax(q))
        if q[k] > self.best_q:
            self.best_q, self.best_x = float(q[k]), np.array(X[k], float)
        self.history.append(
            HistoryPoint(self.evaluations, time.perf_counter() - self.t0, self.best_q)
        )
        return q


def race(searches: list[CmaesSearch], share: int, left: int, first_phase: list) -> int:
    """Advance each search to ``share`` evaluations (its best then appended to
    ``first_phase``, so an interrupt keeps what was reached), then the one with the best grasp
    (the first on a tie) until the searches have spent ``left`` in all; the leader's index."""
    for search in searches:
        search.advance(share)
        first_phase.append(float(search.best_q))
    leader = max(range(len(searches)), key=lambda i: searches[i].best_q)
    used = sum(s.evaluations for s in searches)
    searches[leader].advance(searches[leader].evaluations + (left - used))
    return leader


def cmaes_race(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """CMA-ES from ``race_starts`` seed grasps, then the best search to the end of the budget."""
    from ..seed import find_seed_grasp

    if problem.evaluator is None:
        raise PinograspError("cmaes_race needs the problem's grasp evaluator (its seed grasps)")
    started = time.perf_counter()
    t0 = problem.start_time if problem.start_time is not None else started
    counted = CountedObjective(problem, t0)

    starts = [np.asarray(problem.seeds[0], float)] if problem.seeds is not None else []
    seed_evaluations = []
    status = "completed"
    searches: list[CmaesSearch] = []
    first_phase: list[float] = []
    try:
        while len(starts) < settings.race_starts:
            found = find_seed_grasp(problem.evaluator, rng)
            seed_evaluations.append(found.evaluations)
            counted.evaluations += found.evaluations  # they count in the budget
            starts.append(np.clip(found.x, problem.lower, problem.upper))
        left = problem.budget - counted.evaluations
        if left < len(starts) * settings.swarm_size:
            raise PinograspError(
                f"cmaes_race: the seed grasps took {counted.evaluations} of the "
                f"{problem.budget} evaluations; too few are left for {len(starts)} searches"
            )
        inner = replace(problem, objective=counted, on_iteration=None)
        searches = [
            CmaesSearch(inner, settings, rng, left, "cmaes_race", start=x) for x in starts
        ]
        leader = race(searches, int(settings.race_share * left) // len(starts), left, first_phase)
    except KeyboardInterrupt:
        status = "interrupted"
        leader = None
    best_x = counted.best_x if counted.best_x is not None else (starts[0] if starts else None)
    if best_x is None:
        raise PinograspError("cmaes_race stopped before it scored a candidate")
    return OptimizationResult(
        x=np.asarray(best_x, float),
        quality=float(counted.best_q),
        evaluations=int(counted.evaluations),
        wall_time_s=time.perf_counter() - started,
        status=status,
        history=list(counted.history),
        method="cmaes_race",
        info={
            "starts": len(starts),
            "seed_evaluations": seed_evaluations,
            "first_phase_best": first_phase,
            "leader": leader,
            "search_evaluations": [int(s.evaluations) for s in searches],
        },
    )


def rival_race(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """``cmaes`` from the problem's seeds raced against ``cmaes`` from each of
    ``problem.rival``'s starts ((n,): one rival; (k, n): k).

    Each of the 1 + k searches gets ``int(race_share * budget) // (1 + k)`` evaluations (the
    seeds' search first, its fallbacks as in a plain ``cmaes`` run; then each rival's in order,
    without fallbacks, its palm repaired first as any infeasible start's); the one with the best
    grasp then (the first on a tie) goes on, its step size and covariance kept, to the end of
    the budget. The result is the leader's (its kept candidates, restarts, repairs) with the
    race's evaluations, history and best, and ``info["race"]``: each search's best after its
    share, its evaluations, and the leader (0: the seeds', i: the i-th rival's; None if
    interrupted before the race ended).
    """
    if problem.rival is None:
        raise PinograspError("rival_race needs a problem with a rival start")
    started = time.perf_counter()
    t0 = problem.start_time if problem.start_time is not None else started
    counted = CountedObjective(problem, t0)

    def report(_partial: OptimizationResult) -> None:  # the race so far, not one search's
        problem.on_iteration(
            OptimizationResult(
                x=np.asarray(counted.best_x, float), quality=counted.best_q,
                evaluations=counted.evaluations, wall_time_s=time.perf_counter() - started,
                status="running", history=list(counted.history), method="cmaes",
            )
        )

    inner = replace(
        problem, objective=counted, on_iteration=None if problem.on_iteration is None else report
    )
    rivals = np.atleast_2d(np.asarray(problem.rival, float))
    searches = [CmaesSearch(inner, settings, rng, problem.budget, "cmaes")] + [
        CmaesSearch(inner, settings, rng, problem.budget, "cmaes", start=rival)
        for rival in rivals
    ]
    share = int(settings.race_share * problem.budget) // len(searches)
    first_phase, leader, status = [], None, "completed"
    try:
        leader = race(searches, share, problem.budget, first_phase)
    except KeyboardInterrupt:
        status = "interrupted"
    ahead = searches[leader] if leader is not None else max(searches, key=lambda s: s.best_q)
    result = ahead.snapshot()
    if counted.best_x is not None:
        result.x, result.quality = counted.best_x.copy(), float(counted.best_q)
    result.evaluations = int(counted.evaluations)
    result.history = list(counted.history)
    result.status = status
    result.wall_time_s = time.perf_counter() - started
    result.info["race"] = {
        "first_phase_best": first_phase,
        "search_evaluations": [int(s.evaluations) for s in searches],
        "leader": leader,
    }
    return result

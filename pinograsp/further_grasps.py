"""Further distinct grasps for ``output.grasps``, searched from the seed stage's other candidates.

A run's search keeps the best distinct feasible grasps it evaluated
(:class:`~pinograsp.archive.DistinctArchive`), but the default's small first step keeps it around
one grasp: seed 0 of ``configs/default.yaml`` on the box, asked for four grasps, kept one before
this module (``docs/best_known.md``, "Session 23"). When the archive holds fewer than
``output.grasps``, each missing grasp is searched here: the run's search method, on
``output.grasp_search`` exact evaluations of its own (palm polish off), from the next of the
contacts-first seed stage's other candidates (one per contact set and finger assignment other
than the start's, best-scored first: :attr:`pinograsp.seed.SeedResult.pool`). A search's best
grasp is kept when it is feasible and distinct from every grasp kept before it (the archive's
threshold); otherwise the next candidate is tried, until ``k`` are kept, the candidates run out,
or twice as many searches as grasps were missing have run (:data:`TRIES_PER_GRASP`: a seed stage
whose other candidates are far from feasible does not spend ``grasp_search`` evaluations on
every one of them). A candidate within the threshold of a grasp already kept is passed over
without a search. The run's own search, budget and final grasp do not change: these searches
start after it, with random generators of their own (deterministic under the run's seed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .archive import distinct
from .evaluation import EvaluationResult
from .methods import BoxProblem, run_method

#: searches at most per missing grasp
TRIES_PER_GRASP = 2


@dataclass(frozen=True)
class SearchedGrasp:
    """One further grasp.

    Attributes:
        x: (n,) its candidate vector.
        result: its exact evaluation (feasible).
        start: the index of the pool candidate its search started from.
        evaluations: the exact evaluations its search spent.
    """

    x: np.ndarray
    result: EvaluationResult
    start: int
    evaluations: int


@dataclass(frozen=True)
class FurtherGrasps:
    """:func:`searched_grasps`' result.

    Attributes:
        grasps: the grasps kept, in the order found.
        searches: the searches run (kept or not).
        evaluations: the exact evaluations of all of them.
    """

    grasps: list[SearchedGrasp]
    searches: int
    evaluations: int


def searched_grasps(
    evaluator,
    optimizer,
    pool: np.ndarray | None,
    kept: list[np.ndarray],
    k: int,
    budget: int,
    seed: int,
    threshold: float,
) -> FurtherGrasps:
    """The further grasps (module docstring) that bring ``kept`` (the grasps already kept, (n,)
    each) to ``k``, with the searches and evaluations they took.

    Args:
        evaluator: the run's evaluator (:class:`~pinograsp.evaluation.GraspEvaluator`).
        optimizer: the run's ``optimizer`` settings.
        pool: (m, n) the starts, in order (None: none).
        kept: the grasps kept so far.
        k: how many grasps the run keeps in all.
        budget: exact evaluations of each search.
        seed: the run's seed; the search from pool row i draws from
            ``numpy.random.default_rng([seed, 1, i])``.
        threshold: distinct means more than this fraction of the box apart in some coordinate.
    """
    if pool is None or budget <= 0 or len(kept) >= k:
        return FurtherGrasps([], 0, 0)
    settings = optimizer.model_copy(update={"max_evaluations": int(budget), "palm_polish": 0})
    span = evaluator.upper - evaluator.lower
    kept = [np.asarray(x, float) for x in kept]
    out: list[SearchedGrasp] = []
    searches = evaluations = 0
    tries = TRIES_PER_GRASP * (k - len(kept))
    for i, start in enumerate(np.asarray(pool, float)):
        if len(kept) >= k or tries == 0:
            break
        if not distinct(start, kept, span, threshold):
            continue  # it would search the neighbourhood of a grasp already kept
        tries -= 1
        problem = BoxProblem(
            evaluator.lower,
            evaluator.upper,
            lambda X: evaluator.evaluate_batch(X).quality,
            budget=int(budget),
            seeds=start[None],
            label=f"further grasp {len(kept) + 1}",
            evaluator=evaluator,
        )
        result = run_method(problem, settings, np.random.default_rng([int(seed), 1, i]))
        searches, evaluations = searches + 1, evaluations + int(result.evaluations)
        x = np.asarray(result.x, float)
        grasp = evaluator.evaluate(x)
        if grasp.feasible and distinct(x, kept, span, threshold):
            kept.append(x)
            out.append(SearchedGrasp(x, grasp, i, int(result.evaluations)))
    return FurtherGrasps(out, searches, evaluations)

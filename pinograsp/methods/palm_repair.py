"""The palm alone, first: an infeasible start's palm pose searched until the grasp is feasible.

The contacts-first start (:mod:`pinograsp.contacts_first`) fits a palm pose to the best hand-free
contact sets with a cheap proxy of the checks, so its best candidate is often infeasible by a
millimetre or two (a fingertip short of its contact, a distal link in the object: 12 of the 20
box starts and 15 of the 20 duck starts of the session-14 default). A search that moves contacts
and palm together repairs most of them, but the contacts it gives up on the way take epsilon with
them (box seed 105: a start whose contacts have epsilon 0.287 ended at Q 0.222 after a fallback).
Searching the palm pose alone first keeps the contacts, and so their epsilon: on the same 27
infeasible starts, a CMA-ES on the palm alone made 16 feasible within 1,100 evaluations, most
within 600 (``docs/best_known.md``, "Session 15").

:func:`repair_palm`: the start is scored first; if it is infeasible, CMA-ES (``cma``) on the last
six entries of the search point (the palm, in the search's own [0, 1] coordinates) from a step of
:data:`REPAIR_SIGMA`, restarted from the best point when ``cma`` converges, until a generation
holds a feasible candidate or the budget is spent. The best point found (feasible or the least
infeasible) is where the full search starts.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np

#: the repair's first step (a fraction of the palm's unit box) and population
REPAIR_SIGMA = 0.05
REPAIR_POPSIZE = 12
#: the entries of the search point that are the palm pose (position or offset, rotation)
PALM = slice(-6, None)


def repair_palm(
    score: Callable[[np.ndarray], np.ndarray],
    u: np.ndarray,
    budget: int,
    floor: float,
    rng: np.random.Generator,
) -> tuple[np.ndarray, float, int]:
    """Search the palm entries of the search point ``u`` until a candidate is feasible.

    Args:
        score: search points (N, n) in [0, 1]^n -> scores (N,); every point counts against the
            run's budget (the caller keeps the best and the history).
        u: (n,) the start's search point.
        budget: the most evaluations the repair may spend (the start's own included).
        floor: the least score of a feasible candidate (the evaluator's ``floor``).
        rng: seeds ``cma`` at every (re)start; not drawn from when the start is feasible.

    Returns:
        (the best point (n,), its score, evaluations spent); the point is ``u`` itself when
        nothing scored better.
    """
    import cma

    best_u = np.clip(np.asarray(u, float), 0.0, 1.0)
    if budget <= 0:
        return best_u, -np.inf, 0
    best_q = float(score(best_u[None])[0])
    spent = 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cma's notes on flat fitness
        while best_q < floor and spent < budget:  # a converged run starts again from the best
            options = {"bounds": [0.0, 1.0], "popsize": REPAIR_POPSIZE, "verbose": -9,
                       "maxfevals": budget - spent, "seed": int(rng.integers(1, 2**31 - 1))}
            es = cma.CMAEvolutionStrategy(best_u[PALM], REPAIR_SIGMA, options)
            while best_q < floor and spent < budget and not es.stop():
                palms = np.clip(np.array(es.ask()), 0.0, 1.0)[: budget - spent]
                U = np.tile(best_u, (len(palms), 1))
                U[:, PALM] = palms
                q = np.asarray(score(U), float)
                spent += len(U)
                k = int(np.argmax(q))
                if q[k] > best_q:
                    best_q, best_u = float(q[k]), U[k].copy()
                if len(U) == es.popsize:
                    es.tell(list(palms), list(-q))
    return best_u, best_q, spent

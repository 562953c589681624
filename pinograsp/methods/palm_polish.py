"""The palm alone: a short CMA-ES on the palm pose of the best grasp, its contacts kept.

Q is the contacts' epsilon plus a small conditioning term (``docs/objectives.md``); epsilon
depends on the contacts alone, the hand Jacobian's condition number n_c on the palm pose the
contacts are reached from. A search that moves contacts and palm together with a small step
polishes epsilon and leaves n_c wherever its start put it: of the 20 box finals of the session-14
default, five had n_c 13-32 where others reach 4-7. ``optimizer.palm_polish`` evaluations at the
end of a ``cmaes`` run search the palm pose of the best grasp found (the candidate vector's last
six entries, in the box's own units) with its contacts fixed: epsilon stays, every check is the
full evaluator's, and only a better Q replaces the best grasp. Off by default: on the default
configuration, 1,500 of the 10,000 evaluations given to it changed nothing that 20 seeds can show
(``docs/best_known.md``, "Session 14"); a configuration that weighs n_c more
(``objective.isotropy_weight``) is where it can matter.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..optimizers import HistoryPoint

#: the polish's first step, a fraction of the palm's box, and its population
POLISH_SIGMA = 0.01
POLISH_POPSIZE = 16


def palm_polish(problem, x: np.ndarray, quality: float, evaluations: int,
                rng: np.random.Generator, start: int, t0: float):
    """CMA-ES (``cma``) on the palm pose of ``x`` for ``evaluations`` of ``problem.objective``.

    Args:
        problem: the box problem (its objective counts every candidate).
        x: (n,) the best grasp so far; quality: its score.
        evaluations: the polish's budget (the last generation cut to it).
        rng: seeds ``cma``.
        start: evaluations spent before the polish (for the history).
        t0: ``time.perf_counter()`` the history's times count from.

    Returns:
        (best x, its quality, evaluations spent, history points, interrupted): a Ctrl-C or
        SIGTERM ends the polish with what it found so far.
    """
    lower, upper = problem.lower[-6:], problem.upper[-6:]
    span = upper - lower
    state = {"best_x": np.array(x, float), "best_q": float(quality), "spent": 0, "history": []}
    interrupted = False
    try:
        _polish(problem, x, lower, span, evaluations, rng, start, t0, state)
    except KeyboardInterrupt:
        interrupted = True
    return state["best_x"], state["best_q"], state["spent"], state["history"], interrupted


def _polish(problem, x, lower, span, evaluations, rng, start, t0, state) -> None:
    """The polish's generations (restarted from the best palm when ``cma`` converges), its
    progress kept in ``state``."""
    import cma

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cma's notes on flat fitness
        while state["spent"] < evaluations:  # a converged run starts again from the best palm
            u0 = np.clip((state["best_x"][-6:] - lower) / span, 0.0, 1.0)
            options = {"bounds": [0.0, 1.0], "popsize": POLISH_POPSIZE, "verbose": -9,
                       "maxfevals": evaluations - state["spent"],
                       "seed": int(rng.integers(1, 2**31 - 1))}
            es = cma.CMAEvolutionStrategy(u0, POLISH_SIGMA, options)
            while state["spent"] < evaluations and not es.stop():
                U = np.array(es.ask())[: evaluations - state["spent"]]
                X = np.tile(x, (len(U), 1))
                X[:, -6:] = lower + np.clip(U, 0.0, 1.0) * span
                q = np.asarray(problem.objective(X), float)
                state["spent"] += len(U)
                k = int(np.argmax(q))
                if q[k] > state["best_q"]:
                    state["best_q"], state["best_x"] = float(q[k]), X[k].copy()
                state["history"].append(HistoryPoint(
                    start + state["spent"], time.perf_counter() - t0, state["best_q"]))
                if len(U) == es.popsize:
                    es.tell(list(U), list(-q))

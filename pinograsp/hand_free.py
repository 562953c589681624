"""The contacts alone: contact sets with a large epsilon, searched without the hand.

Q (``docs/objectives.md``) is the contacts' epsilon plus a small conditioning term, and epsilon
depends on the contacts only. The hand decides which contact sets are reachable, not how good
they are, so the best contact sets can be searched first, in the chart's coordinates alone, at
a fraction of an exact evaluation's cost (no IK, no collision check, no squeeze): on the paper's
parallelepiped the best hand-free sets (epsilon 0.29-0.31) put the contacts at the corners of two
opposite faces, where the best grasp known (epsilon 0.305) has them (``docs/best_known.md``).

:func:`best_contact_sets`: ``samples`` contact sets drawn uniformly by area on the surface; the
``climbs`` with the largest epsilon each climbed briefly by CMA-ES (``cma``) in the chart's box,
and the ``sets`` best of those climbed again for ``evaluations`` hand-free evaluations from a small
step (epsilon's maxima are sharp: from the best-known box grasp's own contacts, a climb with a
step of 0.02 of the box finds nothing within 0.08 of their epsilon); the results sorted by
epsilon. On the paper's objects, with the run's defaults (``pinograsp.seed.SEED_DEFAULTS``), the
best set reaches epsilon 0.29-0.30 (box) and 0.20-0.21 (duck) where session 13's single climbs of
the 4 best samples reached 0.27-0.28 and 0.18-0.20 (four seeds each). Epsilon is the run's: its
contact model, its torque scale, its solver and force-closure rule
(:meth:`~pinograsp.evaluation.GraspEvaluator.force_closure_epsilons`); 0 without force closure.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .evaluation import GraspEvaluator


@dataclass(frozen=True)
class ContactSet:
    """A hand-free contact set.

    Attributes:
        epsilon: its Ferrari-Canny epsilon (the run's torque scale).
        coords: (F, dim) chart coordinates, one row per contact (not yet assigned to fingers).
        points, normals: (F, 3) [m] the surface points and outward normals (object frame).
    """

    epsilon: float
    coords: np.ndarray
    points: np.ndarray
    normals: np.ndarray


def hand_free_epsilons(evaluator: GraspEvaluator, C: np.ndarray) -> np.ndarray:
    """Epsilon (N,) of contact sets given as chart coordinates C (N, F·dim); 0 without force
    closure (a chart maps no coordinates onto a face it removes)."""
    C = np.atleast_2d(np.asarray(C, float))
    n, F = len(C), evaluator.n_fingers
    surface = evaluator.chart.map(C.reshape(n * F, evaluator.dim))
    W = evaluator.contact_model.wrenches(
        surface.points, surface.normals, evaluator.torque_scale
    ).reshape(n, -1, 6)
    eps, _ = evaluator.force_closure_epsilons(W)
    return eps


def best_contact_sets(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    sets: int = 4,
    samples: int = 200,
    evaluations: int = 2500,
    popsize: int = 16,
    sigma: float = 0.1,
    climbs: int = 0,
    climb_evaluations: int = 600,
    climb_sigma: float = 0.03,
) -> list[ContactSet]:
    """The best hand-free contact sets (module docstring), largest epsilon first.

    Args:
        evaluator: the run's evaluator (object, chart, contact model, torque scale).
        rng: the random generator (samples, and ``cma``'s seeds).
        sets: contact sets climbed last (and returned).
        samples: random contact sets drawn to start from.
        evaluations: hand-free evaluations of each of the last climbs.
        popsize, sigma: CMA-ES's population and first step (a fraction of the chart's box) of
            the last climbs.
        climbs: 0: the ``sets`` best samples are the last climbs' starts; else the ``climbs``
            best samples are first climbed for ``climb_evaluations`` each (population 10, first
            step ``climb_sigma``), and the ``sets`` best of those are climbed again (a polish
            with a small ``sigma``: the epsilon's maxima are sharp, on edges and corners).
    """
    from .seed import surface_samples

    F, dim = evaluator.n_fingers, evaluator.dim

    drawn = surface_samples(evaluator, rng, samples * F)  # fewer where a chart removes a face
    starts = drawn[: len(drawn) // F * F].reshape(-1, F * dim)
    eps = hand_free_epsilons(evaluator, starts)
    if climbs > 0:
        climbed = [
            _climb(evaluator, starts[k], float(eps[k]), rng, climb_evaluations, 10, climb_sigma)
            for k in np.argsort(-eps, kind="stable")[:climbs]
        ]
        starts = np.stack([c for c, _ in climbed])
        eps = np.array([e for _, e in climbed])
    found = []
    for k in np.argsort(-eps, kind="stable")[:sets]:
        best_c, best_e = _climb(evaluator, starts[k], float(eps[k]), rng, evaluations, popsize,
                                sigma)
        surface = evaluator.chart.map(best_c.reshape(F, dim))
        found.append(ContactSet(best_e, best_c.reshape(F, dim), surface.points, surface.normals))
    return sorted(found, key=lambda s: -s.epsilon)


def _climb(evaluator, start, start_epsilon, rng, evaluations, popsize, sigma):
    """CMA-ES (``cma``, in the chart's box) from ``start`` (F·dim,) on the hand-free epsilon for
    ``evaluations``: the best coordinates and epsilon seen (the start's if nothing is better)."""
    import cma

    F, dim = evaluator.n_fingers, evaluator.dim
    lower, upper = evaluator.lower[: F * dim], evaluator.upper[: F * dim]
    options = {
        "bounds": [lower, upper], "popsize": popsize, "verbose": -9, "maxfevals": evaluations,
        "seed": int(rng.integers(1, 2**31 - 1)),
    }
    best_c, best_e = start, start_epsilon
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cma's notes on flat fitness and restarts
        es = cma.CMAEvolutionStrategy(start, sigma * float(np.mean(upper - lower)), options)
        while not es.stop():
            X = np.array(es.ask())
            e = hand_free_epsilons(evaluator, X)
            es.tell(X, (-e).tolist())
            i = int(np.argmax(e))
            if e[i] > best_e:
                best_c, best_e = X[i], float(e[i])
    return best_c, best_e

"""The contacts alone: contact sets with a large epsilon, searched without the hand.

Q (``docs/objectives.md``) is the contacts' epsilon plus a small conditioning term, and epsilon
depends on the contacts only. The hand decides which contact sets are reachable, not how good
they are, so the best contact sets can be searched first, in the chart's coordinates alone, at
a fraction of an exact evaluation's cost (no IK, no collision check, no squeeze): on the paper's
parallelepiped the best hand-free sets (epsilon 0.29-0.31) put the contacts at the corners of two
opposite faces, where the best grasp known (epsilon 0.305) has them (``docs/best_known.md``).

:func:`best_contact_sets`: ``samples`` contact sets drawn uniformly by area on the surface; the
``climbs`` with the largest epsilon each climbed briefly by CMA-ES (``cma``) in the chart's box,
and the ``sets`` best of those (or the ``polished`` best, of which the ``sets`` best are kept)
climbed again for ``evaluations`` hand-free evaluations from a small
step (epsilon's maxima are sharp: from session 13's best-known box grasp's contacts, a climb
with a step of 0.02 of the box finds nothing within 0.08 of their epsilon); the results sorted by
epsilon. ``configs/default.yaml`` polishes 16 of 64 brief climbs (since session 20: duck 0.22-0.23
where 4 of 16 reached 0.21, seeds 100-102, ``docs/best_known.md``). On the paper's objects, with the run's defaults (``pinograsp.seed.SEED_DEFAULTS``), the
best set reaches epsilon 0.29-0.30 (box) and 0.20-0.21 (duck) where session 13's single climbs of
the 4 best samples reached 0.27-0.28 and 0.19-0.20 (seeds 0-3, ``tools/hand_free_search.py``). Epsilon is the run's: its
contact model, its torque scale, its solver and force-closure rule
(:meth:`~pinograsp.evaluation.GraspEvaluator.force_closure_epsilons`); 0 without force closure.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .evaluation import GraspEvaluator
from .seed import SEED_DEFAULTS, surface_samples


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


def contact_set_at(evaluator: GraspEvaluator, coords: np.ndarray, epsilon: float) -> ContactSet:
    """The contact set of chart coordinates ``coords`` (F·dim,) or (F, dim) whose epsilon is
    ``epsilon``: its surface points and normals from the chart."""
    coords = np.asarray(coords, float).reshape(evaluator.n_fingers, evaluator.dim)
    surface = evaluator.chart.map(coords)
    return ContactSet(float(epsilon), coords, surface.points, surface.normals)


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
    sets: int = SEED_DEFAULTS["contact_sets"],
    samples: int = SEED_DEFAULTS["hand_free_samples"],
    evaluations: int = SEED_DEFAULTS["hand_free_evaluations"],
    popsize: int = 16,
    sigma: float = SEED_DEFAULTS["hand_free_sigma"],
    climbs: int = SEED_DEFAULTS["hand_free_climbs"],
    climb_evaluations: int = SEED_DEFAULTS["hand_free_climb_evaluations"],
    climb_sigma: float = 0.03,
    patches: float | None = None,
    polished: int | None = None,
) -> list[ContactSet]:
    """The best hand-free contact sets (module docstring), largest epsilon first; the defaults
    are the run's (:data:`pinograsp.seed.SEED_DEFAULTS`).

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
        patches: [deg] the last climbs keep each contact on the smooth patch it starts on
            (:class:`~pinograsp.surface_patches.PatchKeeper`: a step across an edge sharper than
            this puts the contact on the edge); None: contacts move freely.
        polished: the last climbs start from this many (the best brief climbs, or samples),
            and the ``sets`` best of them are returned (None: ``sets``): a brief climb's
            epsilon ranks poorly what its polish reaches (on the duck the best of 64 polished
            came from the 4th to 24th brief climb, ``docs/best_known.md``, "Session 20").
    """
    F, dim = evaluator.n_fingers, evaluator.dim
    drawn = surface_samples(evaluator, rng, samples * F)  # fewer where a chart removes a face
    starts = drawn[: len(drawn) // F * F].reshape(-1, F * dim)
    eps = hand_free_epsilons(evaluator, starts)
    if climbs > 0:
        first = np.argsort(-eps, kind="stable")[:climbs]
        starts, eps = climb_contact_sets(evaluator, starts[first], eps[first], rng,
                                         climb_evaluations, 10, climb_sigma)
    last = np.argsort(-eps, kind="stable")[: max(sets, polished or sets)]
    coords, eps = climb_contact_sets(evaluator, starts[last], eps[last], rng, evaluations,
                                     popsize, sigma, patches)
    found = [contact_set_at(evaluator, c, e) for c, e in zip(coords, eps, strict=True)]
    return sorted(found, key=lambda s: -s.epsilon)[:sets]


def climb_contact_sets(
    evaluator: GraspEvaluator,
    starts: np.ndarray,
    start_epsilons: np.ndarray,
    rng: np.random.Generator,
    evaluations: int,
    popsize: int,
    sigma: float,
    patches: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """CMA-ES (``cma``, in the chart's box) from each start (k, F·dim) on the hand-free epsilon,
    ``evaluations`` each, population ``popsize``, first step ``sigma`` (a fraction of the mean
    width of the chart's box): the best coordinates (k, F·dim) and epsilons (k,) each climb saw
    (its start's, ``start_epsilons``, if nothing was better). The climbs are independent (one ``cma`` seed each, drawn from
    ``rng`` in order) but step in lockstep, their generations scored in one batch: a batch of 160
    sets costs about a quarter of ten batches of 16 (``docs/performance.md``, session 14).
    ``patches`` [deg]: each climb keeps its contacts on the smooth patches its start's are on
    (:class:`~pinograsp.surface_patches.PatchKeeper`; ``cma`` is told the asked points, scored
    where the keeper put them, and the best coordinates are the kept ones). With the run's
    helper processes (:meth:`~pinograsp.evaluation.GraspEvaluator.share`) the climbs are split
    between the processes, each part in lockstep: a climb's result depends on its start and seed
    alone, so the results are the same."""
    starts = np.array(starts, float)
    start_epsilons = np.array(start_epsilons, float)
    if len(starts) == 0:
        return starts, start_epsilons
    seeds = np.array([int(rng.integers(1, 2**31 - 1)) for _ in range(len(starts))], dtype=np.int64)
    parts = [idx for idx in np.array_split(np.arange(len(starts)), evaluator.sharing_processes())
             if len(idx)]
    jobs = [ClimbJob(starts[idx], start_epsilons[idx], seeds[idx], evaluations, popsize, sigma,
                     patches) for idx in parts]
    results = evaluator.share("hand_free_climbs", jobs)
    return (np.concatenate([c for c, _ in results]), np.concatenate([e for _, e in results]))


@dataclass(frozen=True)
class ClimbJob:
    """Hand-free climbs that step in lockstep (:func:`climbs_of_job`), one ``cma`` seed each:
    starts (k, F·dim), their epsilons (k,), seeds (k,); the rest as
    :func:`climb_contact_sets`."""

    starts: np.ndarray
    start_epsilons: np.ndarray
    seeds: np.ndarray
    evaluations: int
    popsize: int
    sigma: float
    patches: float | None


def climbs_of_job(evaluator: GraspEvaluator, job: ClimbJob) -> tuple[np.ndarray, np.ndarray]:
    """The climbs of ``job`` (:func:`climb_contact_sets`): the best coordinates (k, F·dim) and
    epsilons (k,) each saw."""
    import cma

    F, dim = evaluator.n_fingers, evaluator.dim
    lower, upper = evaluator.lower[: F * dim], evaluator.upper[: F * dim]
    best_c = np.array(job.starts, float)
    best_e = np.array(job.start_epsilons, float)
    searches, streams, keepers = [], [], []
    if job.patches is not None:
        from .surface_patches import PatchKeeper, smooth_patches

        labels = smooth_patches(evaluator.object, job.patches)
        keepers = [PatchKeeper(evaluator, start, job.patches, labels) for start in best_c]
    outside = np.random.get_state()  # noqa: NPY002 (cma's generator, restored below)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cma's notes on flat fitness and restarts
        for start, seed in zip(best_c, job.seeds, strict=True):
            options = {
                "bounds": [lower, upper], "popsize": job.popsize, "verbose": -9,
                "maxfevals": job.evaluations, "seed": int(seed),
            }
            searches.append(
                cma.CMAEvolutionStrategy(start, job.sigma * float(np.mean(upper - lower)), options)
            )
            # cma samples from numpy's global generator: each climb keeps its own state
            streams.append(np.random.get_state())  # noqa: NPY002

        def step(i, act):  # one call of climb i, on its own random stream
            np.random.set_state(streams[i])  # noqa: NPY002
            out = act(searches[i])
            streams[i] = np.random.get_state()  # noqa: NPY002
            return out

        active = [i for i, es in enumerate(searches) if not es.stop()]
        while active:
            asked = [np.array(step(i, lambda es: es.ask())) for i in active]
            scored = [keepers[i](X) for i, X in zip(active, asked, strict=True)] if keepers \
                else asked
            e_all = hand_free_epsilons(evaluator, np.vstack(scored))
            at = 0
            for i, X, C in zip(active, asked, scored, strict=True):
                e = e_all[at: at + len(X)]
                at += len(X)
                step(i, lambda es, X=X, e=e: es.tell(X, (-e).tolist()))
                k = int(np.argmax(e))
                if e[k] > best_e[i]:
                    best_c[i], best_e[i] = C[k], float(e[k])
            active = [i for i in active if not searches[i].stop()]
    np.random.set_state(outside)  # noqa: NPY002
    return best_c, best_e

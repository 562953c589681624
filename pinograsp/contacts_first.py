"""The contacts-first start: the best hand-free contacts, then a hand placed to reach them.

The approach and census starts (:mod:`pinograsp.seed`, :mod:`pinograsp.census`) choose a palm
pose and take the contacts it gives; a search from there keeps the grasp's topology (which finger
presses on which side), and on the paper's parallelepiped none of 60 approach starts had the
topology of the best grasps known (``docs/best_known.md``). This start goes the other way:

1. the ``sets`` best hand-free contact sets (:func:`pinograsp.hand_free.best_contact_sets`:
   epsilon of the contacts alone, the run's torque scale);
2. for each, every assignment of the contacts to the fingers (F! of them, at most
   :data:`MAX_ASSIGNMENTS` drawn at random beyond that) gets a palm pose fitted for reach alone
   (:meth:`pinograsp.palm_fit.PalmFitter.screen`: the least over ``screen_rotations`` random
   rotations); the
   ``assignments`` best are fitted again with the links kept out of the object and apart (two
   climbs: from the screening's rotation and from a random one). With ``prefits``, the
   ``prefits`` best-screened assignments are first fitted briefly (one climb of
   ``prefit_evaluations`` with the links, from the screening's rotation) and the
   ``assignments`` of least brief-fit cost are the ones fitted again, from where the brief fit
   ended: the screen (reach alone, at offset 0) ranked the assignment that puts the box's
   best-known contact arrangement within reach 10th of 120 (seed 104, ``docs/best_known.md``,
   "Session 17"). With ``mirrors`` (``seed_grasp.fit_mirrors``) the set's best mirror image
   through a principal plane of the object (:mod:`pinograsp.mirrors`, where it keeps the set's
   epsilon) is screened too, and the (set or image, assignment) pairs compete for the brief
   fits and fits: a right hand reaches a set and its image differently (``docs/best_known.md``,
   "Session 19");
3. the resulting ``sets`` × ``pulls`` × ``assignments`` candidates (each set as found and pulled
   in, :func:`pulled`) are returned ordered by their fit's cost
   for the full evaluator to score (:func:`pinograsp.seed.contacts_first_seed_grasp`).

No step costs an exact evaluation; the hand-free epsilons and fit costs are cheap (no collision
checks beyond the link samples, no squeeze), but there are many of them: about 19 s (the box,
seed 0) on one core with the defaults since session 14, for the DLR/HIT II
(``docs/performance.md``). The fits need the hand's closed-form
IK (a hand with numeric IK is refused with a clear error). ``docs/evaluation.md`` ("Seed
grasps") has the defaults.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .errors import PinograspError
from .evaluation import GraspEvaluator
from .hand_free import ContactSet, best_contact_sets
from .mirrors import climbed_mirror_image, mirror_images
from .palm_fit import FitJob, PalmFitter, fit_draws, palm_fitter
from .seed import FIT_SETTINGS, HAND_FREE_SETTINGS, SEED_DEFAULTS
from .spatial import PalmPose

#: the most finger assignments screened per contact set (beyond F!, a random sample)
MAX_ASSIGNMENTS = 720


@dataclass(frozen=True)
class ContactsFirstCandidate:
    """One candidate of the contacts-first start.

    Attributes:
        x: (n,) the candidate vector (inside the evaluator's box).
        epsilon: its contact set's hand-free epsilon.
        cost: its palm fit's cost (:mod:`pinograsp.palm_fit`).
        assignment: (F,) the contact (of the set) each finger touches.
    """

    x: np.ndarray
    epsilon: float
    cost: float
    assignment: tuple[int, ...]


def _assignments(F: int, rng: np.random.Generator) -> list[tuple[int, ...]]:
    if math.factorial(F) <= MAX_ASSIGNMENTS:
        return list(itertools.permutations(range(F)))
    return [tuple(rng.permutation(F)) for _ in range(MAX_ASSIGNMENTS)]


def contacts_first_candidates(
    evaluator: GraspEvaluator,
    rng: np.random.Generator,
    sets: int = SEED_DEFAULTS["contact_sets"],
    assignments: int = SEED_DEFAULTS["assignments"],
    max_palm_offset: float | None = None,
    screen_rotations: int = 2000,
    fit_evaluations: int = SEED_DEFAULTS["fit_evaluations"],
    pulls: tuple[float, ...] = (0.0, 0.25),
    hand_free_evaluations: int = SEED_DEFAULTS["hand_free_evaluations"],
    hand_free: dict | None = None,
    fit: dict | None = None,
    found: list[ContactSet] | None = None,
) -> list[ContactsFirstCandidate]:
    """The contacts-first candidates (module docstring), lowest fit cost first.

    Args:
        evaluator: the run's evaluator.
        rng: the random generator (the same seed gives the same candidates).
        sets: hand-free contact sets.
        assignments: finger assignments kept per set for the second fit.
        max_palm_offset: [m] the grasp-centred palm offset bound of the search (None: object
            coordinates).
        screen_rotations: random palm rotations of the screening
            (:meth:`~pinograsp.palm_fit.PalmFitter.screen`).
        fit_evaluations: cost evaluations of each of a second fit's two climbs.
        pulls: each set is fitted as found and with its contacts pulled these fractions
            towards their centroid (:func:`pulled`).
        hand_free_evaluations: hand-free evaluations of each set's (last) climb.
        hand_free: the hand-free search's other arguments
            (:func:`~pinograsp.hand_free.best_contact_sets`: ``samples``, ``climbs``,
            ``climb_evaluations``, ``sigma``, ``patches``); by default
            :data:`pinograsp.seed.SEED_DEFAULTS`' ``hand_free_*``.
        fit: the palm fits' other settings (module docstring): ``prefits`` (None: none),
            ``prefit_evaluations``, ``tips`` (:class:`~pinograsp.palm_fit.PalmFitter`), ``mirrors``,
            ``mirror_climb`` (:mod:`pinograsp.mirrors`); by
            default :data:`pinograsp.seed.SEED_DEFAULTS`' ``fit_*``.
        found: the contact sets to fit (None: the hand-free search's ``sets`` best, drawn
            from ``rng`` first).
    """
    hand = evaluator.hand
    if hand.ik_kind != "dlr_analytic":
        raise PinograspError(
            f"seed_grasp.method contacts_first fits palm poses with about a hundred thousand IK "
            f"solves a run, which needs the closed-form IK (ik kind dlr_analytic); {hand.name}'s "
            f"is {hand.ik_kind}: use seed_grasp.method approach (--set seed_grasp.method=approach)"
        )
    fitting = _with_defaults("fit", FIT_SETTINGS, fit)
    fitter = palm_fitter(evaluator, max_palm_offset, tips=bool(fitting["tips"]))
    out = []
    search = _with_defaults("hand_free", HAND_FREE_SETTINGS, hand_free)
    if found is None:
        found = best_contact_sets(evaluator, rng, sets, evaluations=hand_free_evaluations,
                                  **search)
    for contact_set in found:
        if contact_set.epsilon <= 0:
            continue
        variants = [contact_set,
                    *_mirrored(evaluator, contact_set, rng, fitting, search["patches"])]
        fitted: list[ContactSet] = []
        for pull in pulls:
            contact_sets = [pulled(evaluator, variant, pull) for variant in variants]
            if any(contact_sets[0] is done for done in fitted):  # a pull the chart cannot hold
                continue
            fitted.append(contact_sets[0])
            out += _fitted(evaluator, fitter, contact_sets, rng, assignments, screen_rotations,
                           fit_evaluations, fitting["prefits"], fitting["prefit_evaluations"])
    return sorted(out, key=lambda c: c.cost)


def _mirrored(evaluator, found, rng, fitting, patches) -> list[ContactSet]:
    """The set's best mirror image that competes with it for the fits (``fit_mirrors``; where
    none keeps its epsilon, with ``fit_mirror_climb`` evaluations, its best image climbed), or
    none (:mod:`pinograsp.mirrors`)."""
    if not fitting["mirrors"]:
        return []
    images = mirror_images(evaluator, found)[:1]
    if not images and fitting["mirror_climb"] > 0:
        climbed = climbed_mirror_image(evaluator, found, rng, fitting["mirror_climb"], patches)
        images = [climbed] if climbed is not None else []
    return images


def _with_defaults(prefix: str, names: tuple[str, ...], given: dict | None) -> dict:
    """The settings ``names`` as given, :data:`~pinograsp.seed.SEED_DEFAULTS`'
    ``<prefix>_<name>`` for the others."""
    return {name: SEED_DEFAULTS[f"{prefix}_{name}"] for name in names} | (given or {})


def pulled(evaluator: GraspEvaluator, contact_set: ContactSet, pull: float) -> ContactSet:
    """The contact set with every contact moved ``pull`` of the way towards the contacts'
    centroid in its own tangent plane, then onto the nearest surface point (0: unchanged; the
    epsilon kept is the set's own). Best sets put contacts on edges and corners, where a
    fingertip sphere touches the neighbouring face too; pulled in, they are easier to reach and
    the search climbs back out (``docs/best_known.md``, "Starts in the reference's basin")."""
    if pull == 0:
        return contact_set
    p, n = contact_set.points, contact_set.normals
    d = p.mean(axis=0) - p
    d -= np.sum(d * n, axis=1, keepdims=True) * n
    near, _ = evaluator.object.closest_points(p + pull * d)
    if not np.all(evaluator.chart.holds(near.faces)):
        return contact_set  # the chart cannot hold it pulled: as found
    coords = evaluator.chart.inverse(near.points, near.faces)
    return ContactSet(contact_set.epsilon, coords, near.points, near.normals)


def _fitted(evaluator, fitter, contact_sets, rng, assignments, screen_rotations, fit_evaluations,
            prefits=None, prefit_evaluations=300):
    """The ``assignments`` best (contact set, finger assignment) pairs of one contact set and its
    variants (``contact_sets``: the set, then its mirror images), best-screened or of least
    brief-fit cost among the ``prefits`` best-screened, fitted."""
    F = evaluator.n_fingers
    perms = np.array(_assignments(F, rng))
    targets, screened, starts = [], [], []
    for contact_set in contact_sets:
        targets.append(contact_set.points + evaluator.hand.fingertip_radius * contact_set.normals)
        cost, rotvecs = fitter.screen(targets[-1], perms, rng, screen_rotations)
        screened.append(cost)
        starts.append(np.concatenate([np.zeros_like(rotvecs), rotvecs], axis=1))
    screened, starts = np.concatenate(screened), np.concatenate(starts)  # pair p: set p // A
    A = len(perms)
    pair_targets = [targets[p // A][perms[p % A]] for p in range(len(screened))]
    order = np.argsort(screened, kind="stable")
    if prefits is not None and prefits > assignments:
        briefly = [int(p) for p in order[:prefits]]
        brief = dict(zip(briefly, _fits(evaluator, fitter, rng, [pair_targets[p] for p in briefly],
                                        [starts[p] for p in briefly], 1, prefit_evaluations),
                         strict=True))
        order = np.array(sorted(brief, key=lambda p: brief[p].cost))  # stable: screen order
        for p in order[:assignments]:
            starts[p] = brief[p].coordinates
    out = []
    chosen = [int(p) for p in order[:assignments]]
    fits = _fits(evaluator, fitter, rng, [pair_targets[p] for p in chosen],
                 [starts[p] for p in chosen], 2, fit_evaluations)
    for p, fit in zip(chosen, fits, strict=True):
        contact_set, perm = contact_sets[p // A], [int(i) for i in perms[p % A]]
        palm = PalmPose.from_rotvec(fit.position, fit.rotvec)
        x = np.clip(evaluator.encode(contact_set.coords[perm], palm), evaluator.lower,
                    evaluator.upper)
        out.append(ContactsFirstCandidate(x, contact_set.epsilon, fit.cost, tuple(perm)))
    return out


def _fits(evaluator, fitter: PalmFitter, rng, targets: list, starts: list, climbs: int,
          evaluations: int) -> list:
    """:meth:`PalmFitter.fit` (``climbs`` climbs with the links, from each start) of each of
    ``targets``, their random draws made here in order and the fits shared with the run's
    helper processes (:meth:`~pinograsp.evaluation.GraspEvaluator.share`, which fit with the
    evaluator's :func:`~pinograsp.palm_fit.palm_fitter` of the same settings): the same fits as
    one after the other. Another kind of fitter (a test's) fits them here, one after the
    other."""
    if not isinstance(fitter, PalmFitter):
        return [fitter.fit(t, rng, climbs, evaluations, links=True, start=s)
                for t, s in zip(targets, starts, strict=True)]
    jobs = [FitJob(fitter.max_offset, fitter.tips, t, fit_draws(rng, climbs, True), evaluations,
                   True, s) for t, s in zip(targets, starts, strict=True)]
    return evaluator.share("palm_fit", jobs)

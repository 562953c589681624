"""The contacts-first start: hand-free contact sets, each finger assignment's palm fitted."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_close

from pinograsp.charts import make_chart
from pinograsp.contacts_first import ContactsFirstCandidate, contacts_first_candidates, pulled
from pinograsp.errors import PinograspError
from pinograsp.evaluation import GraspEvaluator
from pinograsp.hand_free import ContactSet, best_contact_sets
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.seed import approach_seed_grasp, contacts_first_seed_grasp

REPAIRABLE = 2e-3  # [m] session 13's bound on an infeasible start's violation

SEARCH = {"samples": 60, "climbs": 3, "climb_evaluations": 100}  # a small hand-free search
SMALL = {"sets": 1, "assignments": 2, "screen_rotations": 200, "fit_evaluations": 240,
         "hand_free_evaluations": 300, "hand_free": SEARCH}


def test_candidates_are_the_sets_contacts_assigned_to_the_fingers(box):
    cands = contacts_first_candidates(box, np.random.default_rng(2), max_palm_offset=0.1, **SMALL)
    again = contacts_first_candidates(box, np.random.default_rng(2), max_palm_offset=0.1, **SMALL)
    assert [c.cost for c in cands] == [c.cost for c in again]
    assert all(np.array_equal(a.x, b.x) for a, b in zip(cands, again, strict=True))
    assert len(cands) == 4  # one set, as found and pulled in, two assignments each
    assert [c.cost for c in cands] == sorted(c.cost for c in cands)
    (found,) = best_contact_sets(box, np.random.default_rng(2), 1, evaluations=300, **SEARCH)
    for c in cands:
        assert sorted(c.assignment) == [0, 1, 2, 3, 4]
        assert np.all(c.x >= box.lower) and np.all(c.x <= box.upper)
        assert c.epsilon == found.epsilon
        surface, _, _ = box.decode(c.x[None])
        as_found = np.allclose(surface.points, found.points[list(c.assignment)], atol=1e-12)
        inward = pulled(box, found, 0.25).points[list(c.assignment)]
        assert as_found or np.allclose(surface.points, inward, atol=1e-12)
    # ``found``: the given contact sets are fitted, no hand-free search drawn; given the set
    # the search found, from the generator as the search left it, they are the same candidates
    rng = np.random.default_rng(2)
    (drawn,) = best_contact_sets(box, rng, 1, evaluations=300, **SEARCH)
    same = contacts_first_candidates(box, rng, max_palm_offset=0.1, found=[drawn], **SMALL)
    assert all(np.array_equal(a.x, b.x) for a, b in zip(cands, same, strict=True))
    other = pulled(box, found, 0.1)
    other = type(found)(0.123, other.coords, other.points, other.normals)
    given = contacts_first_candidates(box, np.random.default_rng(2), max_palm_offset=0.1,
                                      found=[other], **SMALL)
    assert len(given) == 4 and all(c.epsilon == 0.123 for c in given)


def test_a_pulled_set_moves_each_contact_a_quarter_of_the_way_in_its_tangent_plane(box):
    # four on -x, one on +x near the +y edge: pulled straight at the centroid (not along its
    # face) that one would end nearer the +y face than its own
    pts = np.array([[0.0225, 0.024, 0.0], [-0.0225, 0.0, 0.04], [-0.0225, -0.01, -0.04],
                    [-0.0225, 0.01, 0.02], [-0.0225, -0.02, -0.02]])
    near, _ = box.object.closest_points(pts)
    s = ContactSet(0.1, box.chart.inverse(near.points, near.faces), near.points, near.normals)
    p = pulled(box, s, 0.25)
    centroid = s.points.mean(axis=0)
    for i in range(5):  # every contact on an x face: y and z move, x stays
        expected = s.points[i] + 0.25 * (centroid - s.points[i])
        expected[0] = s.points[i, 0]
        assert_close(p.points[i], expected, 1e-9, f"contact {i}")
    assert pulled(box, s, 0.0) is s
    assert_close(box.chart.map(p.coords).points, p.points, 1e-9, "the chart holds the pulled set")


def _candidate(x):
    return ContactsFirstCandidate(np.asarray(x, float), 0.3, 0.0, (0, 1, 2, 3, 4))


def test_the_start_rule(box, monkeypatch):
    """The best candidate is the start when it is feasible and above the approach seed, or
    infeasible (by at most repairable_violation when one is given; then the approach seed is its
    fallback); else the approach seed is the start."""
    import pinograsp.contacts_first as cf

    approach = approach_seed_grasp(box, np.random.default_rng(5), 600)
    rng = np.random.default_rng(11)
    X = approach.x + rng.normal(0, 1e-3, (400, len(approach.x))) * (box.upper - box.lower)
    X = np.clip(X, box.lower, box.upper)
    results = box.evaluate_many(X)
    near = next(x for x, r in zip(X, results, strict=True)
                if not r.feasible and 0 < r.violation <= REPAIRABLE)
    far = next(x for x, r in zip(X, results, strict=True)
               if not r.feasible and r.violation > REPAIRABLE)
    better = next((x for x, r in zip(X, results, strict=True)
                   if r.feasible and r.quality > approach.result.quality), None)
    worse = next(x for x, r in zip(X, results, strict=True)
                 if r.feasible and r.quality < approach.result.quality)
    best_infeasible = max((near, far), key=lambda x: box.evaluate(x).quality)
    cases = [  # (candidates, repairable_violation, start, fallback)
        ([near, far], REPAIRABLE, near, approach.x), ([far], REPAIRABLE, approach.x, None),
        ([near, far], None, best_infeasible, approach.x), ([far], None, far, approach.x),
        ([worse], REPAIRABLE, approach.x, None), ([worse], None, approach.x, None),
    ]
    if better is not None:
        cases += [([far, better, near], REPAIRABLE, better, None),
                  ([far, better, near], None, better, None)]
    for given, repairable, start, fallback in cases:
        monkeypatch.setattr(cf, "contacts_first_candidates",
                            lambda *a, given=given, **k: [_candidate(x) for x in given])
        seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600,
                                         repairable_violation=repairable)
        assert np.array_equal(seed.x, start)
        assert (seed.fallback is None) == (fallback is None)
        if fallback is not None:
            assert np.array_equal(seed.fallback, fallback)
        assert seed.evaluations == approach.evaluations + len(given) + 1
        assert seed.result.quality == box.evaluate(seed.x).quality
    assert better is not None, "no nudged candidate beat the approach seed: the feasible case untested"


def test_an_infeasible_start_carries_the_best_of_other_sets_and_assignments(box, monkeypatch):
    """Behind an infeasible start: the best-scored candidates of other (set, assignment) pairs,
    one each, best first, at most ``alternatives``; then the approach seed (SeedResult.seeds)."""
    import pinograsp.contacts_first as cf

    approach = approach_seed_grasp(box, np.random.default_rng(5), 600)
    rng = np.random.default_rng(11)
    X = approach.x + rng.normal(0, 3e-3, (300, len(approach.x))) * (box.upper - box.lower)
    X = np.clip(X, box.lower, box.upper)
    batch = box.evaluate_batch(X)
    X = X[~batch.feasible][:6]
    q = box.evaluate_batch(X).quality
    assert len(X) == 6 and len(set(q)) == 6
    order = np.argsort(-q)
    # (epsilon, assignment) keys: the best and the fourth best share one (a pulled twin)
    keys = {order[0]: (0.3, (0, 1, 2, 3, 4)), order[3]: (0.3, (0, 1, 2, 3, 4)),
            order[1]: (0.3, (1, 0, 2, 3, 4)), order[2]: (0.2, (0, 1, 2, 3, 4)),
            order[4]: (0.2, (0, 1, 2, 3, 4)), order[5]: (0.1, (4, 3, 2, 1, 0))}
    given = [ContactsFirstCandidate(X[i], *keys[i][:1], 0.0, keys[i][1]) for i in range(6)]
    monkeypatch.setattr(cf, "contacts_first_candidates", lambda *a, **k: given)
    for count, expected in [(0, []), (2, [1, 2]), (9, [1, 2, 5])]:
        seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, alternatives=count)
        assert np.array_equal(seed.x, X[order[0]])
        rows = [X[order[i]] for i in expected]
        if rows:
            assert np.array_equal(seed.alternatives, np.stack(rows))
        else:
            assert seed.alternatives is None
        assert np.array_equal(seed.seeds(), np.stack([X[order[0]], *rows, approach.x]))
        # output.grasp_search's starts: every other (set, assignment) pair, whatever the count
        assert np.array_equal(seed.pool, np.stack([X[order[i]] for i in (1, 2, 5)]))
    # no candidate repairable: the approach seed is the start, and the pool has every pair
    seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, repairable_violation=0.0)
    assert np.array_equal(seed.x, approach.x)
    assert np.array_equal(seed.pool, np.stack([X[order[i]] for i in (0, 1, 2, 5)]))


def test_a_hand_without_closed_form_ik_is_refused(allegro_right):
    from pinograsp.errors import PinograspError

    obj = load_object("parallelepiped")
    ev = GraspEvaluator(allegro_right, obj, make_chart("direction", obj), Objective("weighted"))
    try:
        with pytest.raises(PinograspError, match="seed_grasp.method approach"):
            contacts_first_candidates(ev, np.random.default_rng(0), **SMALL)
    finally:
        ev.close()


def test_the_hand_free_search_gets_its_settings(box, monkeypatch):
    """contacts_first_seed_grasp -> contacts_first_candidates -> best_contact_sets: the
    hand-free settings given, SEED_DEFAULTS' for the others."""
    import pinograsp.contacts_first as cf
    from pinograsp.seed import SEED_DEFAULTS

    seen = {}

    def spy_sets(evaluator, rng, sets, **kw):
        seen.update(kw, sets=sets)
        return []

    monkeypatch.setattr(cf, "best_contact_sets", spy_sets)
    contacts_first_seed_grasp(box, np.random.default_rng(5), 600, contact_sets=3,
                              hand_free_evaluations=77, hand_free={"climbs": 5, "sigma": 0.02,
                                                                   "patches": 45.0})
    assert seen == {"sets": 3, "evaluations": 77, "climbs": 5, "sigma": 0.02, "patches": 45.0,
                    "samples": SEED_DEFAULTS["hand_free_samples"],
                    "climb_evaluations": SEED_DEFAULTS["hand_free_climb_evaluations"],
                    "polished": SEED_DEFAULTS["hand_free_polished"]}


class _ScriptedFitter:
    """A palm fitter whose screen and fit costs are set per finger assignment (a permutation
    of the targets), recording every fit."""

    def __init__(self, targets, screened, brief, full):
        self.targets, self.screened, self.brief, self.full = targets, screened, brief, full
        self.fits = []

    def _perm(self, permuted):
        return tuple(int(np.argmin(np.linalg.norm(self.targets - p, axis=1))) for p in permuted)

    def screen(self, targets, perms, rng, rotations):
        cost = np.array([self.screened.get(tuple(int(i) for i in p), 10.0) for p in perms])
        return cost, np.zeros((len(perms), 3))

    def fit(self, targets, rng, starts, evaluations, links=True, start=None):
        from pinograsp.palm_fit import PalmFit

        perm = self._perm(targets)
        brief = evaluations == 50
        cost = (self.brief if brief else self.full).get(perm, 9.0)
        self.fits.append((perm, evaluations, np.array(start, float)))
        marker = np.full(6, float(sum(10**k * v for k, v in enumerate(perm))))
        return PalmFit(cost, np.zeros(3), np.zeros(3), np.zeros(len(perm)), marker)


def test_brief_fits_choose_the_assignments_fitted_again(box):
    """fit_prefits: the ``prefits`` best-screened assignments get one brief fit each, the
    ``assignments`` of least brief-fit cost are fitted again from where their brief fit ended;
    without it the screen's best are fitted, from the screen's rotation."""
    from pinograsp.contacts_first import _fitted

    (found,) = best_contact_sets(box, np.random.default_rng(2), 1, evaluations=300, **SEARCH)
    targets = found.points + box.hand.fingertip_radius * found.normals
    perms = [(0, 1, 2, 3, 4), (1, 0, 2, 3, 4), (2, 1, 0, 3, 4), (3, 1, 2, 0, 4), (4, 1, 2, 3, 0)]
    screened = {p: 0.1 * k for k, p in enumerate(perms)}  # screen order: perms[0] first
    brief = {perms[0]: 5.0, perms[1]: 4.0, perms[2]: 0.5, perms[3]: 3.0, perms[4]: 0.2}
    fitter = _ScriptedFitter(targets, screened, brief, {})
    out = _fitted(box, fitter, [found], np.random.default_rng(0), 2, 100, 1000, prefits=4,
                  prefit_evaluations=50)
    briefs = [f for f in fitter.fits if f[1] == 50]
    assert sorted(f[0] for f in briefs) == sorted(perms[:4])  # the 4 best-screened only
    fulls = [f for f in fitter.fits if f[1] == 1000]
    assert [f[0] for f in fulls] == [perms[2], perms[3]]  # least brief cost among those 4
    for perm, _, start in fulls:  # from the brief fit's pose
        assert np.all(start == sum(10**k * v for k, v in enumerate(perm)))
    assert [tuple(c.assignment) for c in out] == [perms[2], perms[3]]
    fitter = _ScriptedFitter(targets, screened, brief, {})
    _fitted(box, fitter, [found], np.random.default_rng(0), 2, 100, 1000)
    assert [f[0] for f in fitter.fits] == [perms[0], perms[1]]
    assert all(np.all(f[2] == 0) for f in fitter.fits)


def test_the_fit_settings_reach_the_fits(box, monkeypatch):
    """contacts_first_seed_grasp -> contacts_first_candidates -> the fitter and _fitted: the fit
    settings given, SEED_DEFAULTS' for the others."""
    import pinograsp.contacts_first as cf

    seen = {}
    real = cf.palm_fitter

    def spy_fitter(evaluator, max_offset, tips=False):
        seen["tips"] = tips
        return real(evaluator, max_offset, tips=tips)

    def spy_fitted(*args):
        seen["prefits"], seen["prefit_evaluations"] = args[-2:]
        return []

    monkeypatch.setattr(cf, "palm_fitter", spy_fitter)
    monkeypatch.setattr(cf, "_fitted", spy_fitted)
    cf.contacts_first_candidates(box, np.random.default_rng(0), fit={"prefits": 12, "tips": True},
                                 **SMALL)
    assert seen == {"tips": True, "prefits": 12, "prefit_evaluations": 300}


def test_near_feasible_chooses_the_start_by_its_sets_epsilon(box, monkeypatch):
    """near_feasible: among the feasible candidates and those infeasible by at most that much,
    the start is of the set with the largest hand-free epsilon (its best-scored); a candidate
    farther off, or failing the squeeze alone (violation 0), does not count (with near_valid it
    does); without it the best-scored candidate is the start."""
    import pinograsp.contacts_first as cf

    approach = approach_seed_grasp(box, np.random.default_rng(5), 600)
    rng = np.random.default_rng(11)
    X = approach.x + rng.normal(0, 1e-3, (400, len(approach.x))) * (box.upper - box.lower)
    X = np.clip(X, box.lower, box.upper)
    batch = box.evaluate_batch(X)
    feasible = np.flatnonzero(batch.feasible)
    near = np.flatnonzero(~batch.feasible & (batch.violation > 0) & (batch.violation <= 4e-4))
    far = np.flatnonzero(~batch.feasible & (batch.violation > 1e-3))
    assert len(feasible) >= 2 and len(near) >= 2 and len(far) >= 1
    near = near[np.argsort(-batch.quality[near])]  # best-scored first
    cases = [  # (candidates as (row, set epsilon), start row)
        ([(feasible[0], 0.20), (near[1], 0.30), (near[0], 0.30), (far[0], 0.40)], near[0]),
        ([(feasible[0], 0.30), (near[0], 0.20), (far[0], 0.40)], feasible[0]),
        ([(far[0], 0.40), (feasible[1], 0.25), (feasible[0], 0.25)],
         max(feasible[:2], key=lambda i: batch.quality[i])),
        ([(far[0], 0.40)], far[0]),  # none near: the best-scored, as without the rule
        # a set and its mirror image (fit_mirrors): epsilons 1e-7 apart are one set's
        ([(feasible[0], 0.20), (near[1], 0.30), (near[0], 0.30 * (1 - 1e-7))], near[0]),
        ([(near[1], 0.30), (near[0], 0.30 * (1 - 1e-5))], near[1]),  # 1e-5 apart: two sets
    ]
    for given, start in cases:
        cands = [ContactsFirstCandidate(X[i], e, 0.0, (0, 1, 2, 3, 4)) for i, e in given]
        monkeypatch.setattr(cf, "contacts_first_candidates", lambda *a, c=cands, **k: c)
        seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=5e-4)
        assert np.array_equal(seed.x, X[start])
        plain = contacts_first_seed_grasp(box, np.random.default_rng(5), 600)
        best = max((i for i, _ in given), key=lambda i: batch.quality[i])
        if batch.feasible[best] and batch.quality[best] <= approach.result.quality:
            continue
        assert np.array_equal(plain.x, X[best])

    # a candidate that passes every geometric check but fails the squeeze (violation 0,
    # infeasible) is not near: scored so by a wrapped evaluator
    from dataclasses import replace

    real = box.evaluate_batch
    flagged = far[0]

    def squeeze_fails(Y, *a, **k):
        out = real(Y, *a, **k)
        rows = np.flatnonzero(np.all(Y == X[flagged], axis=1))
        if len(rows):
            violation = out.violation.copy()
            violation[rows] = 0.0
            out = replace(out, violation=violation)
        return out

    monkeypatch.setattr(box, "evaluate_batch", squeeze_fails)
    cands = [ContactsFirstCandidate(X[flagged], 0.40, 0.0, (0, 1, 2, 3, 4)),
             ContactsFirstCandidate(X[feasible[0]], 0.20, 0.0, (0, 1, 2, 3, 4))]
    monkeypatch.setattr(cf, "contacts_first_candidates", lambda *a, **k: cands)
    seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=5e-4)
    assert np.array_equal(seed.x, X[feasible[0]])
    # near_valid: it counts, with any near_feasible (0: it and the feasible ones); the search
    # repairs it (an infeasible start carries the approach seed as its fallback)
    for bound in (5e-4, 0.0):
        seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600,
                                         near_feasible=bound, near_valid=True)
        assert np.array_equal(seed.x, X[flagged]) and seed.fallback is not None
    cands.append(ContactsFirstCandidate(X[near[0]], 0.50, 0.0, (0, 1, 2, 3, 4)))
    seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=0.0,
                                     near_valid=True)  # 0.4 mm off is not near at 0
    assert np.array_equal(seed.x, X[flagged])

    # rival: the start the other rule chooses, when it differs (the best-scored, feasible[0],
    # against the strongest geometrically valid set's, flagged)
    cands.pop()
    seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=0.0,
                                     near_valid=True, rival=True)
    assert np.array_equal(seed.x, X[flagged]) and np.array_equal(seed.rival, X[feasible[0]])
    plain = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, rival=True)
    if np.array_equal(plain.x, X[feasible[0]]):  # else the approach seed won, with no rival
        assert np.array_equal(plain.rival, X[flagged])
    else:
        assert plain.rival is None
    assert contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=0.0,
                                     near_valid=True).rival is None  # rival off
    del cands[0]  # one candidate: both rules choose it, no rival
    assert contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=0.0,
                                     near_valid=True, rival=True).rival is None


def test_draws_pool_every_draws_candidates_for_the_start_rule(box, monkeypatch):
    """draws d: the candidates are made d times, one after the other on the run's generator, and
    the start rule chooses among all of them: the sharpest near set of any draw; one draw is
    the run without draws."""
    import pinograsp.contacts_first as cf

    approach = approach_seed_grasp(box, np.random.default_rng(5), 600)
    rng = np.random.default_rng(11)
    X = approach.x + rng.normal(0, 1e-3, (400, len(approach.x))) * (box.upper - box.lower)
    X = np.clip(X, box.lower, box.upper)
    feasible = np.flatnonzero(box.evaluate_batch(X).feasible)
    assert len(feasible) >= 3
    draws = [[(feasible[0], 0.20), (feasible[1], 0.22)], [(feasible[2], 0.30)],
             [(feasible[1], 0.25)]]
    made = []

    def candidates(evaluator, generator, *a, **k):
        made.append(generator.bit_generator.state["state"]["state"])
        generator.random()  # a draw moves the generator on
        return [ContactsFirstCandidate(X[i], e, 0.0, (0, 1, 2, 3, 4))
                for i, e in draws[len(made) - 1]]

    monkeypatch.setattr(cf, "contacts_first_candidates", candidates)
    seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=0.0,
                                     draws=3)
    assert len(made) == 3 and len(set(made)) == 3  # each draw on where the last left it
    assert np.array_equal(seed.x, X[feasible[2]])  # the second draw's set is the sharpest
    made.clear()
    seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, near_feasible=0.0)
    assert len(made) == 1 and np.array_equal(seed.x, X[feasible[1]])
    with pytest.raises(PinograspError, match="seed_grasp.draws must be at least 1, got 0"):
        contacts_first_seed_grasp(box, np.random.default_rng(5), 600, draws=0)


def test_a_pull_onto_a_disc_charts_removed_face_keeps_the_set_as_found(dlr, box):
    """pulled: where the pulled contacts land on the disc chart's removed triangle, the set is
    kept as found (the same object); on a chart that holds every face it is pulled."""
    from conftest import contact_set_through, disc_evaluator

    disc, removed = disc_evaluator(dlr, "parallelepiped", np.array([0.001, 0.002, -0.05]))
    try:
        centre = disc.object.vertices[disc.object.faces[removed]].mean(axis=0)
        angles = 0.3 + 2 * np.pi * np.arange(5) / 5
        ring = centre + 0.008 * np.stack([np.cos(angles), np.sin(angles), 0 * angles], axis=1)
        found = contact_set_through(disc, ring)  # around the removed triangle, off it
        assert disc.chart.holds(disc.object.closest_points(ring)[0].faces).all()
        assert pulled(disc, found, 1.0) is found
        assert pulled(disc, found, 0.5) is not found  # halfway in: off the removed triangle
        everywhere = pulled(box, contact_set_through(box, ring), 1.0)
        np.testing.assert_allclose(everywhere.points, np.tile(centre, (5, 1)), atol=1e-9)
    finally:
        disc.close()


def test_rival_sets_are_the_other_sets_best_scored_candidates_sharpest_first(box, monkeypatch):
    """rival_sets k: the best-scored candidate of each of the k sharpest contact sets other than
    the start's, sharpest first; none with 0, fewer where fewer sets were fitted."""
    import pinograsp.contacts_first as cf

    approach = approach_seed_grasp(box, np.random.default_rng(5), 600)
    rng = np.random.default_rng(11)
    X = approach.x + rng.normal(0, 1e-3, (8, len(approach.x))) * (box.upper - box.lower)
    X = np.clip(X, box.lower, box.upper)
    q = box.evaluate_batch(X).quality
    epsilons = [0.30, 0.30, 0.25, 0.25, 0.40, 0.40, 0.20, 0.20]  # four sets of two
    cands = [ContactsFirstCandidate(X[i], e, 0.0, (0, 1, 2, 3, 4)) for i, e in enumerate(epsilons)]
    monkeypatch.setattr(cf, "contacts_first_candidates", lambda *a, **k: cands)
    seed = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, rival_sets=2)
    start = int(np.argmax(q))
    assert np.array_equal(seed.x, X[start])  # the best-scored candidate, not the approach seed

    def best(eps):
        rows = [i for i, e in enumerate(epsilons) if e == eps]
        return max(rows, key=lambda i: q[i])

    others = sorted(set(epsilons) - {epsilons[start]}, reverse=True)
    np.testing.assert_array_equal(seed.rival, X[[best(e) for e in others[:2]]])
    every = contacts_first_seed_grasp(box, np.random.default_rng(5), 600, rival_sets=5)
    np.testing.assert_array_equal(every.rival, X[[best(e) for e in others]])  # the 3 others
    assert contacts_first_seed_grasp(box, np.random.default_rng(5), 600).rival is None

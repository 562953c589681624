"""Hand-free contact sets: epsilon of the contacts alone, climbed in the chart's coordinates."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pinograsp.hand_free import best_contact_sets, hand_free_epsilons
from pinograsp.quality import ferrari_canny
from pinograsp.resources import best_known_dir


def test_a_feasible_grasps_hand_free_epsilon_is_its_epsilon(box):
    """The best-known box grasp: its contacts alone score the epsilon its full evaluation has."""
    ref = json.loads((best_known_dir() / "dlr_hit2__parallelepiped.json").read_text())
    x = np.array(ref["feasible"]["x"])
    n = box.n_fingers * box.dim
    assert hand_free_epsilons(box, x[None, :n])[0] == pytest.approx(box.evaluate(x).epsilon, 1e-12)


def test_hand_free_epsilons_against_qhull_and_without_force_closure(box):
    rng = np.random.default_rng(4)
    C = rng.uniform(box.lower[:10], box.upper[:10], (6, 10))
    eps = hand_free_epsilons(box, C)
    for c, e in zip(C, eps, strict=True):
        s = box.chart.map(c.reshape(5, 2))
        by_hand = ferrari_canny(s.points, s.normals, 0.4, 8, box.torque_scale)
        assert e == pytest.approx(max(by_hand, 0.0), abs=1e-7)
    # every contact on one face: no force closure
    near, _ = box.object.closest_points(np.array([[0.03, y, z] for y, z in
                                                  [(0, 0), (0.01, 0), (0, 0.02), (-0.01, 0), (0, -0.02)]]))
    one_face = box.chart.inverse(near.points, near.faces).ravel()
    assert hand_free_epsilons(box, one_face[None])[0] == 0.0


def test_the_climbed_sets_are_sorted_better_than_their_starts_and_deterministic(box):
    a = best_contact_sets(box, np.random.default_rng(7), sets=2, samples=50, evaluations=300)
    b = best_contact_sets(box, np.random.default_rng(7), sets=2, samples=50, evaluations=300)
    assert [s.epsilon for s in a] == [s.epsilon for s in b]
    assert all(np.array_equal(p.coords, q.coords) for p, q in zip(a, b, strict=True))
    assert a[0].epsilon >= a[1].epsilon > 0
    for s in a:  # the recorded epsilon and points are the coordinates'
        assert hand_free_epsilons(box, s.coords.ravel()[None])[0] == pytest.approx(s.epsilon, 1e-12)
        assert np.array_equal(box.chart.map(s.coords).points, s.points)
    from pinograsp.seed import surface_samples

    starts = surface_samples(box, np.random.default_rng(7), 250).reshape(50, 10)
    assert a[0].epsilon > hand_free_epsilons(box, starts).max()  # the climb gained



def test_brief_climbs_first_then_the_best_of_them_polished(box, monkeypatch):
    """climbs > 0: the ``climbs`` best samples each climbed briefly (population 10, first step
    climb_sigma, climb_evaluations), then the ``sets`` best of those climbed again from where
    their brief climb ended (population, sigma, evaluations); deterministic under the seed."""
    import pinograsp.hand_free as hf
    from pinograsp.seed import surface_samples

    calls = []
    real = hf.climb_contact_sets

    patches = []

    def spy(evaluator, starts, start_epsilons, rng, evaluations, popsize, sigma, kept=None):
        out = real(evaluator, starts, start_epsilons, rng, evaluations, popsize, sigma, kept)
        calls.append((np.array(starts), np.array(start_epsilons), evaluations, popsize, sigma,
                      out))
        patches.append(kept)
        return out

    monkeypatch.setattr(hf, "climb_contact_sets", spy)
    kw = dict(sets=2, samples=40, evaluations=200, popsize=12, sigma=0.01, climbs=5,
              climb_evaluations=150, climb_sigma=0.04)
    found = hf.best_contact_sets(box, np.random.default_rng(3), **kw)
    assert len(calls) == 2
    (starts1, eps1, n1, pop1, sig1, (ends1, end_eps1)), (starts2, eps2, n2, pop2, sig2, out2) = calls
    samples = surface_samples(box, np.random.default_rng(3), 200).reshape(40, 10)
    eps = hand_free_epsilons(box, samples)
    best5 = np.argsort(-eps, kind="stable")[:5]
    assert np.array_equal(starts1, samples[best5]) and np.array_equal(eps1, eps[best5])
    assert (n1, pop1, sig1) == (150, 10, 0.04)
    best2 = np.argsort(-end_eps1, kind="stable")[:2]
    assert np.array_equal(starts2, ends1[best2]) and np.array_equal(eps2, end_eps1[best2])
    assert (n2, pop2, sig2) == (200, 12, 0.01)
    assert [s.epsilon for s in found] == sorted(out2[1], reverse=True)
    assert found[0].epsilon >= end_eps1.max()  # the polish keeps the best
    assert np.all(end_eps1 >= eps1)  # a climb never ends below its start
    monkeypatch.setattr(hf, "climb_contact_sets", real)
    again = hf.best_contact_sets(box, np.random.default_rng(3), **kw)
    assert [s.epsilon for s in again] == [s.epsilon for s in found]
    monkeypatch.setattr(hf, "climb_contact_sets", spy)
    hf.best_contact_sets(box, np.random.default_rng(3), **kw, patches=45.0)
    assert patches == [None, None, None, 45.0]  # the polish keeps the patches, not the climbs


def test_more_brief_climbs_polished_than_sets_returned(box, monkeypatch):
    """polished > sets: the ``polished`` best brief climbs are polished and the ``sets`` best
    polished sets returned, best first (not the polish of the ``sets`` best brief climbs);
    polished None or <= sets polishes ``sets``."""
    import pinograsp.hand_free as hf

    calls = []
    real = hf.climb_contact_sets

    def spy(evaluator, starts, start_epsilons, rng, evaluations, *args):
        out = real(evaluator, starts, start_epsilons, rng, evaluations, *args)
        calls.append((np.array(start_epsilons), out))
        return out

    monkeypatch.setattr(hf, "climb_contact_sets", spy)
    kw = dict(sets=2, samples=40, evaluations=200, climbs=6, climb_evaluations=100)
    found = hf.best_contact_sets(box, np.random.default_rng(5), **kw, polished=5)
    (_, (_, brief_eps)), (polish_starts, (_, polished_eps)) = calls
    assert np.array_equal(polish_starts, np.sort(brief_eps)[::-1][:5])  # the 5 best brief
    assert [s.epsilon for s in found] == sorted(polished_eps, reverse=True)[:2]
    for polished in (None, 1, 2):
        calls.clear()
        assert len(hf.best_contact_sets(box, np.random.default_rng(5), **kw,
                                        polished=polished)) == 2
        assert len(calls[1][0]) == 2


def test_climbs_in_lockstep_are_the_climbs_one_by_one(box):
    """The lockstep climbs (one batch a generation) are, bit for bit, the same climbs run one
    after the other (each on its own cma seed and random stream), and leave numpy's global
    generator as they found it."""
    from pinograsp.hand_free import climb_contact_sets

    rng = np.random.default_rng(8)
    starts = rng.uniform(box.lower[:10], box.upper[:10], (4, 10))
    start_eps = hand_free_epsilons(box, starts)
    np.random.seed(123)  # noqa: NPY002
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    together = climb_contact_sets(box, starts, start_eps, np.random.default_rng(1), 120, 8, 0.05)
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002
    one_rng = np.random.default_rng(1)
    alone = [climb_contact_sets(box, s[None], e[None], one_rng, 120, 8, 0.05)
             for s, e in zip(starts, start_eps, strict=True)]
    assert np.array_equal(together[0], np.vstack([c for c, _ in alone]))
    assert np.array_equal(together[1], np.concatenate([e for _, e in alone]))
    assert np.all(together[1] >= start_eps) and np.any(together[1] > start_eps)


def test_climbs_that_keep_contacts_on_their_patches_reach_the_edges(box):
    """From the best-known box grasp's contacts pulled a quarter of the way in (epsilon 0.239),
    300 evaluations climb to 0.294-0.298 with each contact kept on its face, 0.285-0.290 free
    (a step off an edge turns its normal by 90 degrees); the kept climb ends on its start's
    faces, and passes patches on to the last climbs only."""
    from pinograsp.contacts_first import pulled
    from pinograsp.hand_free import ContactSet, climb_contact_sets
    from pinograsp.surface_patches import PatchKeeper

    ref = json.loads((best_known_dir() / "dlr_hit2__parallelepiped.json").read_text())
    coords = np.array(ref["feasible"]["x"])[:10].reshape(5, 2)
    s = box.chart.map(coords)
    start = pulled(box, ContactSet(0.3095, coords, s.points, s.normals), 0.25).coords.ravel()
    start_eps = hand_free_epsilons(box, start[None])
    keeper = PatchKeeper(box, start, 60.0)
    for seed in (0, 1):
        free = climb_contact_sets(box, start[None], start_eps, np.random.default_rng(seed), 300,
                                  16, 0.01)
        kept = climb_contact_sets(box, start[None], start_eps, np.random.default_rng(seed), 300,
                                  16, 0.01, patches=60.0)
        assert kept[1][0] > free[1][0] + 0.003
        assert np.array_equal(keeper(kept[0]), kept[0])  # on the start's faces
        assert hand_free_epsilons(box, kept[0])[0] == pytest.approx(kept[1][0], abs=1e-12)

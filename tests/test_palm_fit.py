"""The palm fit: a palm pose whose fingers reach given contacts, by a cheap proxy of the checks."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from conftest import assert_close
from scipy.spatial.transform import Rotation

from pinograsp.palm_fit import COST_PER_M2, LINK_MARGIN, LinkSamples, PalmFitter
from pinograsp.resources import best_known_dir
from pinograsp.spatial import PalmPose


@pytest.fixture(scope="module")
def reference(box):
    """The best-known box grasp: its candidate, fingertip targets and evaluation."""
    ref = json.loads((best_known_dir() / "dlr_hit2__parallelepiped.json").read_text())
    x = np.array(ref["feasible"]["x"])
    result = box.evaluate(x)
    targets = result.contact_points + box.hand.fingertip_radius * result.contact_normals
    return x, targets, result


def test_link_samples_sit_on_the_links_pinocchio_places(dlr):
    links = LinkSamples(dlr)
    q = dlr.random_configuration(np.random.default_rng(0), 3)
    pts = links.points_palm(q)
    for k in range(3):
        oMi = dlr.frame_placements(q[k])
        for m in range(0, len(links.joints), 7):
            M = oMi[links.joints[m]]
            assert_close(pts[k, m], M.rotation @ links.local[m] + M.translation, 1e-12, "sample")
    # every non-fingertip shape has samples, the palm's belong to no finger
    assert set(links.finger) == {-1, 0, 1, 2, 3, 4}
    assert np.all(links.radius[links.finger == -1] == 0)


def test_link_shortfalls_by_hand(box):
    """One palm sample pushed into the box by a known depth: the cost term is that depth's
    shortfall, squared; far from the box it is zero."""
    links = LinkSamples(box.hand)
    q = box.hand.neutral()[None]
    pts = links.points_palm(q)[0]
    palm = np.flatnonzero(links.finger == -1)
    m = palm[np.argmax(pts[palm, 0])]  # the palm sample with the largest x (palm frame)
    depth = 0.004
    t = np.array([[0.0225 + depth - pts[m, 0], -pts[m, 1], -pts[m, 2]]])  # it lands inside +x
    far = links.shortfalls(box.object, q, t + [[1.0, 0, 0]], np.eye(3)[None])
    assert far[0] == pytest.approx(_finger_term(links, q), abs=1e-15)
    near = links.shortfalls(box.object, q, t, np.eye(3)[None])
    pO = pts + t[0]
    sd = box.object.signed_distance(pO)
    expected = (np.maximum(links.radius + LINK_MARGIN - sd, 0.0) ** 2).sum() + _finger_term(links, q)
    assert near[0] == pytest.approx(expected, rel=1e-12)
    assert near[0] >= (depth + LINK_MARGIN) ** 2


def _finger_term(links, q):
    """The summed squared shortfalls between samples of different fingers, pair by pair."""
    p = links.points_palm(q)[0]
    total = 0.0
    for a, b in itertools.combinations(range(len(p)), 2):
        if links.finger[a] >= 0 and links.finger[b] >= 0 and links.finger[a] != links.finger[b]:
            gap = links.radius[a] + links.radius[b] + LINK_MARGIN
            total += max(gap - np.linalg.norm(p[a] - p[b]), 0.0) ** 2
    return total


def test_the_screen_sums_each_fingers_term_as_the_full_cost_does(box, reference):
    """An assignment's screened cost equals the reach cost of the permuted targets at the
    rotation the screen reports (offset 0): the per-finger decomposition is exact."""
    _, targets, _ = reference
    fitter = PalmFitter(box, max_offset=0.1)
    perms = np.array(list(itertools.permutations(range(5))))[::7]
    cost, rotvecs = fitter.screen(targets, perms, np.random.default_rng(1), rotations=300)
    for a in range(len(perms)):
        Y = np.concatenate([np.zeros(3), rotvecs[a]])[None]
        full, _ = fitter.cost(targets[perms[a]], Y, links=False)
        assert cost[a] == pytest.approx(full[0], rel=1e-9, abs=1e-12)


def test_the_fit_reaches_the_reference_contacts(box, reference):
    """Given the reference's contacts in its assignment, the fit (from the screen's rotation, as
    the contacts-first start runs it) finds a pose that reaches every one (IK residual 0) and
    costs no more than the reference's own palm pose."""
    x, targets, result = reference
    fitter = PalmFitter(box, max_offset=0.1)
    rng = np.random.default_rng(3)
    _, rotvecs = fitter.screen(targets, np.arange(5)[None], rng)
    fit = fitter.fit(targets, rng, starts=2, evaluations=1000,
                     start=np.concatenate([np.zeros(3), rotvecs[0]]))
    assert np.all(fit.residual == 0)
    t = result.palm.position
    R = result.palm.rotation
    own = np.concatenate([t - targets.mean(axis=0) + R @ fitter.mid_tip_centroid,
                          Rotation.from_matrix(R).as_rotvec()])
    ref_cost, ref_residual = fitter.cost(targets, own[None])
    assert np.all(ref_residual == 0)
    assert fit.cost <= ref_cost[0] + 1e-12
    # the pose is what the cost saw: reach and the IK agree
    _, reachable, _ = box.hand.ik(targets, PalmPose.from_rotvec(fit.position, fit.rotvec))
    assert reachable.all()
    assert np.linalg.norm(fit.rotvec) <= np.pi + 1e-12


def test_an_offset_outside_the_search_cube_costs(box, reference):
    _, targets, _ = reference
    fitter = PalmFitter(box, max_offset=0.01)
    Y = np.array([[0.0, 0.0, 0.0, 0.1, 0.2, 0.3], [0.015, 0.0, 0.0, 0.1, 0.2, 0.3]])
    free = PalmFitter(box, max_offset=None).cost(targets, Y)[0]
    bounded = fitter.cost(targets, Y)[0]
    assert bounded[0] == pytest.approx(free[0], abs=1e-15)
    assert bounded[1] == pytest.approx(free[1] + COST_PER_M2 * 0.005**2, rel=1e-12)


def test_a_fit_climbs_from_its_start(box, reference):
    """One generation from the pose a long fit found stays beside it; from random rotations it
    lands far away (over six seeds: 6 cm from the long fit's pose on average against 16 cm with
    the box reference of session 16; 4 cm against 18 cm with session 14's)."""
    _, targets, _ = reference
    fitter = PalmFitter(box, max_offset=0.1)
    rng = np.random.default_rng(8)
    _, rotvecs = fitter.screen(targets, np.arange(5)[None], rng, rotations=200)
    long = fitter.fit(targets, rng, starts=1, evaluations=1000,
                      start=np.concatenate([np.zeros(3), rotvecs[0]]))
    R = Rotation.from_rotvec(long.rotvec).as_matrix()
    start = np.concatenate([long.position - targets.mean(axis=0) + R @ fitter.mid_tip_centroid,
                            long.rotvec])
    assert fitter.cost(targets, start[None])[0][0] == pytest.approx(long.cost, rel=1e-9)
    started, random = [], []
    for seed in range(6):
        again = fitter.fit(targets, np.random.default_rng(seed), starts=1, evaluations=24,
                           start=start)
        anywhere = fitter.fit(targets, np.random.default_rng(seed), starts=1, evaluations=24)
        started.append(np.linalg.norm(again.position - long.position))
        random.append(np.linalg.norm(anywhere.position - long.position))
    assert np.mean(started) < 0.07 and np.mean(started) < 0.5 * np.mean(random)


def test_tip_samples_sit_on_the_fingertips_and_keep_off_other_fingers_only(dlr, box):
    """``tips=True`` adds one sample at each fingertip sphere's centre (where Pinocchio puts the
    fingertip) and the distal links' outer halves, all checked against other fingers' samples
    and none against the object: a fingertip pushed into the box costs nothing more, and the
    pair term is the brute-force sum over every pair of different fingers."""
    plain, tipped = LinkSamples(dlr), LinkSamples(dlr, tips=True)
    assert plain.against_object.all()
    added = ~tipped.against_object
    assert tipped.against_object.sum() == len(plain.joints)
    q = dlr.random_configuration(np.random.default_rng(4), 2)
    pts = tipped.points_palm(q)
    for k in range(2):
        tips = dlr.tip_positions(q[k])
        for i in range(len(dlr.fingers)):  # each fingertip's centre is sampled (on its finger)
            mine = np.flatnonzero(added & (tipped.finger == i))
            at = mine[np.linalg.norm(pts[k, mine] - tips[i], axis=1) < 1e-12]
            assert np.any(np.isclose(tipped.radius[at], dlr.fingertip_radius, rtol=1e-12))
    assert np.all(tipped.finger[added] >= 0)
    # the checked samples are the plain ones, in order
    assert_close(tipped.points_palm(q)[:, tipped.against_object], plain.points_palm(q), 1e-15,
                 "object samples")
    links = LinkSamples(box.hand, tips=True)
    q0 = box.hand.neutral()[None]
    tip = links.points_palm(q0)[0][~links.against_object][-1]
    t = -tip[None]  # that sample (a fingertip or distal half) at the box's centre
    cost = links.shortfalls(box.object, q0, t, np.eye(3)[None])[0]
    p = links.points_palm(q0)[0] + t[0]
    sd = box.object.signed_distance(p[links.against_object])
    inside = np.maximum(links.radius[links.against_object] + LINK_MARGIN - sd, 0.0)
    assert cost == pytest.approx((inside**2).sum() + _finger_term(links, q0), rel=1e-12)


def test_tip_samples_see_the_thumb_in_the_index_finger(box):
    """A configuration whose thumb tip sits on the index finger's links (the exact check's most
    frequent finger collision among session 17's fitted box candidates that the plain cost
    passed): the plain link cost misses it, the tips' cost has it."""
    plain, tipped = LinkSamples(box.hand), LinkSamples(box.hand, tips=True)
    finger = {f.name: i for i, f in enumerate(box.hand.fingers)}
    rng = np.random.default_rng(0)
    q = box.hand.random_configuration(rng, 4000)
    pts = tipped.points_palm(q)
    tip = np.flatnonzero(~tipped.against_object & (tipped.finger == finger["thumb"]))
    index = np.flatnonzero(tipped.against_object & (tipped.finger == finger["index"]))
    gap = np.linalg.norm(pts[:, tip][:, :, None] - pts[:, index][:, None], axis=3).min(axis=(1, 2))
    k = int(np.argmin(gap))
    assert gap[k] < 0.005  # some configuration puts the thumb's tip on the index finger
    far = np.array([[1.0, 0.0, 0.0]])
    assert tipped.shortfalls(box.object, q[k:k + 1], far, np.eye(3)[None])[0] > \
        plain.shortfalls(box.object, q[k:k + 1], far, np.eye(3)[None])[0] + 1e-5

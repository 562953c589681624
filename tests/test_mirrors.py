"""Mirror images of contact sets (pinograsp/mirrors.py) and the fits' choice between a set and
its image (pinograsp/contacts_first.py, ``fit_mirrors``)."""

import numpy as np
import pytest

from pinograsp.hand_free import ContactSet, best_contact_sets, hand_free_epsilons
from pinograsp.mirrors import mirror_images, principal_planes, reflected

SEARCH = {"samples": 60, "climbs": 3, "climb_evaluations": 100}  # a small hand-free search


@pytest.fixture(scope="module")
def box_set(box):
    (found,) = best_contact_sets(box, np.random.default_rng(3), 1, evaluations=300, **SEARCH)
    return found


def test_a_reflection_is_an_involution_that_keeps_the_plane():
    rng = np.random.default_rng(0)
    plane = rng.normal(size=3)
    plane /= np.linalg.norm(plane)
    p, n = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    p1, n1 = reflected(p, n, plane)
    np.testing.assert_allclose(np.linalg.norm(n1, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(p1 @ plane, -(p @ plane), atol=1e-12)  # the other side
    np.testing.assert_allclose(p1 - (p1 @ plane)[:, None] * plane,
                               p - (p @ plane)[:, None] * plane, atol=1e-12)  # same in-plane
    p2, n2 = reflected(p1, n1, plane)
    np.testing.assert_allclose(p2, p, atol=1e-12)
    np.testing.assert_allclose(n2, n, atol=1e-12)
    on = p - (p @ plane)[:, None] * plane
    np.testing.assert_allclose(reflected(on, n, plane)[0], on, atol=1e-12)


def test_the_boxs_principal_planes_are_its_faces_planes(box):
    planes = principal_planes(box)
    np.testing.assert_allclose(np.abs(planes) @ np.abs(planes).T, np.eye(3), atol=1e-9)
    np.testing.assert_allclose(np.sort(np.abs(planes), axis=1)[:, 2], 1.0, atol=1e-9)


def test_a_boxs_mirror_images_are_its_contacts_reflected_with_its_epsilon(box, box_set):
    """The box is symmetric about its three principal planes: each image's contacts are the
    set's reflected (on the surface already), its normals reflected, its epsilon the set's
    (the friction pyramids turn with the normals, so to 1e-6, not bit for bit) and recomputed
    from its own coordinates."""
    images = mirror_images(box, box_set)
    assert len(images) == 3
    seen = []
    for image in images:
        match = [reflected(box_set.points, box_set.normals, plane) for plane in principal_planes(box)
                 if np.allclose(reflected(box_set.points, box_set.normals, plane)[0],
                                image.points, atol=1e-9)]
        assert len(match) == 1
        np.testing.assert_allclose(image.normals, match[0][1], atol=1e-9)
        assert image.epsilon == pytest.approx(box_set.epsilon, rel=1e-6)
        assert image.epsilon == hand_free_epsilons(box, image.coords.reshape(1, -1))[0]
        seen.append(image.points.round(9).tobytes())
    assert len(set(seen)) == 3  # three different images
    assert [i.epsilon for i in images] == sorted((i.epsilon for i in images), reverse=True)


def test_images_that_lose_epsilon_are_dropped(duck):
    """The duck is not symmetric: its reflected contacts, moved onto the surface, lose epsilon,
    and the tolerance drops them; a wide tolerance keeps them, each image of a smaller
    epsilon; a set without force closure has none."""
    (found,) = best_contact_sets(duck, np.random.default_rng(1), 1, evaluations=300, **SEARCH)
    assert found.epsilon > 0.1
    assert mirror_images(duck, found) == []
    wide = mirror_images(duck, found, tolerance=1.0)
    assert wide and all(i.epsilon < 0.99 * found.epsilon for i in wide)
    landed = [duck.object.closest_points(reflected(found.points, found.normals, plane)[0])[0]
              for plane in principal_planes(duck)]
    for image in wide:  # the reflected contacts' nearest surface points
        assert sum(np.allclose(image.points, near.points, atol=1e-7) for near in landed) == 1
    best = wide[0].epsilon / found.epsilon  # the tolerance's boundary
    assert mirror_images(duck, found, tolerance=1 - best - 1e-9) == []
    kept = mirror_images(duck, found, tolerance=1 - best + 1e-9)
    assert [i.epsilon for i in kept] == [wide[0].epsilon]
    flat = ContactSet(0.0, found.coords, found.points, found.normals)
    assert mirror_images(duck, flat, tolerance=1.0) == []


def test_the_fits_choose_between_a_set_and_its_image(box, box_set):
    """_fitted with the set and its image: their assignments share one screen order, and a
    pair of the image fitted carries the image's contacts (its chart coordinates in the
    assignment's order) and the image's epsilon."""
    from test_contacts_first import _ScriptedFitter

    from pinograsp.contacts_first import _fitted

    image = mirror_images(box, box_set)[0]
    both = np.vstack([box_set.points, image.points])
    # the scripted fitter tells assignments apart by target order: give the image's its own
    # identity by indexing targets 0-4 (the set) and 5-9 (the image)
    targets = np.vstack([box_set.points + box.hand.fingertip_radius * box_set.normals,
                         image.points + box.hand.fingertip_radius * image.normals])
    assert len(np.unique(both.round(9), axis=0)) == 10

    class TwoSets(_ScriptedFitter):
        def screen(self, targets_, perms, rng, rotations):
            offset = 5 if np.allclose(targets_, targets[5:]) else 0
            cost = np.array([self.screened.get(tuple(int(i) + offset for i in p), 10.0)
                             for p in perms])
            return cost, np.zeros((len(perms), 3))

    best_image = (6, 5, 7, 8, 9)  # the image's targets, fingers 0 and 1 swapped
    second = (0, 1, 2, 3, 4)
    fitter = TwoSets(targets, {best_image: 0.1, second: 0.2}, {}, {})
    out = _fitted(box, fitter, [box_set, image], np.random.default_rng(0), 2, 100, 1000)
    assert [f[0] for f in fitter.fits] == [best_image, second]
    perm = [i - 5 for i in best_image]
    first = out[0]
    np.testing.assert_array_equal(first.x[: box.n_fingers * box.dim],
                                  np.clip(image.coords[perm].ravel(), box.lower[:10],
                                          box.upper[:10]))
    assert first.epsilon == image.epsilon and first.assignment == tuple(perm)
    np.testing.assert_array_equal(out[1].x[: box.n_fingers * box.dim],
                                  np.clip(box_set.coords.ravel(), box.lower[:10], box.upper[:10]))


def test_fit_mirrors_adds_image_candidates_on_the_box(box):
    """contacts_first_candidates with fit mirrors: the candidates' contacts are the set's or
    its image's, both among them on this seed; without the setting all are the set's."""
    from pinograsp.contacts_first import contacts_first_candidates

    small = {"sets": 1, "assignments": 4, "screen_rotations": 200, "fit_evaluations": 120,
             "hand_free_evaluations": 300, "hand_free": SEARCH, "pulls": (0.0,)}
    plain = contacts_first_candidates(box, np.random.default_rng(0), **small)
    mirrored = contacts_first_candidates(box, np.random.default_rng(0), fit={"mirrors": True},
                                         **small)
    (found,) = best_contact_sets(box, np.random.default_rng(0), 1, evaluations=300, **SEARCH)
    image = mirror_images(box, found)[0]
    F, dim = box.n_fingers, box.dim

    lo, hi = box.lower[: F * dim].reshape(F, dim), box.upper[: F * dim].reshape(F, dim)

    def source(c):  # candidate row i is contact assignment[i] of its set
        coords = c.x[: F * dim].reshape(F, dim)
        for name, s in (("set", found), ("image", image)):
            if np.allclose(coords, np.clip(s.coords[list(c.assignment)], lo, hi)):
                return name
        return None

    assert [source(c) for c in plain] == ["set"] * 4
    sources = [source(c) for c in mirrored]
    assert len(sources) == 4 and set(sources) == {"set", "image"}  # this seed: both compete


def test_a_climbed_image_regains_the_sets_epsilon_or_is_none(duck):
    """climbed_mirror_image: the duck's best image, climbed from where it landed, is returned
    when it reaches 99 % of the set's epsilon (then with its climbed epsilon, recomputed from
    its coordinates), else None; determined by the seed."""
    from pinograsp.mirrors import climbed_mirror_image

    (found,) = best_contact_sets(duck, np.random.default_rng(1), 1, evaluations=300, **SEARCH)
    start = mirror_images(duck, found, tolerance=1.0)[0]
    kept = climbed_mirror_image(duck, found, np.random.default_rng(0), 1500, tolerance=0.5)
    assert kept is not None and kept.epsilon > start.epsilon
    assert kept.epsilon == hand_free_epsilons(duck, kept.coords.reshape(1, -1))[0]
    again = climbed_mirror_image(duck, found, np.random.default_rng(0), 1500, tolerance=0.5)
    np.testing.assert_array_equal(again.coords, kept.coords)
    assert climbed_mirror_image(duck, found, np.random.default_rng(0), 1500,
                                tolerance=1 - kept.epsilon / found.epsilon - 1e-9) is None
    assert climbed_mirror_image(duck, found, np.random.default_rng(0), 1500,
                                tolerance=1 - kept.epsilon / found.epsilon + 1e-9) is not None


@pytest.mark.parametrize("obj, climb, climbs", [("duck", 0, 0), ("duck", 700, 1), ("box", 700, 0)])
def test_an_image_is_climbed_only_where_none_keeps_the_epsilon(request, monkeypatch, obj, climb,
                                                               climbs):
    """fit_mirror_climb reaches the climb (its evaluations and the hand-free patches), and only
    where no image keeps the set's epsilon (the duck; the box's images do); the climbed image
    competes with the set in the fits."""
    import pinograsp.contacts_first as cf

    ev = request.getfixturevalue(obj)
    calls, fitted_sets = [], []

    def spy_climb(evaluator, found, rng, evaluations, patches):
        calls.append((evaluations, patches))
        return ContactSet(found.epsilon, found.coords + 0.0, found.points, found.normals)

    def spy_fitted(evaluator, fitter, contact_sets, *args):
        fitted_sets.append(len(contact_sets))
        return []

    monkeypatch.setattr(cf, "climbed_mirror_image", spy_climb)
    monkeypatch.setattr(cf, "_fitted", spy_fitted)
    cf.contacts_first_candidates(
        ev, np.random.default_rng(0), sets=1, hand_free_evaluations=200, pulls=(0.0,),
        hand_free={**SEARCH, "patches": 45.0}, fit={"mirrors": True, "mirror_climb": climb})
    assert calls == [(climb, 45.0)] * climbs
    assert fitted_sets == [2 if (obj == "box" or climbs) else 1]


def test_an_image_on_a_disc_charts_removed_face_is_dropped(dlr, box):
    """A disc chart cannot hold its removed triangle: the image that puts a contact there is
    not returned, the others are the direction chart's images (same points, same epsilon)."""
    from conftest import contact_set_through, disc_evaluator

    top = np.array([0.003, 0.004, 0.05])  # on the +z end, off the principal planes
    sides = [[0.0225, 0.002, 0.01], [-0.0225, -0.003, 0.012], [0.004, 0.025, -0.015],
             [-0.002, -0.025, -0.011]]
    points = np.array([top, *sides])
    disc, removed = disc_evaluator(dlr, "parallelepiped", top * [1, 1, -1])  # top's z-image
    try:
        on_box, on_disc = contact_set_through(box, points), contact_set_through(disc, points)
        assert on_box.epsilon > 0 and on_disc.epsilon == pytest.approx(on_box.epsilon, abs=1e-9)
        everywhere, held = mirror_images(box, on_box), mirror_images(disc, on_disc)
        assert len(everywhere) == 3 and len(held) == 2  # the box keeps epsilon in all three
        below = [image for image in everywhere if image.points[0, 2] < 0]
        assert len(below) == 1
        near, _ = box.object.closest_points(below[0].points)
        assert near.faces[0] == removed  # the dropped image's contact is on the removed face
        kept = [image for image in everywhere if image.points[0, 2] > 0]
        for ours, theirs in zip(sorted(held, key=lambda s: s.points[0, 0]),
                                sorted(kept, key=lambda s: s.points[0, 0]), strict=True):
            np.testing.assert_allclose(ours.points, theirs.points, atol=1e-9)
            assert ours.epsilon == pytest.approx(theirs.epsilon, abs=1e-9)
    finally:
        disc.close()

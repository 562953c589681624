"""Smooth patches and the search that keeps contacts on them (pinograsp/surface_patches.py,
``optimizer.contact_patches`` of the cmaes method)."""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

from pinograsp.config import OptimizerConfig
from pinograsp.hand_free import hand_free_epsilons
from pinograsp.methods import BoxProblem, run_method
from pinograsp.objects import load_object
from pinograsp.surface_patches import INSET, PatchKeeper, smooth_patches

F, DIM = 5, 2  # the DLR/HIT II's fingers, the direction chart's coordinates


@pytest.fixture(scope="module")
def reference_x():
    """The box's best-known grasp: its contacts on the box's edges (two on corners)."""
    path = resources.files("pinograsp") / "data/best_known/dlr_hit2__parallelepiped.json"
    return np.array(json.loads(path.read_text())["feasible"]["x"])


def _face_of(box, point):
    near, _ = box.object.closest_points(np.asarray(point, float)[None])
    return near.points, near.faces


def test_the_box_has_its_six_faces_as_patches_and_one_patch_below_a_wider_angle(box):
    labels = smooth_patches(box.object, 60.0)
    assert labels.max() + 1 == 6
    normals = box.object.face_normals
    sizes = sorted(np.bincount(labels).tolist())
    assert sizes == [180, 180, 360, 360, 400, 400]  # 2 x (9x10, 9x20, 10x20) cells, 2 a cell
    for patch in range(6):
        assert np.ptp(normals[labels == patch], axis=0).max() < 1e-12  # one plane each
    assert smooth_patches(box.object, 100.0).max() == 0  # 90-degree edges no longer bound


def test_the_duck_is_one_patch_but_for_a_few_sharp_faces():
    duck = load_object("duck")
    sizes = np.bincount(smooth_patches(duck, 60.0))
    assert sizes.max() > 0.99 * len(duck.faces)
    assert len(sizes) > 1  # its beak's and tail's sharpest faces stand apart


def test_a_contact_stepped_across_an_edge_is_put_on_the_edge_of_its_own_face(box, reference_x):
    keeper = PatchKeeper(box, reference_x, 60.0)
    x = reference_x.copy()
    # the thumb's contact (x+ face, at the corner y = +25 mm, z = -50 mm) moved onto the y+ face
    point, face = _face_of(box, [0.020, 0.0251, -0.040])
    assert box.object.face_normals[face[0]] @ [0, 1, 0] > 0.999
    x[:DIM] = box.chart.inverse(point, face)[0]
    X = np.stack([reference_x, x])
    kept = keeper(X)
    assert keeper.moved == 1
    assert np.array_equal(kept[0], reference_x)  # on its patches: unchanged, bit for bit
    assert np.array_equal(kept[1, DIM:], x[DIM:])  # the other contacts and the palm too
    s = box.chart.map(kept[1, :DIM][None])
    assert np.allclose(s.normals[0], [1, 0, 0], atol=1e-12)  # back on the x+ face
    # the nearest point of the x+ face to (20, 25, -40) mm is on its edge, (22.5, 25, -40) mm
    assert np.linalg.norm(s.points[0] - [0.0225, 0.025, -0.040]) <= 1.5 * INSET
    assert np.array_equal(keeper(kept), kept)  # kept candidates stay as they are


def test_a_kept_candidate_scores_as_an_ordinary_candidate(box, reference_x):
    keeper = PatchKeeper(box, reference_x, 60.0)
    rng = np.random.default_rng(0)
    X = np.tile(reference_x, (40, 1))
    X[:, : F * DIM] += rng.normal(0, 0.004, (40, F * DIM)) * (box.upper - box.lower)[: F * DIM]
    X = np.clip(X, box.lower, box.upper)
    kept = keeper(X)
    assert keeper.moved > 20  # on the edges, about half the steps leave the face
    labels = keeper.labels
    faces = box.chart.map(kept[:, : F * DIM].reshape(-1, DIM)).faces.reshape(40, F)
    assert np.array_equal(labels[faces], np.tile(keeper.finger_patches, (40, 1)))
    eps_free = hand_free_epsilons(box, X[:, : F * DIM])  # the contacts' own epsilon
    eps_kept = hand_free_epsilons(box, kept[:, : F * DIM])
    assert np.median(eps_kept) > 0.25 > 0.05 > np.median(eps_free)  # 0.30 against 0.01
    assert box.evaluate(kept[0]).quality == box.evaluate_batch(kept[:1]).quality[0]


def _search(box, start, patches, seen, budget=252, seed=1):
    def objective(X):
        seen.append(np.array(X))
        return box.evaluate_batch(X).quality

    settings = OptimizerConfig(method="cmaes", max_evaluations=budget, swarm_size=42,
                               cma_sigma=0.005, contact_patches=patches)
    problem = BoxProblem(box.lower, box.upper, objective, budget=budget, seeds=start[None],
                         evaluator=box)
    return run_method(problem, settings, np.random.default_rng(seed))


def test_the_search_keeps_every_contact_on_its_start_patch(box, reference_x):
    keeper = PatchKeeper(box, reference_x, 60.0)
    runs = {}
    for patches in (None, 60.0):
        seen: list[np.ndarray] = []
        result = _search(box, reference_x, patches, seen)
        X = np.vstack(seen)
        faces = box.chart.map(X[:, : F * DIM].reshape(-1, DIM)).faces.reshape(len(X), F)
        runs[patches] = (result, np.mean(keeper.labels[faces] == keeper.finger_patches))
    assert runs[60.0][1] == 1.0  # every candidate scored
    assert runs[None][1] < 0.95  # free contacts fall off the edges
    result = runs[60.0][0]
    assert box.evaluate(result.x).quality == pytest.approx(result.quality, abs=1e-12)


def test_the_kept_search_is_deterministic_and_off_by_default(box, reference_x):
    a = _search(box, reference_x, 60.0, [], budget=126)
    b = _search(box, reference_x, 60.0, [], budget=126)
    assert np.array_equal(a.x, b.x) and a.quality == b.quality
    assert OptimizerConfig(method="cmaes").contact_patches is None
    with pytest.raises(ValueError):
        OptimizerConfig(method="cmaes", contact_patches=180.0)


def test_a_fallback_start_gets_its_own_patches(box, reference_x):
    """Nothing is feasible: the search falls back to the second seed, whose contacts sit on
    other patches; its palm repair scores it first, as it is, and its run keeps its patches."""
    fallback = reference_x.copy()
    order = [3, 4, 0, 1, 2]  # the thumb's contact on the x- face, and so on
    fallback[: F * DIM] = reference_x[: F * DIM].reshape(F, DIM)[order].ravel()
    seen: list[np.ndarray] = []

    def objective(X):
        seen.append(np.array(X))
        return np.full(len(X), -5.0)  # never feasible

    settings = OptimizerConfig(method="cmaes", max_evaluations=400, swarm_size=12,
                               cma_sigma=0.005, contact_patches=60.0, palm_repair=24,
                               fallback_after=120)
    problem = BoxProblem(box.lower, box.upper, objective, budget=400,
                         seeds=np.stack([reference_x, fallback]), evaluator=box)
    result = run_method(problem, settings, np.random.default_rng(2))
    assert result.info["fallbacks_used"] == 1
    firsts = [i for i, X in enumerate(seen) if len(X) == 1]
    assert len(firsts) == 2  # each start scored alone by its palm repair
    assert np.allclose(seen[firsts[1]][0], fallback, rtol=0, atol=1e-12)  # (the unit box's
    # round trip aside)
    keeper = PatchKeeper(box, fallback, 60.0)
    X = np.vstack(seen[firsts[1]:])
    faces = box.chart.map(X[:, : F * DIM].reshape(-1, DIM)).faces.reshape(len(X), F)
    assert np.array_equal(keeper.labels[faces], np.tile(keeper.finger_patches, (len(X), 1)))


def test_an_ipop_restart_keeps_the_best_grasps_patches(box, reference_x):
    """A flat objective makes ``cma`` stop and restart from the best point it asked for, whose
    own contacts (before the keeper) often lie across an edge: the restarted runs keep the
    patches of the kept best grasp, which are the start's."""
    keeper = PatchKeeper(box, reference_x, 60.0)
    seen: list[np.ndarray] = []

    def flat(X):
        seen.append(np.array(X))
        return np.zeros(len(X))

    settings = OptimizerConfig(method="cmaes", max_evaluations=600, swarm_size=12,
                               cma_sigma=0.005, contact_patches=60.0)
    problem = BoxProblem(box.lower, box.upper, flat, budget=600, seeds=reference_x[None],
                         evaluator=box)
    result = run_method(problem, settings, np.random.default_rng(4))
    assert result.info["restarts"] >= 1
    X = np.vstack(seen)
    faces = box.chart.map(X[:, : F * DIM].reshape(-1, DIM)).faces.reshape(len(X), F)
    assert np.array_equal(keeper.labels[faces], np.tile(keeper.finger_patches, (len(X), 1)))

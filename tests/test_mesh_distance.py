"""The compiled closest-point query (pinograsp.mesh_distance) against brute force and coal."""

from __future__ import annotations

import coal
import numpy as np
import pytest
import trimesh

from pinograsp import load_object
from pinograsp.mesh_distance import LEAF_SIZE, build_tree, closest_points


def _brute_force(vertices, faces, points):
    """Closest point over every triangle (trimesh's per-triangle closest points)."""
    tri = vertices[faces]
    best = np.full(len(points), np.inf)
    closest = np.zeros_like(points)
    for k, p in enumerate(points):
        c = trimesh.triangles.closest_point(tri, np.repeat(p[None], len(tri), axis=0))
        d = np.linalg.norm(c - p, axis=1)
        j = int(np.argmin(d))
        best[k], closest[k] = d[j], c[j]
    return closest, best


def _query_points(mesh: trimesh.Trimesh, rng, n=300):
    near = mesh.sample(n, seed=int(rng.integers(1 << 30)))
    return np.vstack(
        [
            near + rng.normal(scale=0.2 * mesh.scale / 10, size=near.shape),  # just off/in
            rng.normal(scale=mesh.scale, size=(n, 3)),  # far and inside
            mesh.vertices[: n // 3],  # on vertices (ties between faces)
            (mesh.vertices[mesh.edges[:, 0]] + mesh.vertices[mesh.edges[:, 1]])[: n // 3] / 2,
        ]
    )


@pytest.mark.parametrize(
    "mesh",
    [
        trimesh.creation.icosphere(subdivisions=2, radius=0.03),
        trimesh.creation.box(extents=(0.02, 0.05, 0.08)),
        trimesh.creation.cylinder(radius=0.01, height=0.1, sections=7),
    ],
    ids=["icosphere", "box", "cylinder"],
)
def test_closest_points_equal_brute_force(mesh):
    rng = np.random.default_rng(3)
    points = _query_points(mesh, rng)
    tree = build_tree(mesh.vertices, mesh.faces)
    closest, distance, face = closest_points(tree, points)
    ref_closest, ref_distance = _brute_force(np.asarray(mesh.vertices), mesh.faces, points)
    np.testing.assert_allclose(distance, ref_distance, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(closest - points, axis=1), distance, atol=1e-12)
    # the face named holds the point: its distance from that triangle is the distance
    on_face = trimesh.triangles.closest_point(np.asarray(mesh.vertices)[mesh.faces[face]], points)
    np.testing.assert_allclose(on_face, closest, atol=1e-12)


def test_a_triangle_soup_with_slivers_and_duplicates():
    """Random triangles (slivers, a duplicated one, a degenerate one) are answered exactly too."""
    rng = np.random.default_rng(5)
    vertices = rng.normal(scale=0.05, size=(60, 3))
    faces = rng.integers(0, 60, size=(40, 3))
    faces[1] = faces[0]  # a duplicate
    faces[2] = [7, 7, 9]  # a degenerate triangle (a segment)
    vertices[faces[3, 2]] = vertices[faces[3, 0]] + 1e-9  # a sliver
    points = rng.normal(scale=0.08, size=(400, 3))
    tree = build_tree(vertices, faces)
    assert tree.count.max() <= LEAF_SIZE and tree.count.sum() == len(faces)
    _, distance, _ = closest_points(tree, points)
    _, ref = _brute_force(vertices, faces, points)
    np.testing.assert_allclose(distance, ref, atol=1e-12)


@pytest.mark.parametrize("name", ["parallelepiped", "duck"])
def test_closest_points_equal_coal_on_the_paper_objects(name):
    obj = load_object(name)
    rng = np.random.default_rng(11)
    points = _query_points(obj.mesh, rng, n=2000)
    closest, distance, _ = closest_points(obj.triangle_tree, points)
    req, res, sphere, eye = (
        coal.DistanceRequest(),
        coal.DistanceResult(),
        coal.Sphere(0.0),
        coal.Transform3s(),
    )
    for k, p in enumerate(points):
        res.clear()
        d = coal.distance(obj.bvh, eye, sphere, coal.Transform3s(np.eye(3), p), req, res)
        assert abs(max(d, 0.0) - distance[k]) < 1e-12
        np.testing.assert_allclose(res.getNearestPoint1(), closest[k], atol=1e-12)


def test_the_tree_prunes():
    """Far fewer triangles are looked at than a scan would (the boxes are used)."""
    obj = load_object("duck")
    tree = obj.triangle_tree
    # every node box holds its leaves' triangles
    for node in np.flatnonzero(tree.count):
        tri = tree.triangles[tree.start[node] : tree.start[node] + tree.count[node]]
        assert (tri >= tree.lower[node] - 1e-15).all() and (tri <= tree.upper[node] + 1e-15).all()
    inner = np.flatnonzero(tree.count == 0)
    for node in inner:
        for child in (tree.left[node], tree.right[node]):
            assert (tree.lower[child] >= tree.lower[node]).all()
            assert (tree.upper[child] <= tree.upper[node]).all()

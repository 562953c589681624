"""Objects: built-ins, COM frame, normals, exact signed distance, and every loading error."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh
from _reference_geometry import unsigned_distance, winding_number
from conftest import assert_close

from pinograsp.builtin_objects import make_duck, make_parallelepiped
from pinograsp.errors import MeshError, MissingFileError, UnknownNameError
from pinograsp.objects import MeshWarning, available_objects, load_object
from pinograsp.resources import objects_dir


def test_builtins_are_closed_and_sized():
    box = load_object("parallelepiped")
    assert len(box.faces) == 1880 and box.is_closed
    assert_close(box.mesh.extents, [0.045, 0.05, 0.1], 1e-15, "box extents [m]")
    duck = load_object("duck")
    assert len(duck.faces) == 2056 and duck.is_closed and duck.mesh.euler_number == 2
    assert 0.09 < duck.mesh.extents.max() < 0.12  # about 10 cm long
    assert available_objects() == ["duck", "parallelepiped"]


def test_shipped_files_match_the_generators():
    for name, make in (("parallelepiped", make_parallelepiped), ("duck", make_duck)):
        data = np.load(objects_dir() / f"{name}.npz")
        v, f = make()
        assert np.array_equal(data["faces"], f)
        # the shipped file is the data; the generator's trigonometry may differ in the last bit
        # from one CPU's vector math to another's (1e-16 m measured), never more
        assert_close(data["vertices"], v, 1e-15, f"{name} vertices [m]")


@pytest.mark.parametrize("name", ["parallelepiped", "duck"])
def test_com_frame_normals_and_sizes(name):
    obj = load_object(name)
    assert_close(obj.mesh.center_mass, np.zeros(3), 1e-15, "COM at the origin")
    assert obj.volume > 0
    # outward: the normal of every face points away from the (star-shaped) object's COM
    assert np.all(np.einsum("ij,ij->i", obj.face_normals, obj.mesh.triangles_center) > 0)
    assert obj.max_radius == pytest.approx(np.linalg.norm(obj.vertices, axis=1).max())
    assert_close(
        np.linalg.norm(obj.vertex_normals, axis=1), np.ones(len(obj.vertices)), 1e-12, "unit"
    )


def test_scale_and_millimetre_files(tmp_path):
    mesh = trimesh.creation.box(extents=(45, 50, 100))  # a millimetre file
    path = tmp_path / "box_mm.stl"
    mesh.export(path)
    with pytest.raises(MeshError, match=r"probably wrong units; scale=0.001 would make it"):
        load_object(path)
    obj = load_object(path, scale=0.001)
    assert_close(obj.mesh.extents, [0.045, 0.05, 0.1], 1e-9, "scaled extents")
    assert obj.name == "box_mm" and obj.scale == 0.001


def test_signed_distance_exact_on_box():
    obj = load_object("parallelepiped")
    half = np.array([0.0225, 0.025, 0.05])
    rng = np.random.default_rng(0)
    x = np.vstack(
        [
            rng.uniform(-3 * half, 3 * half, size=(2000, 3)),  # mostly outside
            rng.uniform(-half, half, size=(1000, 3)),  # inside, down to the centre
            np.zeros((1, 3)),
        ]
    )
    q = np.abs(x) - half
    exact = np.linalg.norm(np.maximum(q, 0), axis=1) + np.minimum(q.max(axis=1), 0)
    assert_close(obj.signed_distance(x), exact, 1e-12, "box signed distance")
    assert exact.min() == pytest.approx(-0.0225)  # the centre: half the smallest size deep


def test_signed_distance_exact_on_sphere_mesh(tmp_path):
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=0.05)
    path = tmp_path / "sphere.ply"
    mesh.export(path)
    obj = load_object(path)
    rng = np.random.default_rng(1)
    d = rng.normal(size=(400, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    x = d * rng.uniform(0.0, 0.1, size=(400, 1))  # from the centre (r = 0) to twice the radius
    x = np.vstack([x, obj.vertices[:20] * 1.0000001, obj.vertices[:20] * 0.9999999])
    ref = unsigned_distance(x, obj.vertices, obj.faces)
    inside = winding_number(x, obj.vertices, obj.faces) > 0.5
    expected = np.where(inside, -ref, ref)
    assert_close(obj.signed_distance(x), expected, 1e-12, "sphere-mesh signed distance")
    assert_close(
        obj.sphere_signed_distance(x, 0.01), expected - 0.01, 1e-12, "sphere queries (r = 1 cm)"
    )


def test_closest_points_on_surface_with_outward_normals():
    obj = load_object("duck")
    x = np.random.default_rng(2).uniform(-0.08, 0.08, size=(300, 3))
    surface, dist = obj.closest_points(x)
    assert_close(np.abs(obj.signed_distance(surface.points)), np.zeros(300), 1e-12, "on surface")
    assert_close(np.linalg.norm(surface.points - x, axis=1), dist, 1e-12, "distances")
    assert_close(surface.normals, obj.face_normals[surface.faces], 0, "face normals")


# ---------------------------------------------------------------------- bad input
def test_unknown_name_and_missing_file(tmp_path):
    with pytest.raises(
        UnknownNameError, match="unknown object 'cube'; available: duck, parallelepiped"
    ):
        load_object("cube")
    with pytest.raises(MissingFileError, match="mesh file not found: .*nothere.stl"):
        load_object(tmp_path / "nothere.stl")


def test_unreadable_file(tmp_path):
    path = tmp_path / "broken.stl"
    path.write_bytes(b"solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0\n")
    with pytest.raises(MeshError, match="broken"):
        load_object(path)


def test_not_a_triangle_surface(tmp_path):
    path = tmp_path / "cloud.ply"
    trimesh.PointCloud(np.random.default_rng(0).normal(size=(50, 3)) * 0.05).export(path)
    with pytest.raises(MeshError, match="not a triangle surface"):
        load_object(path)


def test_several_bodies(tmp_path):
    a = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    b = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    b.apply_translation([0.1, 0, 0])
    path = tmp_path / "two.stl"
    trimesh.util.concatenate([a, b]).export(path)
    with pytest.raises(MeshError, match="has 2 separate bodies"):
        load_object(path)


def test_open_mesh_warns(tmp_path):
    mesh = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    mesh.update_faces(np.arange(len(mesh.faces)) > 1)  # drop two triangles: a hole
    path = tmp_path / "open.ply"
    mesh.export(path)
    with pytest.warns(
        MeshWarning, match="not a closed surface: its frame origin is the area centroid"
    ):
        obj = load_object(path)
    assert not obj.is_closed


def test_degenerate_faces_removed_with_warning(tmp_path):
    mesh = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    faces = np.vstack([mesh.faces, [[0, 0, 1]]])  # a zero-area triangle
    path = tmp_path / "degenerate.ply"
    trimesh.Trimesh(mesh.vertices, faces, process=False).export(path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        obj = load_object(path)
    assert any("removed 1 degenerate faces" in str(w.message) for w in caught)
    assert len(obj.faces) == 12 and obj.is_closed


def test_tiny_object_says_which_scale(tmp_path):
    path = tmp_path / "tiny.stl"
    trimesh.creation.box(extents=(0.0001, 0.0001, 0.0002)).export(path)
    with pytest.raises(MeshError, match=r"scale=1000 would make it"):
        load_object(path)


def test_bad_scale():
    with pytest.raises(MeshError, match="scale must be a positive number"):
        load_object("duck", scale=-1)


# ---------------------------------------------------------------------- robustness catalogue
def test_half_flipped_box_is_made_consistent_and_outward(tmp_path):
    """A watertight box with every other face flipped: the winding is repaired (and the whole
    inverted if it ends inwards) before the closed-surface test, and the repairs are recorded."""
    box = trimesh.creation.box(extents=(0.1, 0.06, 0.04))
    faces = box.faces.copy()
    faces[::2] = faces[::2, ::-1]
    path = tmp_path / "flipped.stl"
    trimesh.Trimesh(box.vertices, faces, process=False).export(path)
    with pytest.warns(MeshWarning, match="made the face winding consistent"):
        obj = load_object(path)
    assert obj.is_closed and obj.mesh.volume > 0
    assert_close(obj.mesh.volume, 0.1 * 0.06 * 0.04, 1e-9, "volume (STL stores float32)")
    assert any("consistent" in r for r in obj.repairs)
    # every face normal points away from the centre (outward)
    assert np.all(np.einsum("ij,ij->i", obj.face_normals, obj.mesh.triangles_center) > 0)


def test_non_finite_vertices_are_named(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.04)
    v = sphere.vertices.copy()
    v[7] = np.nan
    v[20, 1] = np.inf
    path = tmp_path / "nan.obj"
    trimesh.Trimesh(v, sphere.faces, process=False).export(path)
    with pytest.raises(MeshError, match=r"2 vertices have NaN or infinite coordinates .*7, 20"):
        load_object(path)


def test_paths_and_empty_files_get_their_own_messages(tmp_path):
    with pytest.raises(MissingFileError, match="mesh file not found: .*models/mug"):
        load_object(tmp_path / "models" / "mug")  # a path without extension, not a name
    empty = tmp_path / "empty.stl"
    empty.write_bytes(b"")
    with pytest.raises(MeshError, match="empty.stl"):
        load_object(empty)
    assert load_object("parallelepiped").repairs == ()


def _damaged_mesh(rng: np.random.Generator):
    """A random closed mesh with random damage: holes, flipped faces, NaNs, duplicate faces,
    slivers, scale errors."""
    mesh = [
        lambda: trimesh.creation.icosphere(subdivisions=int(rng.integers(1, 3)), radius=0.04),
        lambda: trimesh.creation.box(extents=rng.uniform(0.02, 0.1, 3)),
        lambda: trimesh.creation.cylinder(radius=0.02, height=0.08, sections=12),
    ][int(rng.integers(3))]()
    v, f = np.array(mesh.vertices), np.array(mesh.faces)
    for _ in range(int(rng.integers(0, 4))):
        kind = int(rng.integers(6))
        if kind == 0 and len(f) > 4:  # holes
            f = np.delete(f, rng.choice(len(f), size=int(rng.integers(1, 3)), replace=False), 0)
        elif kind == 1:  # flipped faces
            idx = rng.random(len(f)) < 0.3
            f[idx] = f[idx, ::-1]
        elif kind == 2:  # a NaN or infinity
            v[int(rng.integers(len(v))), int(rng.integers(3))] = rng.choice([np.nan, np.inf])
        elif kind == 3:  # duplicate faces
            f = np.vstack([f, f[rng.choice(len(f), size=3)]])
        elif kind == 4:  # slivers / degenerate faces
            a = int(rng.integers(len(v)))
            f = np.vstack([f, [[a, a, (a + 1) % len(v)]]])
        else:  # wrong units
            v = v * rng.choice([1000.0, 0.001])
    return v, f


def _damaged_meshes_load_or_fail_clearly(tmp_path, count: int) -> None:
    rng = np.random.default_rng(2026)
    outcomes = {"loaded": 0, "refused": 0}
    for k in range(count):
        v, f = _damaged_mesh(rng)
        path = tmp_path / f"m{k % 7}.{'obj' if k % 2 else 'ply'}"
        trimesh.Trimesh(v, f, process=False).export(path)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", MeshWarning)
                obj = load_object(path)
        except (MeshError, MissingFileError) as exc:
            assert str(exc) and "Traceback" not in str(exc)
            outcomes["refused"] += 1
            continue
        # a mesh that loads passes every check
        assert np.isfinite(obj.vertices).all() and len(obj.faces) > 0
        assert 0.01 <= float(np.linalg.norm(obj.mesh.extents)) <= 3.0
        if obj.is_closed:
            assert obj.mesh.volume > 0 and abs(obj.mesh.center_mass).max() < 1e-9
        outcomes["loaded"] += 1
    assert outcomes["loaded"] > 0 and outcomes["refused"] > 0


def test_damaged_meshes_fuzz_1000(tmp_path):
    """1,000 randomly damaged meshes: each loads and passes every check, or fails clearly."""
    _damaged_meshes_load_or_fail_clearly(tmp_path, 1000)


@pytest.mark.parametrize("name", ["parallelepiped", "duck"])
def test_the_hull_planes_bound_the_signed_distance_from_below(name):
    obj = load_object(name)
    rng = np.random.default_rng(1)
    x = rng.uniform(-1.5, 1.5, size=(3000, 3)) * obj.max_radius
    lower, exact = obj.distance_lower_bound(x), obj.signed_distance(x)
    assert (lower <= exact + 1e-12).all()
    assert (exact[lower > 0] > 0).all() and (lower > 0).mean() > 0.3
    if name == "parallelepiped":  # convex: beside a face the bound is the distance itself
        face = x[np.abs(x[:, 1:]).max(axis=1) < 0.5 * obj.mesh.bounds[1, 1:].min()]
        face = face[face[:, 0] > obj.mesh.bounds[1, 0]]
        assert len(face) > 10
        np.testing.assert_allclose(obj.distance_lower_bound(face), obj.signed_distance(face))


def test_segment_distances_decide_as_dense_sampling_does():
    """segments_min_signed_distance (the hull planes' broad phase, then branch and bound): every
    segment it certifies stays at least the threshold away (less the resolution, 0.25 mm, where
    the branch and bound decides; exactly where the broad phase does), and every segment that
    dense sampling finds closer than the threshold by more than the resolution is flagged."""
    duck = load_object("duck")
    rng = np.random.default_rng(2)
    centre = rng.uniform(-1.3, 1.3, size=(400, 3)) * duck.max_radius
    direction = rng.normal(size=(400, 3))
    direction *= rng.uniform(0.005, 0.03, size=(400, 1)) / np.linalg.norm(direction, axis=1)[:, None]
    p0, p1 = centre - direction, centre + direction
    threshold = rng.uniform(0.0, 0.01, size=400)
    found = duck.segments_min_signed_distance(p0, p1, threshold)
    t = np.linspace(0, 1, 600)
    dense = np.array(
        [duck.signed_distance(a + t[:, None] * (b - a)).min() for a, b in zip(p0, p1, strict=True)]
    )
    certified = found >= threshold
    assert 50 < certified.sum() < 390  # both verdicts occur
    assert (dense[certified] >= threshold[certified] - 2.5e-4).all()
    broad = duck.segments_distance_lower_bound(p0, p1) >= threshold
    assert broad.sum() > 20 and (dense[broad] >= threshold[broad]).all()

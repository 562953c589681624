"""The object as MuJoCo collides it: a concave object collides as itself, not as its hull."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import trimesh
from _sim_hands import cartesian_hand, mesh_object, u_shape

from pinograsp.errors import MeshError
from pinograsp.objects import load_object
from pinograsp.sim.decomposition import convex_pieces, is_convex, object_inertia
from pinograsp.sim.mjcf import build_scene
from pinograsp.spatial import PalmPose


@pytest.fixture(scope="module")
def u_object(tmp_path_factory):
    return u_shape(tmp_path_factory.mktemp("u"))


def _touches(hand, obj, pieces, tip):
    """Does a fingertip sphere centred at ``tip`` (object frame) collide with the pieces?"""
    scene = build_scene(hand, pieces, object_inertia(obj, 0.1), palm=PalmPose.identity())
    data = mujoco.MjData(scene.model)
    data.qpos[:] = scene.hand_qpos(np.asarray(tip, float))
    data.qpos[scene.object_qpos + 3] = 1.0
    mujoco.mj_forward(scene.model, data)
    return data.ncon > 0


def test_a_concave_object_collides_as_itself_not_as_its_hull(u_object, tmp_path, monkeypatch):
    monkeypatch.setenv("PINOGRASP_CACHE", str(tmp_path))
    hand = cartesian_hand(tmp_path, np.zeros((1, 3)), radius=0.005)
    assert not is_convex(u_object)
    pieces = convex_pieces(u_object, "auto")
    assert len(pieces) >= 2
    hull = convex_pieces(u_object, "hull")
    in_notch = [0.0, 0.0, 0.02]  # 15 mm from the notch's walls and 25 mm above its floor
    in_material = [-0.03, 0.0, 0.02]
    assert not _touches(hand, u_object, pieces, in_notch)
    assert _touches(hand, u_object, hull, in_notch)  # the hull fills the notch
    assert _touches(hand, u_object, pieces, in_material)
    # the pieces cover the object: their volumes add up to it within CoACD's approximation
    volume = sum(trimesh.Trimesh(v, f).convex_hull.volume for v, f in pieces)
    assert volume == pytest.approx(u_object.volume, rel=0.15)


def test_decomposition_is_cached_and_reproducible(u_object, tmp_path, monkeypatch):
    monkeypatch.setenv("PINOGRASP_CACHE", str(tmp_path))
    first = convex_pieces(u_object, "coacd")
    assert list((tmp_path / "decompositions").glob("*.npz"))
    again = convex_pieces(u_object, "coacd")
    fresh = convex_pieces(u_object, "coacd", use_cache=False)
    for (v1, f1), (v2, f2), (v3, _) in zip(first, again, fresh, strict=True):
        assert np.array_equal(v1, v2) and np.array_equal(f1, f2)
        assert np.allclose(v1, v3)


def test_a_convex_object_is_its_own_hull():
    box = load_object("parallelepiped")
    pieces = convex_pieces(box)
    assert len(pieces) == 1
    assert trimesh.Trimesh(*pieces[0]).volume == pytest.approx(box.volume, rel=1e-9)


def test_inertia_of_a_box():
    box = load_object("parallelepiped")
    a, b, c = box.mesh.extents
    mass, inertia = object_inertia(box, 0.1)
    expected = 0.1 / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    assert np.allclose(np.diag(inertia), expected, rtol=1e-9)
    with pytest.raises(MeshError, match="mass"):
        object_inertia(box, 0.0)


def test_an_open_mesh_is_refused(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.03)
    sphere.update_faces(np.arange(len(sphere.faces)) != 0)
    with pytest.warns(UserWarning):
        obj = mesh_object(tmp_path, sphere, "open_sphere")
    with pytest.raises(MeshError, match="not a closed surface"):
        convex_pieces(obj)

"""The optional meshcat view: the geometry it draws is where the evaluator's hand is."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.seed import find_seed_grasp
from pinograsp.viz3d import hand_geometry_model, pyramid_segments


@pytest.fixture(scope="module")
def grasp(dlr):
    obj = load_object("parallelepiped")
    with GraspEvaluator(dlr, obj, make_chart("direction", obj), Objective("weighted")) as ev:
        seed = find_seed_grasp(ev, np.random.default_rng(4), max_poses=600)
    return dlr, obj, seed.result


def test_geometry_model_places_the_fingertips_where_the_evaluator_does(grasp):
    hand, _, result = grasp
    geometry = hand_geometry_model(hand)
    assert geometry.ngeoms == len(hand.collision_shapes)
    data, gdata = hand.model.createData(), geometry.createData()
    pin.forwardKinematics(hand.model, data, result.q)
    pin.updateGeometryPlacements(hand.model, data, geometry, gdata)
    R, t = result.palm.rotation, result.palm.position  # the view's root node carries the palm
    tips = [
        R @ gdata.oMg[k].translation + t
        for k, s in enumerate(hand.collision_shapes)
        if s.is_fingertip
    ]
    np.testing.assert_allclose(tips, hand.tip_positions(result.q, result.palm), atol=1e-12)
    for tip, contact in zip(tips, result.contacts, strict=True):  # spheres touch at the contacts
        assert np.linalg.norm(tip - contact.point) == pytest.approx(hand.fingertip_radius, abs=1e-3)


def test_pyramid_edges_open_away_from_the_surface(grasp):
    _, _, result = grasp
    segments = pyramid_segments(result, mu=0.4, num_edges=8, length=0.01)
    assert segments.shape == (5 * 8, 2, 3)
    normals = np.repeat([c.normal for c in result.contacts], 8, axis=0)
    along = np.einsum("ij,ij->i", segments[:, 1] - segments[:, 0], normals)
    np.testing.assert_allclose(along, 0.01, rtol=1e-12)  # unit normal component, outwards


def test_show_grasp_draws_a_scene(grasp):
    meshcat = pytest.importorskip("meshcat")
    from pinograsp.viz3d import show_grasp

    hand, obj, result = grasp
    viewer = meshcat.Visualizer()  # a local server; the scene is sent to it
    empty = len(viewer.static_html())
    view = show_grasp(hand, obj, result, viewer=viewer)
    assert view.viewer is viewer
    assert len(viewer.static_html()) > empty + 50_000  # the mesh, the hand and the contacts


def test_without_meshcat_the_error_says_what_to_install(grasp, monkeypatch):
    import builtins

    from pinograsp.errors import PinograspError
    from pinograsp.viz3d import _require_meshcat, show_grasp

    real_import = builtins.__import__

    def no_meshcat(name, *args, **kwargs):
        if name == "meshcat" or name.startswith("meshcat."):
            raise ImportError("No module named 'meshcat'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_meshcat)
    with pytest.raises(PinograspError, match=r"pip install 'pinograsp\[viz\]'"):
        _require_meshcat()
    hand, obj, result = grasp
    with pytest.raises(PinograspError, match="needs meshcat"):  # what the notebook cell prints
        show_grasp(hand, obj, result)

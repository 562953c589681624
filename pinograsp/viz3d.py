"""Interactive 3-D view of a grasp in meshcat (optional: ``pip install 'pinograsp[viz]'``).

The hand is drawn by Pinocchio's ``MeshcatVisualizer`` (the ecosystem's convention) from a
geometry model of the hand's collision shapes (capsules, fingertip spheres, palm boxes: what
pinograsp checks, so the view shows exactly what the evaluator sees); the object mesh, the contact
points and the friction pyramids are meshcat objects. Everything is shown in the object frame
(origin at the COM): the hand's root node carries the palm pose.

In Jupyter::

    from pinograsp.viz3d import show_grasp
    view = show_grasp(hand, obj, result)   # result: an EvaluationResult
    view.viewer.jupyter_cell()             # or view.viewer.static_html() for a file

The static matplotlib figures of :mod:`pinograsp.viz` need none of this.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .contact import DEFAULT_MU, DEFAULT_NUM_EDGES, friction_pyramid
from .errors import PinograspError

ROOT = "pinograsp"


def _require_meshcat():
    try:
        import meshcat  # noqa: F401
        from pinocchio.visualize import MeshcatVisualizer
    except ImportError as exc:
        raise PinograspError(
            "the interactive 3-D view needs meshcat: pip install 'pinograsp[viz]' "
            "(the static figures of pinograsp.viz work without it)"
        ) from exc
    return MeshcatVisualizer


def hand_geometry_model(hand) -> pin.GeometryModel:
    """A Pinocchio geometry model of the hand's collision shapes (one object per shape)."""
    model = pin.GeometryModel()
    for shape in hand.collision_shapes:
        geometry_object = pin.GeometryObject(
            shape.name,
            int(shape.joint_id),
            pin.SE3(np.asarray(shape.placement, dtype=float)),
            shape.geometry,
        )
        colour = (0.85, 0.45, 0.2, 1.0) if shape.is_fingertip else (0.6, 0.6, 0.65, 1.0)
        geometry_object.meshColor = np.array(colour)
        model.addGeometryObject(geometry_object)
    return model


def pyramid_segments(
    result, mu: float = DEFAULT_MU, num_edges: int = DEFAULT_NUM_EDGES, length: float = 0.015
):
    """(F * m, 2, 3) [m] start and end points of the friction pyramids' edges, drawn outwards.

    Each edge of a contact's pyramid (forces pointing into the object) is drawn from the contact
    point along minus the force, so the pyramid opens away from the surface.
    """
    points, normals = result.contact_points, result.contact_normals
    edges = friction_pyramid(normals, mu, num_edges)  # (F, m, 3), unit normal component
    starts = np.repeat(points, num_edges, axis=0)
    ends = starts - length * edges.reshape(-1, 3)
    return np.stack([starts, ends], axis=1)


def show_grasp(hand, obj, result, viewer=None, open: bool = False, mu: float = DEFAULT_MU):
    """Draw ``result`` (an EvaluationResult) in meshcat; returns the ``MeshcatVisualizer``.

    Args:
        hand, obj: the :class:`~pinograsp.hands.Hand` and
            :class:`~pinograsp.objects.GraspObject` of the grasp.
        result: the evaluated grasp (joint coordinates, palm pose, contacts).
        viewer: an existing ``meshcat.Visualizer`` (default: a new one, which starts a local
            meshcat server).
        open: open the viewer in a browser.
        mu: friction coefficient of the drawn pyramids.

    Raises:
        PinograspError: meshcat is not installed.
    """
    MeshcatVisualizer = _require_meshcat()  # first: a clear error without meshcat
    import meshcat.geometry as mg
    import meshcat.transformations as mt

    geometry = hand_geometry_model(hand)
    view = MeshcatVisualizer(hand.model, geometry, geometry)
    view.initViewer(viewer=viewer, open=open)
    view.loadViewerModel(rootNodeName=f"{ROOT}/hand")
    palm = np.eye(4)
    palm[:3, :3], palm[:3, 3] = result.palm.rotation, result.palm.position
    view.viewer[f"{ROOT}/hand"].set_transform(palm)
    view.display(np.asarray(result.q, dtype=float))

    scene = view.viewer[ROOT]
    scene["object"].set_object(
        mg.TriangularMeshGeometry(obj.vertices, obj.faces),
        mg.MeshLambertMaterial(color=0x6FA8DC, opacity=0.8, transparent=True),
    )
    for i, contact in enumerate(result.contacts):
        node = scene[f"contacts/{i}"]
        node.set_object(mg.Sphere(0.002), mg.MeshLambertMaterial(color=0xCC0000))
        node.set_transform(mt.translation_matrix(contact.point))
    segments = pyramid_segments(result, mu)
    scene["friction_pyramids"].set_object(
        mg.LineSegments(
            mg.PointsGeometry(segments.reshape(-1, 3).T),  # consecutive pairs: one edge each
            mg.LineBasicMaterial(color=0xCC0000),
        )
    )
    reach = 3.0 * float(np.linalg.norm(obj.vertices, axis=1).max()) + 0.1
    # the camera looks at the object's COM from a few object sizes away (meshcat's camera node is
    # y-up: its position is (x, z, -y) of the scene)
    view.viewer["/Cameras/default"].set_transform(np.eye(4))
    view.viewer["/Cameras/default/rotated/<object>"].set_property(
        "position", (reach * np.array([0.6, 0.5, 0.6])).tolist()
    )
    return view

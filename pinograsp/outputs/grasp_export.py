"""Grasp export for other tools: the grasps as JSON, and as posed hand + object meshes.

``grasps.json`` (writer ``json``) lists each grasp of the run (``final`` first, then ``initial``,
then with ``output.grasps`` k > 1 the run's k best distinct grasps as ``rank1`` ... ``rankk``)
with what a controller or a dataset needs and nothing pinograsp-specific: joint positions by URDF
joint name (mimic joints included) [rad or m], the palm pose in the object frame (position [m],
quaternion xyzw, and the 4 x 4 matrix), the contacts (finger, point [m], outward normal) and, where
the run planned it, the pre-grasp / grasp / squeeze joint positions (``docs/validation.md``).
``grasp_final.glb`` / ``grasp_final.obj`` (writers ``glb``, ``obj``) hold the object mesh and the
hand's collision shapes posed at the final grasp, in the object frame, for any mesh viewer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import write_json_atomic
from ..record import GraspRecord, RunRecord
from .base import OutputWriter, RunOutputs

#: the layout version of grasps.json
EXPORT_VERSION = 1


def grasp_entry(hand, label: str, grasp: GraspRecord) -> dict:
    """One grasp of grasps.json."""
    _, palm = grasp.configuration(hand)
    matrix = np.eye(4)
    matrix[:3, :3], matrix[:3, 3] = palm.rotation, palm.position
    entry = {
        "label": label,
        "quality": grasp.quality,
        "feasible": grasp.feasible,
        "joint_positions": dict(grasp.joint_positions),
        "palm_pose": {
            "position": list(grasp.palm_pose.position),
            "quaternion_xyzw": list(grasp.palm_pose.quaternion_xyzw),
            "matrix": matrix.tolist(),
        },
        "contacts": [c.model_dump() for c in grasp.contacts],
        "contact_groups": grasp.contact_groups,
    }
    if grasp.plan is not None:
        entry["plan"] = {
            k: grasp.plan[k] for k in ("pregrasp", "grasp", "squeeze", "forces_n") if k in grasp.plan
        }
    return entry


def grasp_export(hand, record: RunRecord) -> dict:
    """The grasps.json mapping of a run record."""
    grasps = [
        grasp_entry(hand, label, g)
        for label, g in (("final", record.final), ("initial", record.initial))
        if g is not None
    ]
    for rank, g in enumerate(record.grasps or [], start=1):  # output.grasps > 1
        entry = grasp_entry(hand, f"rank{rank}", g)
        if getattr(g, "validation", None) is not None:
            entry["validation"] = g.validation
        grasps.append(entry)
    return {
        "export_version": EXPORT_VERSION,
        "hand": record.hand,
        "object": record.object.name,
        "frame": "object (origin at the centre of mass) [m]",
        "holds_in_simulation": (record.validation or {}).get("holds"),
        "grasps": grasps,
    }


def _shape_mesh(shape):
    """A trimesh of one collision shape in its own frame."""
    import coal
    import trimesh

    g = shape.geometry
    if isinstance(g, coal.Sphere):
        return trimesh.creation.icosphere(subdivisions=2, radius=g.radius)
    if isinstance(g, coal.Capsule):
        return trimesh.creation.capsule(height=2 * g.halfLength, radius=g.radius, count=[12, 12])
    if isinstance(g, coal.Cylinder):
        return trimesh.creation.cylinder(radius=g.radius, height=2 * g.halfLength, sections=16)
    if isinstance(g, coal.Box):
        return trimesh.creation.box(extents=2 * np.asarray(g.halfSide))
    from ..errors import HandModelError

    raise HandModelError(f"collision shape {shape.name!r} ({type(g).__name__}) cannot be exported")


def posed_scene(hand, obj, q: np.ndarray, palm):
    """A trimesh.Scene: the object mesh and the hand's shapes at (q, palm), object frame."""
    import trimesh

    scene = trimesh.Scene()
    mesh = trimesh.Trimesh(obj.vertices, obj.faces, process=False)
    mesh.visual.face_colors = [150, 180, 220, 255]
    scene.add_geometry(mesh, node_name="object", geom_name="object")
    for shape, pose in zip(hand.collision_shapes, hand.collision_poses(q, palm), strict=True):
        part = _shape_mesh(shape)
        part.apply_transform(pose)
        part.visual.face_colors = [220, 120, 50, 255] if shape.is_fingertip else [160, 160, 170, 255]
        scene.add_geometry(part, node_name=shape.name, geom_name=shape.name)
    return scene


class GraspJsonWriter(OutputWriter):
    name = "json"

    def write(self, run: RunOutputs) -> list[Path]:
        path = Path(run.out_dir) / "grasps.json"
        write_json_atomic(path, grasp_export(run.setup.hand, run.record))
        return [path]


class _MeshWriter(OutputWriter):
    suffix = ""

    def write(self, run: RunOutputs) -> list[Path]:
        import trimesh

        from ..files import write_bytes_atomic

        final = run.record.require_final()
        q, palm = final.configuration(run.setup.hand)
        scene = posed_scene(run.setup.hand, run.setup.object, q, palm)
        path = Path(run.out_dir) / f"grasp_final.{self.suffix}"
        if self.suffix == "obj":  # one mesh: OBJ has no scene graph
            data = trimesh.util.concatenate(list(scene.dump())).export(file_type="obj")
        else:
            data = scene.export(file_type=self.suffix)
        write_bytes_atomic(path, data.encode() if isinstance(data, str) else data)
        return [path]


class GlbWriter(_MeshWriter):
    name = "glb"
    suffix = "glb"


class ObjWriter(_MeshWriter):
    name = "obj"
    suffix = "obj"

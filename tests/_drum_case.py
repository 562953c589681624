"""A grasp whose optimum is known: three planar fingers on the side of a drum.

Each finger has a yaw joint about the palm's z axis and a radial slide; with the palm fixed at the
drum's centre the contacts stay on the circle z = 0 of its side, their normals are horizontal, so
the linearised cones are alike (their first edge is vertical) and epsilon depends on the three
angles only. By symmetry its maximum is at equal spacing (120 degrees), a kink. Used by
tests/test_refinement.py and tools/refinement_evidence.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from pinograsp.charts import make_chart
from pinograsp.evaluation import GraspEvaluator
from pinograsp.hand_loading import load_hand
from pinograsp.objectives import Objective
from pinograsp.objects import load_object
from pinograsp.spatial import PalmPose

RADIUS = 0.04  # [m]
HEIGHT = 0.06  # [m]

_FINGER = """
<joint name="f{i}_yaw" type="revolute"><parent link="palm"/><child link="f{i}_l1"/>
<axis xyz="0 0 1"/><origin rpy="0 0 {yaw!r}"/>
<limit lower="-1.2" upper="1.2" effort="1" velocity="1"/></joint>
<link name="f{i}_l1"/>
<joint name="f{i}_radial" type="prismatic"><parent link="f{i}_l1"/><child link="f{i}_tip"/>
<axis xyz="1 0 0"/><limit lower="0.02" upper="0.08" effort="1" velocity="1"/></joint>
<link name="f{i}_tip"/>"""


def build_drum_case(directory: Path):
    """Write the hand and the drum into ``directory``; return (evaluator, grasp_at).

    ``grasp_at(degrees)`` is the candidate vector with the contacts at those angles (3,) on the
    drum's mid-height circle and the palm at the centre. The evaluator scores epsilon only.
    """
    directory = Path(directory)
    fingers = "".join(_FINGER.format(i=i, yaw=2 * np.pi * i / 3) for i in range(3))
    (directory / "planar3.urdf").write_text(
        f'<robot name="planar3"><link name="palm"/>{fingers}</robot>'
    )
    (directory / "planar3.yaml").write_text(
        "name: planar3\nurdf: planar3.urdf\nfingertip_radius: 0.008\nfingers:\n"
        + "".join(f"  - {{name: f{i}, tip_frame: f{i}_tip}}\n" for i in range(3))
        + "collision: {capsules: []}\n"
    )
    z = np.linspace(-HEIGHT / 2, HEIGHT / 2, 31)  # rings every 2 mm for the quadric fits
    profile = np.vstack(
        [[0, -HEIGHT / 2], np.column_stack([np.full_like(z, RADIUS), z]), [0, HEIGHT / 2]]
    )
    trimesh.creation.revolve(profile, sections=720).export(directory / "drum.stl")
    hand = load_hand(directory / "planar3.yaml")
    obj = load_object(directory / "drum.stl")
    ev = GraspEvaluator(
        hand, obj, make_chart("direction", obj), Objective("weighted", isotropy_weight=0.0)
    )

    def grasp_at(degrees) -> np.ndarray:
        th = np.radians(np.asarray(degrees, dtype=float))
        rays = 2 * RADIUS * np.column_stack([np.cos(th), np.sin(th), np.zeros_like(th)])
        surface, _ = obj.closest_points(rays)
        coords = ev.chart.inverse(surface.points, surface.faces)
        return ev.encode(coords, PalmPose(np.zeros(3), np.eye(3)))

    return ev, grasp_at


def contact_spacing(result) -> np.ndarray:
    """(3,) [deg] angular gaps between consecutive contacts of a drum grasp."""
    p = np.array([c.point for c in result.contacts])
    angles = np.sort(np.degrees(np.arctan2(p[:, 1], p[:, 0])) % 360)
    return np.diff(angles, append=angles[0] + 360)

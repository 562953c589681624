"""Test hands whose kinematics are written by hand, and test objects, for the simulation tests.

``cartesian_hand``: F fingers, each three slide joints (x, y, z of the palm frame) carrying a
fingertip sphere, the finger's base at ``bases[i]``: the fingertip centre is ``bases[i] + q_i``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
import yaml

import pinograsp as pg
from pinograsp.objects import load_object


def _inertial(mass: float = 0.01) -> str:
    return (
        f'<inertial><origin xyz="0 0 0"/><mass value="{mass}"/>'
        '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial>'
    )


def cartesian_hand(
    tmp: Path,
    bases: np.ndarray,
    radius: float = 0.01,
    travel: float = 0.1,
    capsules: list[dict] | None = None,
    boxes: list[dict] | None = None,
    name: str = "cartesian",
) -> pg.Hand:
    """Write and load a Cartesian test hand (URDF + metadata) in ``tmp``."""
    links = [f'<link name="palm">{_inertial(0.5)}</link>']
    joints = []
    fingers = []
    for i, b in enumerate(np.asarray(bases, float)):
        parent = "palm"
        for k, axis in enumerate(("1 0 0", "0 1 0", "0 0 1")):
            link = f"f{i}_l{k}"
            origin = " ".join(map(str, b)) if k == 0 else "0 0 0"
            links.append(f'<link name="{link}">{_inertial()}</link>')
            joints.append(
                f'<joint name="f{i}_j{k}" type="prismatic"><parent link="{parent}"/>'
                f'<child link="{link}"/><origin xyz="{origin}"/><axis xyz="{axis}"/>'
                f'<limit lower="{-travel}" upper="{travel}" effort="200" velocity="1"/></joint>'
            )
            parent = link
        links.append(f'<link name="f{i}_tip"/>')
        joints.append(
            f'<joint name="f{i}_tip_joint" type="fixed"><parent link="{parent}"/>'
            f'<child link="f{i}_tip"/><origin xyz="0 0 0"/></joint>'
        )
        fingers.append({"name": f"f{i}", "tip_frame": f"f{i}_tip"})
    urdf = tmp / f"{name}.urdf"
    urdf.write_text(f'<robot name="{name}">' + "".join(links + joints) + "</robot>")
    meta = {
        "name": name,
        "urdf": urdf.name,
        "fingertip_radius": radius,
        "fingers": fingers,
        "collision": {"capsules": capsules or [], "boxes": boxes or []},
    }
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(meta))
    return pg.load_hand(path)


def mesh_object(tmp: Path, mesh: trimesh.Trimesh, name: str):
    path = tmp / f"{name}.stl"
    mesh.export(path)
    return load_object(path)


def sphere_object(tmp: Path, radius: float = 0.03):
    return mesh_object(tmp, trimesh.creation.icosphere(subdivisions=4, radius=radius), "sphere")


def u_shape(tmp: Path):
    """A 'U' in the x-z plane, 2 cm thick along y: 8 cm wide and 6 cm tall, with a notch 4 cm wide
    and 4 cm deep from the top (x in [-2, 2] cm, z above -1 cm before the COM shift): concave."""
    outline = 0.01 * np.array(
        [[-4, -3], [4, -3], [4, 3], [2, 3], [2, -1], [-2, -1], [-2, 3], [-4, 3]], float
    )
    n = len(outline)
    vertices = np.array(
        [[x, y, z] for y in (-0.01, 0.01) for x, z in outline]
    )
    cap = [(0, 1, 4), (0, 4, 5), (1, 2, 3), (1, 3, 4), (0, 5, 6), (0, 6, 7)]
    faces = [tri for tri in cap] + [tuple(v + n for v in tri[::-1]) for tri in cap]
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, j + n, j), (i, i + n, j + n)]
    mesh = trimesh.Trimesh(vertices, np.array(faces), process=True)
    trimesh.repair.fix_normals(mesh)
    assert mesh.is_watertight and mesh.volume > 0
    return mesh_object(tmp, mesh, "u_shape")


def continuous_joint_model(tmp: Path):
    """A Pinocchio model of one continuous joint ``spin`` (JointModelRUBZ, nq = 2): a joint type
    the kinematics back-ends do not support."""
    import pinocchio as pin

    urdf = tmp / "cont.urdf"
    urdf.write_text(
        '<robot name="c"><link name="base"/><joint name="spin" type="continuous">'
        '<parent link="base"/><child link="l"/><axis xyz="0 0 1"/></joint><link name="l"/></robot>'
    )
    return pin.buildModelFromUrdf(str(urdf), mimic=True)

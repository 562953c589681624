"""Output writers: the registry, grasps.json that reproduces the grasp, posed meshes that a
viewer opens with the fingertips where the grasp puts them."""

import json

import numpy as np
import pytest
import trimesh

from pinograsp.config import validate_run_config
from pinograsp.contact_groups import contact_groups
from pinograsp.errors import ConfigError, UnknownNameError
from pinograsp.experiments import grasp_record, write_outputs
from pinograsp.outputs import WRITERS, get_writer
from pinograsp.record import write_run_record
from pinograsp.seed import find_seed_grasp
from pinograsp.setup import build_setup


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    """A run directory holding a real (seed) grasp of the box as its final grasp."""
    config = validate_run_config(
        {
            "feasibility": {"squeeze": False},
            "output": {"figures": False, "export": ["json", "glb", "obj"]},
        }
    )
    setup = build_setup(config)
    seed = find_seed_grasp(setup.evaluator, np.random.default_rng(4), max_poses=600)
    out = tmp_path_factory.mktemp("run")
    entry = grasp_record(setup, seed.result)
    record = {
        "name": "t", "hand": setup.hand.name, "object": {"name": setup.object.name}, "seed": 4,
        "method": "pso", "status": "completed", "initial": entry, "final": entry,
        "wall_time_s": 1.0,
    }
    record = write_run_record(out / "result.json", record)
    paths = write_outputs(setup, record, out)
    yield setup, seed.result, out, paths
    setup.evaluator.close()


def test_registry_and_config_name_the_writers():
    assert set(WRITERS) == {"figures", "json", "glb", "obj"}
    with pytest.raises(UnknownNameError, match="figures, glb, json, obj"):
        get_writer("usd")
    with pytest.raises(ConfigError, match="unknown output.export entry 'usd'; available: glb"):
        validate_run_config({"output": {"export": ["usd"]}})


def test_grasps_json_reproduces_the_grasp(finished_run):
    setup, result, out, paths = finished_run
    assert sorted(p.name for p in paths) == ["grasp_final.glb", "grasp_final.obj", "grasps.json"]
    data = json.loads((out / "grasps.json").read_text())
    assert [g["label"] for g in data["grasps"]] == ["final", "initial"]
    g = data["grasps"][0]
    hand = setup.hand
    q = hand.q_from_joint_positions(g["joint_positions"])
    np.testing.assert_allclose(q, result.q, atol=1e-12)
    T = np.array(g["palm_pose"]["matrix"])
    np.testing.assert_allclose(T[:3, :3], result.palm.rotation, atol=1e-12)
    # a consumer's forward kinematics: palm matrix x palm-frame tips = contact + r n
    tips = hand.tip_positions(q) @ T[:3, :3].T + T[:3, 3]
    points = np.array([c["point"] for c in g["contacts"]])
    normals = np.array([c["normal"] for c in g["contacts"]])
    np.testing.assert_allclose(tips, points + hand.fingertip_radius * normals, atol=1e-6)
    # which fingers press on the same side, every finger in exactly one group
    assert g["contact_groups"] == contact_groups(normals, [c["finger"] for c in g["contacts"]])
    assert sorted(sum(g["contact_groups"], [])) == sorted(c["finger"] for c in g["contacts"])


def test_posed_meshes_open_with_the_fingertips_in_place(finished_run):
    setup, result, out, _ = finished_run
    scene = trimesh.load(out / "grasp_final.glb")
    names = set(scene.geometry)
    assert "object" in names and len(names) == 1 + len(setup.hand.collision_shapes)
    tips = setup.hand.tip_positions(result.q, result.palm)
    fingertip_names = [s.name for s in setup.hand.collision_shapes if s.is_fingertip]
    centres = np.array([_node_centroid(scene, name) for name in fingertip_names])
    dist = np.linalg.norm(centres[:, None] - tips[None], axis=-1).min(axis=1)
    assert dist.max() < 1e-3  # every exported fingertip sphere sits on a fingertip centre
    obj = trimesh.load(out / "grasp_final.obj", force="mesh")
    assert len(obj.faces) == sum(len(m.faces) for m in scene.dump())


def _node_centroid(scene, name):
    transform, geometry = scene.graph[name]
    mesh = scene.geometry[geometry].copy()
    mesh.apply_transform(transform)
    return mesh.bounding_box.centroid


def test_the_record_written_reads_back(finished_run):
    from pinograsp.record import read_run_record

    _, result, out, _ = finished_run
    record = read_run_record(out)
    assert record.schema_version == 2 and record.final.feasible
    assert record.final.quality == result.quality

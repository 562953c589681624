"""tools/contracted_start.py: the contacts move where it says (on the box's faces, in closed form),
nothing else moves, and the start file it writes is read back by ``seed_grasp.start``."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from pinograsp.config import validate_run_config
from pinograsp.resources import best_known_dir
from pinograsp.setup import build_setup
from pinograsp.start_grasp import start_vector

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from contracted_start import contracted, main  # noqa: E402

BOX_REFERENCE = best_known_dir() / "dlr_hit2__parallelepiped.json"


@pytest.fixture(scope="module")
def box():
    config = validate_run_config(
        {"hand": {"name": "dlr_hit2"}, "object": {"name": "parallelepiped"}}
    )
    setup = build_setup(config)
    x = start_vector(setup, BOX_REFERENCE)
    yield setup.evaluator, x
    setup.evaluator.close()


@pytest.mark.parametrize("pull", [0.0, 0.5, 1.0])
def test_contacts_move_towards_their_centroid_in_their_faces(box, pull):
    """The reference's contacts lie on the box's two x faces: each keeps its x, and its y and z
    go ``pull`` of the way to the centroid's; its normal (its side) and the palm do not change."""
    ev, x = box
    before, _, _ = ev.decode(x[None])
    after, _, _ = ev.decode(contracted(ev, x, pull)[None])
    p, c = before.points, before.points.mean(axis=0)
    expected = p.copy()
    expected[:, 1:] += pull * (c[1:] - p[:, 1:])
    np.testing.assert_allclose(np.abs(before.normals[:, 0]), 1.0)  # the x faces
    np.testing.assert_allclose(after.points, expected, atol=1e-12)
    np.testing.assert_allclose(after.normals, before.normals, atol=1e-12)  # the same face
    np.testing.assert_array_equal(contracted(ev, x, pull)[-6:], x[-6:])


def test_a_pull_outside_zero_to_one_is_refused(box):
    ev, x = box
    with pytest.raises(ValueError, match="--pull"):
        contracted(ev, x, 1.5)


def test_the_start_file_is_what_seed_grasp_start_reads(tmp_path, box, capsys):
    ev, x = box
    out = tmp_path / "start.json"
    assert main([str(BOX_REFERENCE), "--pull", "0.5", "--out", str(out),
                 "--config", str(ROOT / "configs" / "default.yaml")]) == 0
    config = validate_run_config(
        {"hand": {"name": "dlr_hit2"}, "object": {"name": "parallelepiped"}}
    )
    setup = build_setup(config)
    try:
        read = start_vector(setup, out)
    finally:
        setup.evaluator.close()
    np.testing.assert_array_equal(read, contracted(ev, x, 0.5))
    assert json.loads(out.read_text())["final"]["contacts"][0]["finger"] == "thumb"
    assert f"{out}: contacts pulled 0.5" in capsys.readouterr().out
    assert main([str(BOX_REFERENCE), "--pull", "2", "--out", str(out)]) == 2
    assert "--pull must lie in [0, 1]" in capsys.readouterr().err

"""tools/contact_group_moves.py: a moved finger lands on the other finger's side, nothing else moves."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from pinograsp.config import validate_run_config
from pinograsp.contact_groups import contact_groups
from pinograsp.resources import best_known_dir
from pinograsp.setup import build_setup

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from contact_group_moves import moved_grasp  # noqa: E402


@pytest.fixture(scope="module")
def box_reference():
    """The stored best box grasp (thumb+index+middle / ring+little) and its evaluator."""
    entry = json.loads((best_known_dir() / "dlr_hit2__parallelepiped.json").read_text())["feasible"]
    evaluator = build_setup(validate_run_config(entry["config"])).evaluator
    yield evaluator, np.array(entry["x"])
    evaluator.close()


@pytest.mark.parametrize("placement", ["halfway", "nearest"])
def test_the_ring_finger_moved_onto_the_thumbs_face(box_reference, placement):
    ev, x = box_reference
    names = [f.name for f in ev.hand.fingers]
    before = ev.evaluate(x)
    normals = np.array([c.normal for c in before.contacts])
    assert contact_groups(normals, names) == [["thumb", "index", "middle"], ["ring", "little"]]
    ring, thumb = names.index("ring"), names.index("thumb")
    moved = moved_grasp(ev, before, ring, thumb, placement)
    after = ev.evaluate(moved)
    contact = after.contacts[ring]
    # on the thumb's face (a box face: the same normal), on the surface, where the placement says
    p_t, n_t = before.contacts[thumb].point, before.contacts[thumb].normal
    assert np.allclose(contact.normal, n_t, atol=1e-12)
    tangent = np.eye(3) - np.outer(n_t, n_t)
    if placement == "halfway":
        expected = p_t + 0.5 * tangent @ (before.contacts[ring].point - p_t)
    else:  # the face's point nearest the ring's contact (the box is axis-aligned), 10 mm in
        half = ev.object.mesh.extents / 2
        nearest = np.clip(before.contacts[ring].point, -half, half)
        nearest[np.argmax(np.abs(n_t))] = p_t[np.argmax(np.abs(n_t))]
        towards = tangent @ (p_t - nearest)
        expected = nearest + 0.01 * towards / np.linalg.norm(towards)
    assert np.allclose(contact.point, expected, atol=1e-9), (contact.point, expected)
    assert abs(ev.object.signed_distance(contact.point[None])[0]) < 1e-9
    # only the ring finger's chart coordinates changed
    changed = np.flatnonzero(moved != x)
    assert set(changed) <= set(range(ring * ev.dim, (ring + 1) * ev.dim)) and len(changed)
    groups = contact_groups(np.array([c.normal for c in after.contacts]), names)
    assert ["thumb", "index", "middle", "ring"] in groups

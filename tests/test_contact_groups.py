"""Contact groups: analytic box grasps, single linkage, the angle, invariances and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pinograsp.contact_groups import GROUP_ANGLE_DEG, contact_groups, groups_label

FINGERS = ["thumb", "index", "middle", "ring", "little"]


def _tilted(axis, degrees, about=(0.0, 1.0, 0.0)):
    """The unit vector ``axis`` turned by ``degrees`` about ``about``."""
    return Rotation.from_rotvec(np.radians(degrees) * np.asarray(about)).apply(axis)


def test_a_box_grasp_groups_by_face():
    # thumb and index on +x (the index 10 degrees off, as near an edge), middle on the +z end,
    # ring and little on -x: the best basin of docs/best_known.md
    normals = [[1, 0, 0], _tilted([1, 0, 0], 10), [0, 0, 1], [-1, 0, 0], [-1, 0, 0]]
    groups = contact_groups(np.array(normals), FINGERS)
    assert groups == [["thumb", "index"], ["middle"], ["ring", "little"]]
    assert groups_label(groups) == "thumb+index / middle / ring+little"
    # the thumb alone against four fingers on the opposite face
    alone = contact_groups(np.array([[0, 1, 0]] + [[0, -1, 0]] * 4), FINGERS)
    assert groups_label(alone) == "thumb / index+middle+ring+little"


def test_groups_are_ordered_by_their_first_finger():
    normals = np.array([[0, 0, 1], [1, 0, 0], [0, 0, 1], [1, 0, 0], [0, 1, 0]], float)
    assert contact_groups(normals, FINGERS) == [
        ["thumb", "middle"], ["index", "ring"], ["little"]
    ]


def test_the_angle_decides_and_linkage_is_transitive():
    below, above = GROUP_ANGLE_DEG - 1, GROUP_ANGLE_DEG + 1
    pair = ["a", "b"]
    assert contact_groups(np.array([[0, 0, 1], _tilted([0, 0, 1], below)]), pair) == [pair]
    assert contact_groups(np.array([[0, 0, 1], _tilted([0, 0, 1], above)]), pair) == [
        ["a"], ["b"]
    ]
    # a chain 0, 25, 50, 75 degrees: each next to the last, the ends 75 degrees apart -> one group
    chain = np.array([_tilted([0, 0, 1], d) for d in (0, 25, 50, 75)])
    assert contact_groups(chain, list("abcd")) == [list("abcd")]
    # without the middle links the ends are two groups, listed in the fingers' order
    ends = np.array([_tilted([0, 0, 1], d) for d in (75, 0, 70)])
    assert contact_groups(ends, list("abc")) == [["a", "c"], ["b"]]
    # a wider angle merges what a narrower one keeps apart
    assert contact_groups(ends, list("abc"), angle_deg=80.0) == [list("abc")]


def test_invariant_to_rotating_the_grasp_and_to_normal_length():
    rng = np.random.default_rng(3)
    normals = np.array([[1, 0, 0], [1, 0.1, 0], [0, 0, 1], [-1, 0, 0], [-1, 0, 0.2]], float)
    expected = contact_groups(normals, FINGERS)
    for rotation in Rotation.random(5, random_state=rng):
        turned = rotation.apply(normals) * rng.uniform(0.1, 10.0, (5, 1))
        assert contact_groups(turned, FINGERS) == expected


def test_bad_normals_are_refused():
    with pytest.raises(ValueError, match="5 fingers"):
        contact_groups(np.zeros((4, 3)), FINGERS)
    with pytest.raises(ValueError, match="nonzero"):
        contact_groups(np.array([[1, 0, 0], [0, 0, 0]], float), ["a", "b"])
    with pytest.raises(ValueError, match="finite"):
        contact_groups(np.array([[1, 0, 0], [np.nan, 0, 0]]), ["a", "b"])

"""Rigid transforms and segment geometry."""

from __future__ import annotations

import numpy as np
import pytest

from pinograsp.spatial import PalmPose, segment_closest_parameters


def test_segment_closest_parameters_against_a_dense_search():
    rng = np.random.default_rng(3)
    grid = np.linspace(0, 1, 401)
    for _ in range(200):
        p0, p1, q0, q1 = rng.normal(size=(4, 3))
        if rng.random() < 0.2:
            p1 = p0.copy()  # a point against a segment
        s, t = segment_closest_parameters(p0, p1, q0, q1)
        assert 0 <= s <= 1 and 0 <= t <= 1
        best = np.linalg.norm(
            (p0 + grid[:, None, None] * (p1 - p0)) - (q0 + grid[None, :, None] * (q1 - q0)), axis=-1
        ).min()
        found = np.linalg.norm((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0)))
        assert found <= best + 1e-9


def test_parallel_segments_and_points():
    s, t = segment_closest_parameters(
        np.zeros(3), np.array([1.0, 0, 0]), np.array([0.0, 1, 0]), np.array([1.0, 1, 0])
    )
    assert abs(s - t) < 1e-12  # any matching pair is closest for parallel overlapping segments
    assert segment_closest_parameters(np.zeros(3), np.zeros(3), np.ones(3), np.ones(3)) == (
        0.0,
        0.0,
    )


def test_palm_pose_rejects_a_non_rotation():
    with pytest.raises(ValueError, match="not a rotation matrix"):
        PalmPose(np.zeros(3), 2 * np.eye(3))

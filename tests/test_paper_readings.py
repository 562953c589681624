"""The paper's Q in its L-infinity reading (pinograsp.paper_readings), on a grasp known by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_quality import cube_frictionless

from pinograsp.paper_readings import PAPER_VALUES, linf_reading


def test_the_reading_of_a_frictionless_cube_grasp_by_hand():
    """12 frictionless contacts on the unit cube, offset c: eps_Linf = 2c / sqrt(1 + c^2) at
    L = 1 m (tests/test_quality.py), so the reading is 1000 eps - 1/n_c."""
    c = 0.5
    p, n = cube_frictionless(c)
    expected_eps = 2 * c / math.sqrt(1 + c**2)
    assert linf_reading(p, n, 4.0, mu=0.0, num_edges=8) == pytest.approx(
        1000 * expected_eps - 0.25, abs=1e-9
    )
    # an infinite condition number (singular hand Jacobian) leaves only the epsilon term
    assert linf_reading(p, n, math.inf, 0.0, 8) == pytest.approx(1000 * expected_eps, abs=1e-9)


def test_the_torques_are_in_newton_metres_whatever_the_object_size():
    """L = 1 m: scaling the grasp by s scales the torques, not the forces (eps changes)."""
    rng = np.random.default_rng(0)
    p, n = cube_frictionless(0.3)
    p = p + rng.normal(scale=0.01, size=p.shape) * (1 - np.abs(n))
    assert linf_reading(p, n, 10.0, 0.4, 4) != pytest.approx(linf_reading(0.1 * p, n, 10.0, 0.4, 4))


def test_the_paper_values_are_its_table():
    assert PAPER_VALUES == {"parallelepiped": (11.08, 26.38), "duck": (13.036, 21.85)}

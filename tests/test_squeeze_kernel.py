"""The compiled squeeze programme (builder + simplex) against numpy's problem solved by scipy's
linprog, on random three-finger grasps of a sphere: with and without test loads, grasps without
any forces, loads the fingers cannot restrain, and loads that turn the object too far."""

from __future__ import annotations

import numpy as np
import pytest
from _sim_hands import cartesian_hand, sphere_object

from pinograsp.plan import GraspPlanner, SqueezeSettings

R_OBJ = 0.03
BASES = 0.07 * np.array([[1.0, 0, 0], [-0.5, 0.8, 0], [-0.5, -0.8, 0.1]])


@pytest.fixture(scope="module")
def tripod(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("squeeze_kernel")
    return cartesian_hand(tmp, BASES, radius=0.01), sphere_object(tmp, R_OBJ)


def _random_grasps(hand, count: int, seed: int):
    """(q, points, normals, J) of random grasps: contacts anywhere on the sphere, Jacobians
    around the Cartesian fingers' identity, a quarter with no y stiffness at all."""
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(count, 3, 3))
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    J = np.tile(np.eye(9).reshape(3, 3, 9), (count, 1, 1, 1))
    J += rng.normal(scale=0.3, size=J.shape)
    J[: count // 4, :, 1, :] = 0.0  # no finger can push along y: a y-load is not restrained
    q = rng.uniform(hand.lower, hand.upper, size=(count, 9))
    return q, R_OBJ * normals, normals, J


@pytest.mark.parametrize(
    "settings",
    [
        SqueezeSettings(test_force=0.0),
        SqueezeSettings(test_force=9.81),
        SqueezeSettings(test_force=50.0, cone_margin=0.1, num_edges=4),
        SqueezeSettings(test_force=9.81, max_rotation_deg=0.005),  # t_max < 1
    ],
    ids=["no loads", "loads", "heavy loads, 4 edges", "turns too far"],
)
def test_compiled_shortfalls_equal_the_reference(tripod, settings):
    hand, obj = tripod
    planner = GraspPlanner(hand, obj, 0.4, np.full(9, 2000.0), settings)
    grasps = _random_grasps(hand, 200, seed=int(settings.test_force * 10) + settings.num_edges)
    ours = planner.shortfalls(*grasps)
    assert planner.uncertified == 0  # every programme certified by the kernel itself
    planner.lp_solver = "scipy"
    reference = planner.shortfalls(*grasps)
    assert np.array_equal(np.isfinite(ours), np.isfinite(reference))
    finite = np.isfinite(reference)
    np.testing.assert_allclose(ours[finite], reference[finite], rtol=1e-9, atol=1e-9)
    # the cases are all there: grasps short of a squeeze, without any forces, and (under
    # light loads that do not turn the object too far) grasps with a squeeze
    assert (reference[finite] > 1e-6).sum() >= 5
    assert (~finite).sum() >= 2
    if settings.test_force < 10 and settings.max_rotation_deg > 1:
        assert (reference[finite] <= 1e-6).sum() >= 5
    if settings.test_force > 0:
        assert np.all(~np.isfinite(ours[:50]))  # the y-load: no response
    if settings.max_rotation_deg < 1:
        assert np.all(reference[finite] > 0.5 * settings.test_force)  # loads mostly not taken


def test_programmes_the_kernel_cannot_certify_go_to_highs(tripod, monkeypatch):
    import pinograsp.squeeze_kernel as kernel

    hand, obj = tripod
    planner = GraspPlanner(hand, obj, 0.4, np.full(9, 2000.0), SqueezeSettings())
    grasps = _random_grasps(hand, 40, seed=7)
    real = kernel.squeeze_shortfalls

    def uncertain(*args):
        out, status = real(*args)
        return np.zeros_like(out), np.full_like(status, kernel.UNCERTIFIED)

    monkeypatch.setattr(kernel, "squeeze_shortfalls", uncertain)
    ours = planner.shortfalls(*grasps)
    assert planner.uncertified == 40
    planner.lp_solver = "highspy"
    np.testing.assert_array_equal(ours, planner.shortfalls(*grasps))


def test_an_unknown_planner_solver_is_refused(tripod):
    from pinograsp.errors import PinograspError

    hand, obj = tripod
    planner = GraspPlanner(hand, obj, 0.4, np.full(9, 2000.0))
    planner.lp_solver = "glpk"
    with pytest.raises(PinograspError, match="'glpk'; available: compiled, highspy, scipy"):
        planner.shortfalls(*_random_grasps(hand, 1, seed=0))

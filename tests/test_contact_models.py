"""Contact models: the registry, point = soft finger at gamma = 0, torsion by hand, and the
symbolic wrenches equal to the numeric ones."""

import casadi as ca
import numpy as np
import pytest

from pinograsp.contact import contact_frames, primitive_wrenches
from pinograsp.contact_models import (
    CONTACT_MODELS,
    PointContact,
    SoftFingerContact,
    make_contact_model,
)
from pinograsp.errors import ConfigError, QualityInputError, UnknownNameError
from pinograsp.quality import epsilon_of_wrenches


def _random_contacts(rng, k=5):
    p = rng.normal(scale=0.05, size=(k, 3))
    n = rng.normal(size=(k, 3))
    return p, n / np.linalg.norm(n, axis=1, keepdims=True)


def test_registry_lists_the_models_for_an_unknown_name():
    with pytest.raises(UnknownNameError, match="point, soft_finger"):
        make_contact_model("hard_finger")
    with pytest.raises(ConfigError, match="takes no parameter 'torsion'"):
        make_contact_model("point", torsion=0.01)
    assert set(CONTACT_MODELS) == {"point", "soft_finger"}
    assert make_contact_model("soft_finger", torsion=0.002).torsion == 0.002
    with pytest.raises(QualityInputError):
        SoftFingerContact(torsion=-1.0)


def test_point_model_is_the_friction_pyramid():
    rng = np.random.default_rng(0)
    p, n = _random_contacts(rng)
    W = PointContact(0.3, 6).wrenches(p, n, 0.07).reshape(5, 6, 6)
    d, t1, t2 = contact_frames(n)
    for j in range(6):
        a = 2 * np.pi * j / 6
        f = d + 0.3 * (np.cos(a) * t1 + np.sin(a) * t2)
        np.testing.assert_allclose(W[:, j, :3], f, atol=1e-15)
        np.testing.assert_allclose(W[:, j, 3:], np.cross(p, f) / 0.07, atol=1e-14)


def test_soft_finger_with_zero_torsion_is_the_point_contact():
    rng = np.random.default_rng(1)
    for _ in range(20):
        p, n = _random_contacts(rng)
        point = PointContact(0.4, 8).wrenches(p, n, 0.05)
        soft = SoftFingerContact(0.4, 8, torsion=0.0).wrenches(p, n, 0.05)
        assert np.array_equal(point, soft)
        assert epsilon_of_wrenches(point) == epsilon_of_wrenches(soft)
        assert np.array_equal(point, primitive_wrenches(p, n, 0.4, 8, 0.05))


def test_soft_finger_generators_add_the_moment_about_the_normal():
    p, n = np.array([[0.01, 0.02, 0.03]]), np.array([[0.0, 0.0, 1.0]])
    soft = SoftFingerContact(0.4, 4, torsion=0.002).wrenches(p, n, 0.05)  # (8, 6)
    point = PointContact(0.4, 4).wrenches(p, n, 0.05)
    np.testing.assert_allclose(soft[:4, :3], point[:, :3])
    np.testing.assert_allclose(soft[4:, :3], point[:, :3])
    d = -n[0]
    np.testing.assert_allclose(soft[:4, 3:] - point[:, 3:], np.tile(0.002 * d / 0.05, (4, 1)))
    np.testing.assert_allclose(soft[4:, 3:] - point[:, 3:], np.tile(-0.002 * d / 0.05, (4, 1)))


@pytest.mark.parametrize("gamma", [0.001, 0.0025, 0.005, 0.01])
def test_torsion_gives_an_antipodal_grasp_its_epsilon_by_hand(gamma):
    """Two fingers pinch a sphere of radius r along x. Point contacts cannot resist a moment about
    the grasp axis: epsilon = 0. With torsional friction that moment is the weakest direction:
    its support is gamma / L, so epsilon <= gamma / L; and every unit direction u = (alpha, v,
    beta) (force along x, the four lateral force / moment coordinates, moment about x) has support
    >= gamma |beta| + max(|alpha|, mu cos(pi/m) |v| / sqrt 2) >= min(gamma / L, kappa) with
    kappa = k / sqrt(1 + k^2), k = mu cos(pi/m) / sqrt 2 (0.253 at mu = 0.4, m = 8). So for
    gamma / L <= kappa, epsilon = gamma / L exactly."""
    r = 0.05
    p = np.array([[r, 0.0, 0.0], [-r, 0.0, 0.0]])
    n = p / r
    assert epsilon_of_wrenches(PointContact(0.4, 8).wrenches(p, n, r)) == 0.0
    eps = epsilon_of_wrenches(SoftFingerContact(0.4, 8, torsion=gamma).wrenches(p, n, r))
    assert gamma / r <= 0.253
    assert eps == pytest.approx(gamma / r, abs=1e-9)  # qhull joggle: ~1e-10


@pytest.mark.parametrize("model", [PointContact(0.4, 8), SoftFingerContact(0.3, 6, 0.003)])
def test_symbolic_wrenches_equal_the_numeric_ones(model):
    rng = np.random.default_rng(2)
    p, n = _random_contacts(rng, 4)
    _, t1, _ = contact_frames(n)
    P = [ca.SX.sym(f"p{i}", 3) for i in range(4)]
    N = [ca.SX.sym(f"n{i}", 3) for i in range(4)]
    T = [ca.SX.sym(f"t{i}", 3) for i in range(4)]
    W = model.symbolic_wrenches(P, N, T, 0.06)
    fn = ca.Function("W", [*P, *N, *T], [W])
    tilted = t1 + 0.3 * (-n)  # the hint is projected onto the tangent plane
    symbolic = np.asarray(fn(*p, *n, *tilted))
    np.testing.assert_allclose(symbolic, model.wrenches(p, n, 0.06), atol=1e-12, rtol=0)

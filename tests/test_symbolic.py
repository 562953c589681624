"""CasADi pieces: the rotation exponential, closed-form Gram eigenvalues, the parameter layout."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pinograsp.symbolic import ParameterPacker, extreme_eigenvalues, gram_extremes, rotation_exp


def test_rotation_exp_matches_scipy_and_is_smooth_at_zero():
    d = ca.SX.sym("d", 3)
    f = ca.Function("R", [d], [rotation_exp(d)])
    for v in np.random.default_rng(0).normal(size=(20, 3)):
        np.testing.assert_allclose(
            np.asarray(f(v)), Rotation.from_rotvec(v).as_matrix(), atol=1e-12
        )
    np.testing.assert_allclose(np.asarray(f(np.zeros(3))), np.eye(3), atol=1e-12)
    J = ca.Function("J", [d], [ca.jacobian(ca.vec(rotation_exp(d)), d)])(np.zeros(3))
    assert np.all(np.isfinite(np.asarray(J)))  # no 0/0 at the identity


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_gram_extremes_are_the_squared_extreme_singular_values(n):
    J = ca.SX.sym("J", 3, n)
    f = ca.Function("g", [J], list(gram_extremes(J)))
    for A in np.random.default_rng(n).normal(size=(20, 3, n)):
        hi, lo = (float(v) for v in f(A))
        sv = np.linalg.svd(A, compute_uv=False)
        assert hi == pytest.approx(sv[0] ** 2, rel=1e-9)
        assert lo == pytest.approx(sv[-1] ** 2, rel=1e-7, abs=1e-12)


def test_extreme_eigenvalues_of_a_symmetric_matrix():
    A = ca.SX.sym("A", 3, 3)
    f = ca.Function("e", [A], list(extreme_eigenvalues(A)))
    for B in np.random.default_rng(7).normal(size=(20, 3, 3)):
        S = B + B.T
        w = np.linalg.eigvalsh(S)
        hi, lo = (float(v) for v in f(S))
        assert hi == pytest.approx(w[-1], abs=1e-9) and lo == pytest.approx(w[0], abs=1e-9)


def test_parameter_packer_round_trip():
    pk = ParameterPacker()
    pk.add("R", 3, 3)
    pk.add("v", 4)
    p = ca.SX.sym("p", pk.size)
    blocks = pk.symbols(p)
    R = np.arange(9.0).reshape(3, 3)
    packed = pk.pack({"R": R, "v": [1.0, 2.0, 3.0, 4.0]})
    np.testing.assert_array_equal(
        np.asarray(ca.Function("R", [p], [blocks["R"]])(packed)), R
    )  # row-major
    np.testing.assert_array_equal(
        np.asarray(ca.Function("v", [p], [blocks["v"]])(packed)).ravel(), [1, 2, 3, 4]
    )
    with pytest.raises(ValueError, match="parameter block v: size 3"):
        pk.pack({"R": R, "v": [1.0, 2.0, 3.0]})

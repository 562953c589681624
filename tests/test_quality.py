"""Ferrari-Canny epsilon, force closure, SynGrasp-style indices and the objective Q."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from pinograsp.contact import primitive_wrenches
from pinograsp.errors import QualityInputError, UnknownNameError
from pinograsp.quality import (
    distance_to_singular_configurations,
    ferrari_canny,
    is_force_closure,
    isotropy_index_G,
    manipulability_ellipsoid_volume,
    min_singular_value_G,
    origin_distance_to_hull,
    uniformity_of_transformation,
)


def cube_frictionless(c: float, half: float = 1.0):
    """12 frictionless contacts on a cube: two on each face, offset by +-c along the next axis.

    Contact (s e_i + t c e_j) pushes along -s e_i; its wrench is (-s e_i, s t c e_k): R^6 splits
    into three planes (f_i, tau_k), each holding the rectangle (+-1, +-c). The hull is their free
    sum, whose facets are a . x <= 1 with a = (a_1, a_2, a_3), a_p in {(+-1, 0), (0, +-1/c)}:
    epsilon = 1 / max |a| = c / sqrt(3) for c <= 1 (torque scale 1).
    """
    points, normals = [], []
    e = np.eye(3)
    for i in range(3):
        j = (i + 1) % 3
        for s in (1, -1):
            for t in (1, -1):
                points.append(s * half * e[i] + t * c * e[j])
                normals.append(s * e[i])
    return np.array(points), np.array(normals)


def random_sphere_grasp(rng, k=5, radius=0.03):
    n = rng.normal(size=(k, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return radius * n, n


def test_cube_frictionless_epsilon_by_hand():
    for c in (0.25, 0.5, 0.8):
        p, n = cube_frictionless(c)
        assert ferrari_canny(p, n, mu=0.0, torque_scale=1.0) == pytest.approx(
            c / np.sqrt(3), abs=1e-8
        )
    # torque scale L: the torque coordinates become c / L
    p, n = cube_frictionless(0.5)
    assert ferrari_canny(p, n, mu=0.0, torque_scale=2.0) == pytest.approx(
        0.25 / np.sqrt(3), abs=1e-8
    )
    assert ferrari_canny(p, n, mu=0.0, torque_scale=0.25) == pytest.approx(1 / np.sqrt(3), abs=1e-8)


def test_six_face_centre_contacts_cannot_resist_torque():
    e = np.eye(3)
    n = np.vstack([e, -e])
    assert ferrari_canny(n * 0.05, n, mu=0.0) == 0.0  # rank 3: no torque at all
    assert ferrari_canny(n * 0.05, n, mu=0.4) > 0  # friction adds the torques


def test_two_antipodal_contacts_give_zero():
    n = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    assert ferrari_canny(0.05 * n, n, mu=0.4) == 0.0  # rank 5: no torque about the axis
    assert not is_force_closure(0.05 * n, n)


def test_hull_missing_the_origin_gives_zero():
    # five contacts all on the top face of a box, all pushing down
    p = np.array([[x, y, 0.05] for x, y in [(0, 0), (0.01, 0), (0, 0.01), (-0.01, 0), (0, -0.01)]])
    n = np.tile([0.0, 0.0, 1.0], (5, 1))
    assert ferrari_canny(p, n) == 0.0


@pytest.mark.parametrize(
    "centre",
    [np.zeros(6), np.array([3.0, 0, 0, 0, 0, 0]), np.array([2.0, -4, 0.5, 0, 1.5, 3])],
)
def test_origin_distance_to_a_hypercube_hull_by_hand(centre):
    """conv of the 64 vertices of [-1, 1]^6 + c is that box: the origin's distance to it is
    ||max(0, |c| - 1)|| (0 inside)."""
    import itertools

    V = np.array(list(itertools.product([-1.0, 1.0], repeat=6))) + centre
    expected = float(np.linalg.norm(np.maximum(0.0, np.abs(centre) - 1.0)))
    assert origin_distance_to_hull(V) == pytest.approx(expected, rel=1e-5, abs=1e-9)
    shuffled = V[np.random.default_rng(0).permutation(len(V))]
    assert origin_distance_to_hull(shuffled) == pytest.approx(expected, rel=1e-5, abs=1e-9)


def test_origin_distance_of_a_one_sided_grasp_is_its_net_push():
    # five frictionless contacts all pushing down on the top face: the hull's nearest point to the
    # origin is their mean wrench at best, and the distance is at least the unit normal force
    p = np.array([[x, y, 0.05] for x, y in [(0, 0), (0.01, 0), (0, 0.01), (-0.01, 0), (0, -0.01)]])
    n = np.tile([0.0, 0.0, 1.0], (5, 1))
    W = primitive_wrenches(p, n, 0.0, 1, 0.05)
    assert origin_distance_to_hull(W) == pytest.approx(1.0, rel=1e-6)


def test_duplicated_contacts_do_not_raise():
    rng = np.random.default_rng(0)
    p, n = random_sphere_grasp(rng, 4)
    p, n = np.vstack([p, p]), np.vstack([n, n])
    eps = ferrari_canny(p, n)
    assert eps == pytest.approx(ferrari_canny(p[:4], n[:4]), abs=1e-8)


def test_epsilon_below_every_support_value():
    """epsilon = min over unit u of h(u) = max_i u . w_i, so h(u) >= epsilon for every u."""
    rng = np.random.default_rng(1)
    p, n = random_sphere_grasp(rng, 5)
    eps = ferrari_canny(p, n, torque_scale=0.03)
    assert eps > 0
    W = primitive_wrenches(p, n, 0.4, 8, 0.03)
    u = rng.normal(size=(20000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    support = (u @ W.T).max(axis=1)
    assert support.min() >= eps - 1e-9
    # and epsilon is attained: the closest facet's normal has support value epsilon
    hull = ConvexHull(W)
    u_star = hull.equations[np.argmax(hull.equations[:, -1]), :6]
    assert (W @ u_star).max() == pytest.approx(eps, abs=1e-8)


def test_rotation_invariance_with_many_edges():
    rng = np.random.default_rng(2)
    p, n = random_sphere_grasp(rng, 5)
    base = ferrari_canny(p, n, num_edges=32, torque_scale=0.03)
    for _ in range(3):
        R = Rotation.random(random_state=rng).as_matrix()
        rotated = ferrari_canny(p @ R.T, n @ R.T, num_edges=32, torque_scale=0.03)
        assert rotated == pytest.approx(base, rel=0.02)  # the pyramids' phase is not rotated


def test_monotone_in_mu_and_bounded_by_torque_scaling():
    rng = np.random.default_rng(3)
    p, n = random_sphere_grasp(rng, 5)
    eps = [ferrari_canny(p, n, mu=mu, torque_scale=0.03) for mu in (0.1, 0.2, 0.4, 0.8)]
    assert all(a <= b + 1e-9 for a, b in zip(eps, eps[1:], strict=False))
    e1 = ferrari_canny(p, n, torque_scale=0.03)
    e2 = ferrari_canny(p, n, torque_scale=0.06)
    assert e1 / 2 - 1e-9 <= e2 <= e1 + 1e-9
    # default torque scale: the largest contact distance from the COM (here the sphere radius)
    assert ferrari_canny(p, n) == pytest.approx(e1, abs=1e-12)


def test_bad_input_raises_clear_errors():
    with pytest.raises(QualityInputError, match=r"shape \(k, 3\)"):
        ferrari_canny(np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(QualityInputError, match="NaN"):
        ferrari_canny(np.array([[np.nan, 0, 0]]), np.array([[1.0, 0, 0]]))
    with pytest.raises(QualityInputError, match="unit vectors"):
        ferrari_canny(np.zeros((2, 3)), np.ones((2, 3)))
    with pytest.raises(UnknownNameError, match="unknown epsilon norm 'L2'"):
        ferrari_canny(np.zeros((1, 3)), np.array([[1.0, 0, 0]]), norm="L2")


def test_linf_cube_frictionless_by_hand():
    """Linf: the zonotope sum_i [0, w_i]; h(u) = 2 sum_p max(|a_p|, c |b_p|) over the three
    planes, minimised on the unit sphere at |a| = c |b| in one plane: 2 c / sqrt(1 + c^2)."""
    c = 0.5
    p, n = cube_frictionless(c)
    eps = ferrari_canny(p, n, mu=0.0, torque_scale=1.0, norm="Linf")
    assert eps == pytest.approx(2 * c / np.sqrt(1 + c**2), abs=1e-12)


def test_linf_zonotope_equals_its_facet_enumeration():
    """Frictionless contacts: the Linf set is the zonotope sum_i [0, w_i], whose facet normals are
    the unit normals u of every 5 linearly independent generators, with support
    h(u) = sum_i max(0, u . w_i); so epsilon = min over those normals (both signs) of h(u) — an
    independent answer by enumeration, on a perturbed cube grasp (10 of its 12 contacts, still
    force closure; 2 s, where all 12 take 9 s)."""
    from itertools import combinations

    rng = np.random.default_rng(13)
    for _ in range(1):
        p, n = cube_frictionless(0.5)
        p = p + rng.normal(scale=0.05, size=p.shape) * (1 - np.abs(n))  # slide along the faces
        keep = [i for i in range(12) if i not in (0, 6)]
        p, n = p[keep], n[keep]
        W = primitive_wrenches(p, n, 0.0, 1, 1.0)
        best = np.inf
        for idx in combinations(range(len(W)), 5):
            _, s, vt = np.linalg.svd(W[list(idx)])
            if s[-1] < 1e-9 * s[0]:
                continue
            for u in (vt[-1], -vt[-1]):
                best = min(best, np.maximum(0.0, W @ u).sum())
        assert best > 0.05  # force closure (0.08 here)
        eps = ferrari_canny(p, n, mu=0.0, torque_scale=1.0, norm="Linf")
        assert eps == pytest.approx(best, abs=1e-12)


def test_linf_by_support_equals_the_hull_of_every_vertex_sum():
    """The expanding polytope on the Minkowski sum's support function against qhull (no joggle)
    on the full sum: every choice of one of {0, w_i1..w_i4} per contact, 5^4 = 625 points, for
    25 random four-contact grasps of the duck (force closure or not); and the pruned-hull
    reference (joggled) on one of them, to 1e-6 of the scale."""
    from itertools import product

    from scipy.spatial import ConvexHull

    from pinograsp.charts import make_chart
    from pinograsp.objects import load_object
    from pinograsp.quality import epsilon_linf, epsilon_linf_hull

    duck = load_object("duck")
    chart = make_chart("direction", duck)
    rng = np.random.default_rng(0)
    closure = 0
    for _ in range(25):
        s = chart.map(chart.sample(rng, 4))
        W = primitive_wrenches(s.points, s.normals, 0.4, 4, 1.0).reshape(4, 4, 6)
        sums = np.array([sum(c) for c in product(*[np.vstack([np.zeros(6), w]) for w in W])])
        scale = np.abs(sums).max()
        planes = ConvexHull(sums / scale, qhull_options="Qt").equations
        exact = -planes[:, 6].max() * scale if (planes[:, 6] < 0).all() else 0.0
        eps = epsilon_linf(W)
        assert eps == pytest.approx(max(exact, 0.0), abs=1e-9 * scale)
        closure += exact > 0
        if exact > 0 and closure == 1:
            assert epsilon_linf_hull(W) == pytest.approx(exact, abs=1e-6 * scale)
    assert 3 <= closure <= 22  # both kinds among the grasps


def test_linf_at_least_l1():
    rng = np.random.default_rng(4)
    p, n = random_sphere_grasp(rng, 3)
    l1 = ferrari_canny(p, n, num_edges=4)
    linf = ferrari_canny(p, n, num_edges=4, norm="Linf")
    assert linf >= l1 - 1e-9  # the L1 set is inside the Linf set


def test_grasp_matrix_indices_by_hand():
    """Contacts at +-e_x, +-e_y, +-e_z (L = 1): G G^T = diag(6 I, 4 I)."""
    e = np.eye(3)
    p = np.vstack([e, -e])
    assert min_singular_value_G(p, 1.0) == pytest.approx(2.0)
    assert isotropy_index_G(p, 1.0) == pytest.approx(2 / np.sqrt(6))
    H = np.eye(18)  # each contact moved directly by three joints
    # H_oh = (G^T)^+ has singular values 1/sqrt(6) (x3) and 1/2 (x3)
    assert distance_to_singular_configurations(p, H, 1.0) == pytest.approx(1 / np.sqrt(6))
    assert uniformity_of_transformation(p, H, 1.0) == pytest.approx(np.sqrt(6) / 2)
    assert manipulability_ellipsoid_volume(p, H, 1.0) == pytest.approx(6**-1.5 / 8)
    assert uniformity_of_transformation(p, np.zeros((18, 18)), 1.0) == np.inf



def _boundary_grasp():
    """Frictionless contacts on the bottom and the four sides of a 6 cm cube, none on top: no
    wrench pushes the object down, so the origin lies on the hull's boundary (rank 6)."""
    h = 0.03
    points = [[0.01, 0.01, -h], [-0.01, 0.01, -h], [0.0, -0.015, -h]]
    normals = [[0, 0, -1.0]] * 3
    for axis in (0, 1):
        for sign in (1.0, -1.0):
            for offset in (0.01, -0.01):
                p, n = np.zeros(3), np.zeros(3)
                p[axis], n[axis] = sign * h, sign
                p[1 - axis] = offset
                points.append(p)
                normals.append(n)
    return np.array(points, float), np.array(normals, float)


def test_a_boundary_grasp_is_not_force_closure():
    from pinograsp.contact import primitive_wrenches
    from pinograsp.quality import epsilon_of_wrenches, force_closure_epsilon, origin_strictly_inside

    p, n = _boundary_grasp()
    W = primitive_wrenches(p, n, 0.0, 1, 0.05)
    assert np.linalg.matrix_rank(W) == 6
    assert not origin_strictly_inside(W)  # the LP oracle
    assert epsilon_of_wrenches(W) < 1e-8  # the joggled hull: tiny, maybe not 0
    assert force_closure_epsilon(W) == 0.0
    assert not is_force_closure(p, n, mu=0.0, num_edges=1)
    # rotated, the joggled hull often reports epsilon ~ 1e-11 > 0 for it: the tolerance decides
    from scipy.spatial.transform import Rotation

    joggled_positive = 0
    for seed in range(20):
        R = Rotation.random(random_state=seed).as_matrix()
        Wr = primitive_wrenches(p @ R.T, n @ R.T, 0.0, 1, 0.05)
        joggled_positive += epsilon_of_wrenches(Wr) > 0
        assert force_closure_epsilon(Wr) == 0.0
        assert not origin_strictly_inside(Wr)
    assert joggled_positive > 0
    # one contact on top closes it
    p2, n2 = np.vstack([p, [0, 0, 0.03]]), np.vstack([n, [0, 0, 1.0]])
    assert is_force_closure(p2, n2, mu=0.0, num_edges=1)
    assert origin_strictly_inside(primitive_wrenches(p2, n2, 0.0, 1, 0.05))


def test_force_closure_agrees_with_an_lp_oracle_on_random_grasps():
    from pinograsp.contact import primitive_wrenches
    from pinograsp.quality import force_closure_epsilon, origin_strictly_inside

    rng = np.random.default_rng(11)
    agree = counted_fc = 0
    cases = 300
    for _ in range(cases):
        k = int(rng.integers(2, 7))
        n = rng.normal(size=(k, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        if rng.random() < 0.3:  # half-space cases: every normal in one hemisphere (boundary-ish)
            n[:, 2] = -np.abs(n[:, 2])
            n /= np.linalg.norm(n, axis=1, keepdims=True)
        p = 0.03 * n
        mu = float(rng.choice([0.0, 0.2, 0.4, 0.8]))
        W = primitive_wrenches(p, n, mu, int(rng.choice([4, 8])), 0.03)
        fc = force_closure_epsilon(W) > 0
        agree += fc == origin_strictly_inside(W)
        counted_fc += fc
    assert agree == cases
    assert 0 < counted_fc < cases


# ---------------------------------------------------------------------- fuzz
def _random_wrench_set(rng: np.random.Generator) -> np.ndarray:
    """Random, rank-deficient, coplanar, duplicated, huge, tiny, or zero wrench sets."""
    n = int(rng.integers(1, 48))
    kind = int(rng.integers(7))
    W = rng.normal(size=(n, 6))
    if kind == 1:  # rank-deficient: in a random k-dimensional subspace
        k = int(rng.integers(1, 6))
        W = rng.normal(size=(n, k)) @ rng.normal(size=(k, 6))
    elif kind == 2:  # coplanar: in an affine hyperplane
        u = rng.normal(size=6)
        u /= np.linalg.norm(u)
        W = W - np.outer(W @ u - rng.normal(), u)
    elif kind == 3:  # duplicated rows
        W = W[rng.integers(0, n, size=n)]
    elif kind == 4:  # huge or tiny magnitudes
        W = W * 10.0 ** rng.uniform(-12, 12)
    elif kind == 5:  # zeros and a pyramid-like structure
        W[rng.random(n) < 0.3] = 0.0
    elif kind == 6:  # real contact wrenches, sometimes with several contacts at one point
        k = max(1, n // 8)
        p = rng.normal(scale=0.03, size=(k, 3))
        nrm = rng.normal(size=(k, 3))
        nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
        if rng.random() < 0.3:
            p[:] = p[0]
        W = primitive_wrenches(p, nrm, float(rng.uniform(0, 1)), int(rng.integers(1, 9)), 0.05)
    return W


def _fuzz_epsilon(count: int) -> None:
    import warnings

    from pinograsp.closest_facet import epsilons
    from pinograsp.quality import (
        DegenerateWrenchWarning,
        epsilon_of_wrenches,
        force_closure_epsilon,
    )

    rng = np.random.default_rng(7)
    positive = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DegenerateWrenchWarning)
        for _ in range(count):
            W = _random_wrench_set(rng)
            eps = epsilon_of_wrenches(W)
            assert np.isfinite(eps) and eps >= 0.0
            assert 0.0 <= force_closure_epsilon(W) <= eps
            positive += eps > 0
            # the evaluator's default solver (expanding polytope, qhull where it cannot decide)
            scale = float(np.abs(W).max(initial=0.0))
            assert abs(epsilons(W[None])[0] - eps) <= 1e-9 * max(scale, 1e-300)
    assert positive > 0
    with pytest.raises(QualityInputError, match="NaN"):
        epsilon_of_wrenches(np.full((8, 6), np.nan))
    with pytest.raises(QualityInputError, match=r"shape \(n, 6\)"):
        epsilon_of_wrenches(np.ones((8, 3)))
    with pytest.raises(QualityInputError, match="NaN"):
        epsilons(np.full((1, 8, 6), np.nan))


def test_epsilon_fuzz():
    """3,000 wrench sets of every awkward kind through epsilon (qhull and the expanding polytope,
    which agree to 1e-9 of the largest wrench component): a finite value >= 0, always."""
    _fuzz_epsilon(3_000)


@pytest.mark.slow
def test_epsilon_fuzz_100k():
    _fuzz_epsilon(100_000)

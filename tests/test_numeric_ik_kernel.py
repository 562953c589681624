"""The compiled numerical finger IK against the reference (numpy iterations on CasADi's
fingertip), on the Allegro hand: the same reach verdicts, the same configurations where reached,
and the reach ball that spares out-of-reach targets their restarts."""

from __future__ import annotations

import numpy as np
import pytest

from pinograsp.ik import compiled_numeric_finger_ik, numeric_finger_ik


@pytest.fixture(scope="module")
def targets(allegro_right):
    """(N, F, 3) palm-frame targets: fingertips of random configurations (reachable), the same
    pushed 1-3 cm out along random directions (mostly not), and far points."""
    hand = allegro_right
    rng = np.random.default_rng(0)
    tips, _ = hand.tip_jacobians(hand.random_configuration(rng, 40))
    pushed = tips + rng.normal(size=tips.shape) * 0.02
    far = tips * 3.0
    return np.concatenate([tips, pushed, far])


def test_the_compiled_fingertip_equals_casadi(allegro_right):
    hand = allegro_right
    rng = np.random.default_rng(1)
    for i, f in enumerate(hand.fingers):
        lo, hi = hand.lower[f.q_indices], hand.upper[f.q_indices]
        for qf in rng.uniform(lo, hi, size=(10, len(lo))):
            p, J = hand._compiled_fingers[i].fk_jacobian(qf)
            p_ref, J_ref = (np.asarray(v) for v in hand._finger_functions[i](qf))
            np.testing.assert_allclose(p, p_ref.ravel(), rtol=0, atol=1e-14)
            np.testing.assert_allclose(J, J_ref, rtol=0, atol=1e-14)


def test_compiled_numeric_ik_equals_the_reference(allegro_right, targets):
    hand = allegro_right
    reached = 0
    for i, f in enumerate(hand.fingers):
        lo, hi = hand.lower[f.q_indices], hand.upper[f.q_indices]
        reach = hand._finger_reach[i]
        a = compiled_numeric_finger_ik(hand._compiled_fingers[i], targets[:, i], lo, hi, reach=reach)
        b = numeric_finger_ik(hand._finger_functions[i], targets[:, i], lo, hi, reach=reach)
        np.testing.assert_array_equal(a.reachable, b.reachable)
        # where reached, the same configuration; out of reach, the same distance (several
        # starts may end equally close in different configurations)
        np.testing.assert_allclose(a.q[a.reachable], b.q[b.reachable], rtol=0, atol=1e-8)
        np.testing.assert_allclose(a.residual, b.residual, rtol=0, atol=1e-8)
        assert np.all(a.q >= lo) and np.all(a.q <= hi)
        reached += a.reachable.sum()
        assert (~a.reachable).sum() >= 40  # the far targets at least
    assert reached >= 4 * 40  # every random configuration's fingertip is found again


def test_targets_beyond_the_reach_ball_get_one_start(allegro_right, targets):
    """The ball holds every fingertip of 5,000 random configurations; a target outside it is
    unreachable, answered from the first start alone (its restarts could not reach it)."""
    hand = allegro_right
    rng = np.random.default_rng(2)
    tips, _ = hand.tip_jacobians(hand.random_configuration(rng, 5000))
    for i, f in enumerate(hand.fingers):
        centre, radius = hand._finger_reach[i]
        assert np.linalg.norm(tips[:, i] - centre, axis=1).max() <= radius + 1e-12
        lo, hi = hand.lower[f.q_indices], hand.upper[f.q_indices]
        beyond = np.linalg.norm(targets[:, i] - centre, axis=1) > radius + 1e-6
        assert beyond.sum() >= 40
        finger = hand._compiled_fingers[i]
        ours = compiled_numeric_finger_ik(finger, targets[beyond, i], lo, hi, reach=(centre, radius))
        first = compiled_numeric_finger_ik(finger, targets[beyond, i], lo, hi, restarts=0,
                                           polish_starts=0)
        assert not ours.reachable.any()
        np.testing.assert_array_equal(ours.residual, first.residual)

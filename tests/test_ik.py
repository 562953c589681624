"""Finger IK: closed form for the DLR finger and the numerical solver, round trips and misses."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_close

import pinograsp as pg
from pinograsp.errors import HandModelError
from pinograsp.ik import dlr_finger_fk, dlr_finger_ik, dlr_finger_ik_all

LENGTHS = (0.055, 0.025, 0.025)
LO = np.array([-np.deg2rad(20), 0.0, 0.0])
HI = np.array([np.deg2rad(20), np.pi / 2, np.pi / 2])


def random_reachable_targets(hand, finger, n, rng):
    """Fingertip targets (palm frame) made by FK of random configurations within the limits."""
    f = hand.finger(finger)
    qs = hand.random_configuration(rng, n)
    return qs[:, f.q_indices], np.array(
        [hand.tip_positions(q)[hand.finger_names.index(finger)] for q in qs]
    )


def test_closed_form_round_trip_1000_targets_per_finger(dlr):
    rng = np.random.default_rng(0)
    for i, f in enumerate(dlr.fingers):
        _, targets = random_reachable_targets(dlr, f.name, 1000, rng)
        res = dlr.finger_ik(f.name, targets)
        assert res.reachable.all(), f"{f.name}: {np.sum(~res.reachable)} reachable targets missed"
        q = np.tile(dlr.neutral(), (1000, 1))
        q[:, f.q_indices] = res.q
        assert np.all(res.q >= dlr.lower[f.q_indices]) and np.all(res.q <= dlr.upper[f.q_indices])
        fk = np.array([dlr.tip_positions(qq)[i] for qq in q])  # Pinocchio FK of the solution
        assert_close(fk, targets, 1e-9, f"{f.name} FK(IK(target))")


def test_closed_form_lists_every_solution():
    # Without limits the finger has several solutions; each one reaches the target.
    wide = np.array([-np.pi, -np.pi, -np.pi]), np.array([np.pi, np.pi, np.pi])
    q_true = np.array([[0.2, 0.4, 0.9]])
    target = dlr_finger_fk(q_true, LENGTHS)
    q_all, valid = dlr_finger_ik_all(target, LENGTHS, *wide)
    assert valid.sum() >= 4
    fk = dlr_finger_fk(q_all[valid], LENGTHS)
    assert_close(fk, np.repeat(target, valid.sum(), axis=0), 1e-12, "all solutions")
    assert np.any(np.all(np.abs(q_all[valid] - q_true) < 1e-10, axis=1))
    # Within the real limits exactly one (pip in [0, pi/2] makes the reach monotone).
    _, valid = dlr_finger_ik_all(target, LENGTHS, LO, HI)
    assert valid.sum() == 1


def test_closed_form_unreachable_targets_say_so():
    rng = np.random.default_rng(1)
    far = rng.normal(size=(500, 3))
    far = far / np.linalg.norm(far, axis=1, keepdims=True) * 0.2  # beyond the 105 mm reach
    res = dlr_finger_ik(far, LENGTHS, LO, HI)
    assert not res.reachable.any()
    assert np.all(res.residual >= 0.2 - 0.105 - 1e-12)
    # Targets the finger could reach without limits, but not with them (abduction 60 deg).
    q_out = np.column_stack(
        [np.full(200, np.deg2rad(60)), rng.uniform(0, 1.5, 200), rng.uniform(0.1, 1.5, 200)]
    )
    res = dlr_finger_ik(dlr_finger_fk(q_out, LENGTHS), LENGTHS, LO, HI)
    assert not res.reachable.any()
    assert np.all(res.residual > 1e-9)
    # a residual is the true distance of the returned configuration
    assert_close(
        np.linalg.norm(dlr_finger_fk(res.q, LENGTHS) - dlr_finger_fk(q_out, LENGTHS), axis=1),
        res.residual,
        1e-15,
        "residual",
    )


def test_hand_ik_in_object_frame(dlr):
    rng = np.random.default_rng(2)
    palm = pg.PalmPose.from_rotvec([0.02, -0.01, 0.15], [0.4, 0.1, -0.3])
    q_true = dlr.random_configuration(rng)
    targets = dlr.tip_positions(q_true, palm)
    q, reachable, residual = dlr.ik(targets, palm)
    assert reachable.all()
    assert_close(dlr.tip_positions(q, palm), targets, 1e-9, "IK then FK in the object frame")
    assert_close(q, q_true, 1e-7, "unique solution within limits")


@pytest.mark.parametrize("hand_name", ["dlr_hit2", "allegro_right"])
def test_numeric_ik_round_trip(hand_name):
    hand = pg.load_hand(hand_name)
    rng = np.random.default_rng(3)
    for i, f in enumerate(hand.fingers):
        _, targets = random_reachable_targets(hand, f.name, 1000, rng)
        res = hand.finger_ik(f.name, targets, method="numeric", rng=np.random.default_rng(4))
        miss = np.flatnonzero(~res.reachable)
        assert len(miss) == 0, f"{hand_name} {f.name}: {len(miss)} of 1000 reachable targets missed"
        q = np.tile(hand.neutral(), (1000, 1))
        q[:, f.q_indices] = res.q
        ok = res.reachable
        fk = np.array([hand.tip_positions(qq)[i] for qq in q[ok]])
        assert_close(fk, targets[ok], 1e-6, f"{f.name} FK(numeric IK)")
        assert np.all(res.q >= hand.lower[f.q_indices] - 1e-15)
        assert np.all(res.q <= hand.upper[f.q_indices] + 1e-15)


def test_numeric_ik_unreachable_never_claims_success(allegro_right):
    far = np.array([[0.5, 0.0, 0.0], [0.0, 0.4, 0.3], [0.0, 0.0, -0.6]])
    for f in allegro_right.fingers:
        res = allegro_right.finger_ik(f.name, far)
        assert not res.reachable.any()
        assert np.all(res.residual > 0.2)


def test_numeric_and_closed_form_agree(dlr):
    rng = np.random.default_rng(5)
    _, targets = random_reachable_targets(dlr, "index", 200, rng)
    a = dlr.finger_ik("index", targets, method="dlr_analytic")
    b = dlr.finger_ik("index", targets, method="numeric")
    both = a.reachable & b.reachable
    assert both.mean() > 0.98
    assert_close(a.q[both], b.q[both], 1e-4, "same unique solution")


def test_closed_form_needs_a_dlr_chain(allegro_right):
    with pytest.raises(HandModelError, match="no closed-form IK"):
        allegro_right.finger_ik("index", np.zeros(3), method="dlr_analytic")


def test_numeric_ik_reaches_every_reachable_allegro_target(allegro_right):
    """Fingertips of 300 random configurations (reachable by construction): the numeric IK
    reaches every one, with the polish kept for targets missed by at most 1 mm."""
    rng = np.random.default_rng(0)
    tips, _ = allegro_right.tip_jacobians(allegro_right.random_configuration(rng, 300))
    for i in range(len(allegro_right.fingers)):
        result = allegro_right.finger_ik(i, tips[:, i])
        assert result.reachable.all(), f"finger {i}: {int((~result.reachable).sum())} missed"
        assert result.residual.max() <= 1e-6


def test_numeric_ik_answers_do_not_depend_on_the_batch(allegro_right):
    """A target's answer is the same alone, in a batch, or in another part of the batch (the
    restarts are drawn per target): what makes an evaluation split between processes equal to
    the whole batch's. Targets near and beyond reach, so that restarts and the polish run."""
    rng = np.random.default_rng(3)
    tips, _ = allegro_right.tip_jacobians(allegro_right.random_configuration(rng, 12))
    targets = tips[:, 1] * rng.uniform(0.9, 1.25, size=(12, 1))  # some out of reach
    whole = allegro_right.finger_ik(1, targets)
    assert (~whole.reachable).any() and whole.reachable.any()
    odd = allegro_right.finger_ik(1, targets[1::2])
    np.testing.assert_array_equal(odd.q, whole.q[1::2])
    np.testing.assert_array_equal(odd.residual, whole.residual[1::2])
    for k in (0, 5):
        alone = allegro_right.finger_ik(1, targets[k])
        np.testing.assert_array_equal(alone.q[0], whole.q[k])


def test_compiled_closed_form_equals_the_numpy_reference(dlr):
    """Hand.ik's compiled closed form (pinograsp.ik_kernel) against pinograsp.ik.dlr_finger_ik on
    20,000 configurations x 5 fingers, near and beyond reach: the same reach verdicts, the same
    chosen solution (angles to 1e-12 rad), residuals to 1e-12 m."""
    rng = np.random.default_rng(7)
    tips, _ = dlr.tip_jacobians(dlr.random_configuration(rng, 20000))
    targets = tips * rng.uniform(0.8, 1.2, size=(20000, 1, 1)) + rng.normal(size=tips.shape) * 0.01
    q, reachable, residual = dlr.ik(targets)
    dlr.ik_backend = "numpy"
    try:
        q_ref, reachable_ref, residual_ref = dlr.ik(targets)
    finally:
        dlr.ik_backend = "compiled"
    assert 0.2 < reachable.mean() < 0.8
    np.testing.assert_array_equal(reachable, reachable_ref)
    np.testing.assert_allclose(q, q_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(residual, residual_ref, rtol=0, atol=1e-12)

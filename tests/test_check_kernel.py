"""The compiled kinematics and geometric checks (pinograsp.check_kernel) against the
Pinocchio/numpy/coal reference path (GraspEvaluator._check_python): the same violations in the
same order, sizes to 1e-12 m, the same contact Jacobians to 1e-12."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from pinograsp.config import load_run_config
from pinograsp.seed import find_seed_grasp
from pinograsp.setup import build_setup

ROOT = Path(__file__).resolve().parents[1]


def _evaluator(config_name: str, *overrides: str):
    config, base = load_run_config(ROOT / "configs" / config_name, list(overrides))
    return build_setup(config, base).evaluator


def _checked_candidates(ev, n: int, seed: int = 0):
    """(q, t, R, normals) of reachable candidates around a seed grasp, at three spreads; every
    second one with its joints moved off the IK solution (0.3 rad), so that fingertips leave
    the surface and fingers cross."""
    start = find_seed_grasp(ev, np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    span = ev.upper - ev.lower
    out = []
    while len(out) < n:
        scale = rng.choice([0.002, 0.01, 0.03])
        X = np.clip(start.x + rng.normal(size=(64, len(span))) * scale * span, ev.lower, ev.upper)
        surface, positions, rotations = ev.decode(X)
        F = ev.n_fingers
        p = surface.points.reshape(len(X), F, 3)
        nrm = surface.normals.reshape(len(X), F, 3)
        targets = np.einsum(
            "nfj,nji->nfi", p + ev.hand.fingertip_radius * nrm - positions[:, None], rotations
        )
        q, reachable, _ = ev.hand.ik(targets)
        for k in np.flatnonzero(reachable.all(axis=1)):
            qk = q[k]
            if len(out) % 2:
                qk = np.clip(qk + rng.normal(size=len(qk)) * 0.3, ev.hand.lower, ev.hand.upper)
            out.append((qk, positions[k], rotations[k], nrm[k]))
    return out[:n]


@pytest.mark.parametrize(
    "config_name, overrides",
    [
        ("default.yaml", []),
        ("default.yaml", ["object.name=duck"]),
        ("paper_parallelepiped.yaml", []),  # links may cut 1 mm in: the penetration rule
        ("default.yaml", ["hand.name=allegro_right"]),
    ],
)
def test_compiled_checks_equal_the_reference(config_name, overrides):
    ev = _evaluator(config_name, *overrides)
    kinds: Counter = Counter()
    J_fast = np.zeros((ev.n_fingers, 3, ev.hand.model.nv))
    J_ref = np.zeros_like(J_fast)
    candidates = _checked_candidates(ev, 150)
    for q, t, R, normals in candidates:
        for stop_early in (False, True):
            fast = ev._check(q, t, R, normals, J_fast, stop_early)
            ref = ev._check_python(q, t, R, normals, J_ref, stop_early)
            assert [(v.kind, v.where) for v in fast] == [(v.kind, v.where) for v in ref]
            np.testing.assert_allclose(
                [v.size for v in fast], [v.size for v in ref], rtol=0, atol=1e-12
            )
            np.testing.assert_allclose(J_fast, J_ref, rtol=0, atol=1e-12)
            kinds.update(v.kind for v in ref)
    # the whole batch in one call, with the compiled kinematics and with Pinocchio's
    q, t, R, normals = (np.array(a) for a in zip(*candidates, strict=True))
    reference = [ev._check_python(*c, J_ref) for c in candidates]
    for tree in (ev._tree, None):
        ev._tree = tree
        J_batch = np.zeros((len(q), ev.n_fingers, 3, ev.hand.model.nv))
        batch = ev._check_many(q, t, R, normals, J_batch)
        for fast, ref in zip(batch, reference, strict=True):
            assert [(v.kind, v.where) for v in fast] == [(v.kind, v.where) for v in ref]
            assert all(abs(a.size - b.size) < 1e-12 for a, b in zip(fast, ref, strict=True))
        J_single = np.zeros_like(J_fast)
        ev._check_python(q[-1], t[-1], R[-1], normals[-1], J_single)
        np.testing.assert_allclose(J_batch[-1], J_single, rtol=0, atol=1e-12)
    clean = sum(not ev._check_python(*c, J_ref) for c in candidates)
    assert clean > 0, "no candidate passed every check: the comparison saw only violations"
    for kind in ("contact", "finger_collision"):
        assert kinds[kind] > 0, f"no {kind} violation among the candidates: {dict(kinds)}"
    assert kinds["penetration"] + kinds["clearance"] > 0, dict(kinds)


def test_the_reference_path_is_what_check_backend_python_runs(monkeypatch):
    ev = _evaluator("default.yaml")
    q, t, R, normals = _checked_candidates(ev, 1)[0]
    ev.check_backend = "python"
    called = []
    monkeypatch.setattr(ev, "_check_python", lambda *a, **k: called.append(1) or [])
    ev._check(q, t, R, normals, np.zeros((ev.n_fingers, 3, ev.hand.model.nv)))
    assert called

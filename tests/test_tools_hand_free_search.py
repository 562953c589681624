"""tools/hand_free_search.py: its table holds what best_contact_sets returns for each setting."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from pinograsp.config import load_run_config
from pinograsp.hand_free import best_contact_sets
from pinograsp.setup import build_setup

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from hand_free_search import SESSION_13, main  # noqa: E402

SMALL = ["seed_grasp.contact_sets=1", "seed_grasp.hand_free_samples=20",
         "seed_grasp.hand_free_climbs=2", "seed_grasp.hand_free_climb_evaluations=40",
         "seed_grasp.hand_free_evaluations=60", "seed_grasp.hand_free_sigma=0.02"]


def test_the_table_holds_each_settings_best_epsilon(capsys):
    args = ["--objects", "parallelepiped", "--seeds", "3", "--config",
            str(ROOT / "configs" / "default.yaml")]
    for assignment in SMALL:
        args += ["--set", assignment]
    assert main(args) == 0
    rows = [line.split("|")[1:-1] for line in capsys.readouterr().out.splitlines()[2:]]
    assert [(r[0].strip(), r[1].strip(), r[2].strip()) for r in rows] == [
        ("parallelepiped", "3", "configuration"), ("parallelepiped", "3", "session 13")]
    config, base = load_run_config(ROOT / "configs" / "default.yaml", SMALL)
    setup = build_setup(config, base)
    small = dict(samples=20, climbs=2, climb_evaluations=40, evaluations=60, sigma=0.02,
                 patches=config.seed_grasp.hand_free_patches)  # configs/default.yaml's (60)
    assert small["patches"] == 60.0
    for row, settings in zip(rows, (small, SESSION_13), strict=True):
        found = best_contact_sets(setup.evaluator, np.random.default_rng(3), 1, **settings)
        assert float(row[3]) == pytest.approx(found[0].epsilon, abs=5e-5)
    setup.evaluator.close()


def test_an_unknown_object_is_a_clear_error(capsys):
    assert main(["--objects", "no_such_object", "--seeds", "0", "--config",
                 str(ROOT / "configs" / "default.yaml")]) == 2
    assert "hand_free_search: error" in capsys.readouterr().err

"""Validation of runs: a run validates its final grasp and records its plan; pinograsp validate
on run and study directories; clear errors for what cannot be validated."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import QUICK_SEED_STAGE

import pinograsp as pg
from pinograsp.cli import main
from pinograsp.config import validate_run_config
from pinograsp.errors import ConfigError

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
# a short run of the default configuration: few evaluations and a small seed stage (a small
# hand-free search, the session-16 palm fits); these tests are about the validation
QUICK = [arg for assignment in ("seed=2", "optimizer.max_evaluations=100", "output.figures=false",
                                 "validation.candidates=2", *QUICK_SEED_STAGE)
         for arg in ("--set", assignment)]


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("validated")
    assert main(["run", str(CONFIGS / "default.yaml"), "--out", str(out), *QUICK]) == 0
    return out


def test_run_validates_its_final_grasp_and_records_the_plan(default_run, capsys):
    record = json.loads((default_run / "result.json").read_text())
    validation = json.loads((default_run / "validation.json").read_text())
    assert record["validation"]["holds"] == validation["holds"]
    assert record["validation"]["directions_held"] == validation["directions_held"]
    assert [d["direction"] for d in validation["directions"]] == ["+x", "-x", "+y", "-y", "+z",
                                                                   "-z"]
    assert 1 <= len(validation["candidates"]) <= 2
    plan = record["final"]["plan"]
    hand = pg.load_hand("dlr_hit2")
    names = set(hand.joint_positions(hand.neutral()))
    for key in ("pregrasp", "grasp", "squeeze"):
        assert set(plan[key]) == names  # by joint name, mimic joints included
    assert plan["grasp"] == record["final"]["joint_positions"]
    assert plan["status"] == "ok"  # the default feasibility requires a squeeze
    forces = np.array(plan["forces_n"])
    assert np.abs(forces.sum(axis=0)).max() < 1e-6  # they balance
    # the closing path's dips by finger, as the planner measures them on this grasp
    assert set(plan["closing_dips_m"]) == {f.name for f in hand.fingers}
    assert all(d >= 0 for d in plan["closing_dips_m"].values())


def test_validate_command_records_the_verdict_in_result_json(default_run, tmp_path):
    """A run validated afterwards (pinograsp validate RUN_DIR) carries the verdict in its
    record as a validated run does, so studies and tools/best_known.py can read it."""
    import shutil

    run = tmp_path / "run"
    shutil.copytree(default_run, run)
    record = json.loads((run / "result.json").read_text())
    del record["validation"]
    (run / "result.json").write_text(json.dumps(record))
    (run / "validation.json").unlink()
    assert main(["validate", str(run)]) == 0
    validation = json.loads((run / "validation.json").read_text())
    recorded = json.loads((run / "result.json").read_text())["validation"]
    assert recorded["holds"] == validation["holds"]
    assert recorded["directions_held"] == validation["directions_held"]
    assert recorded["settle_rotation_deg"] == validation["settle_rotation_deg"]


def test_validate_command_reproduces_the_run_s_validation(default_run, capsys):
    before = json.loads((default_run / "validation.json").read_text())
    assert main(["validate", str(default_run)]) == 0
    assert "directions" in capsys.readouterr().out
    after = json.loads((default_run / "validation.json").read_text())
    # the same grasp, read back from result.json (quaternion round trip: ~1e-16 apart)
    assert after["holds"] == before["holds"]
    for a, b in zip(after["directions"], before["directions"], strict=True):
        assert a["holds"] == b["holds"]
        assert a["displacement_m"] == pytest.approx(b["displacement_m"], rel=1e-6, abs=1e-9)
    for finger, force in before["contact_forces_n"].items():
        assert after["contact_forces_n"][finger] == pytest.approx(force, rel=1e-6, abs=1e-9)


def test_validate_refuses_what_it_cannot_validate(tmp_path, capsys):
    assert main(["validate", str(tmp_path)]) == 2
    assert "result.json not found: not a pinograsp run directory" in capsys.readouterr().err
    (tmp_path / "result.json").write_text(
        json.dumps({"status": "failed", "error": "no feasible grasp of x", "method": "pso"})
    )
    assert main(["validate", str(tmp_path)]) == 2
    assert "not a valid run record: name: Field required" in capsys.readouterr().err
    (tmp_path / "result.json").write_text(
        json.dumps({"status": "failed", "error": "no feasible grasp of x", "method": "pso",
                    "name": "x", "hand": "dlr_hit2", "object": {"name": "x"}, "seed": 0})
    )
    assert main(["validate", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "holds no final grasp (status failed: no feasible grasp of x)" in err
    (tmp_path / "result.json").write_text("{truncated")
    assert main(["validate", str(tmp_path)]) == 2
    assert "not readable JSON" in capsys.readouterr().err
    assert not (tmp_path / "validation.json").exists()


def test_validation_keys_are_checked():
    with pytest.raises(ConfigError, match="unknown key 'force' in 'validation'"):
        validate_run_config({"validation": {"force": 3}})
    with pytest.raises(ConfigError, match="stiffness values must be > 0"):
        validate_run_config({"squeeze": {"stiffness": {"index_mcp": -1.0}}})
    config = validate_run_config({"squeeze": {"stiffness": {"index_mcp": 5.0}}})
    assert config.squeeze.stiffness == {"index_mcp": 5.0}


def test_a_run_without_validation_still_plans(tmp_path):
    out = tmp_path / "run"
    code = main(["run", str(CONFIGS / "default.yaml"), "--out", str(out), *QUICK,
                 "--set", "validation.enabled=false"])
    assert code == 0
    record = json.loads((out / "result.json").read_text())
    assert "validation" not in record and not (out / "validation.json").exists()
    assert record["final"]["plan"]["status"] == "ok"

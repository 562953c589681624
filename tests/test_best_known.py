"""Best-known references: the stored grasps re-score, a study measures its runs against them."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
import yaml

import pinograsp.best_known as best_known
from pinograsp.cli import main
from pinograsp.config import validate_run_config
from pinograsp.resources import best_known_dir
from pinograsp.setup import build_setup

STORED = sorted(best_known_dir().glob("*.json"))


def test_the_paper_objects_have_a_reference_for_the_dlr_hand():
    names = {p.name for p in STORED}
    assert {"dlr_hit2__parallelepiped.json", "dlr_hit2__duck.json"} <= names


@pytest.mark.parametrize("path", STORED, ids=[p.stem for p in STORED])
def test_a_stored_reference_re_scores_to_its_recorded_quality(path):
    """Each stored grasp (the best feasible and the best that holds), evaluated again from its
    run's configuration and candidate vector: feasible, the same Q to 1e-9."""
    data = json.loads(path.read_text())
    for which in ("feasible", "holds"):
        entry = data[which]
        if entry is None:
            continue
        config = validate_run_config(entry["config"])
        assert best_known.scoring(config.model_dump()) == data["scoring"]
        evaluator = build_setup(config).evaluator
        result = evaluator.evaluate(np.array(entry["x"]))
        evaluator.close()
        assert result.feasible, (which, result.violations)
        assert result.quality == pytest.approx(entry["quality"], abs=1e-9)
    if data["holds"] is not None:
        assert data["holds"]["holds"] is True
        assert data["holds"]["quality"] <= data["feasible"]["quality"]


def _study(tmp_path, seeds):
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({
        "name": "tiny",
        "base": {
            "optimizer": {"max_evaluations": 84, "swarm_size": 42},
            "output": {"figures": False},
            "validation": {"enabled": False},
            "threads": 1,
        },
        "methods": ["pso"],
        "objects": ["parallelepiped"],
        "hands": ["dlr_hit2"],
        "seeds": seeds,
        "workers": 1,
    }))
    return path


def _rows(out):
    with (out / "runs.csv").open() as fh:
        return list(csv.DictReader(fh))


def test_a_study_reports_each_runs_gap_to_the_best_known(tmp_path, monkeypatch):
    out, refs = tmp_path / "out", tmp_path / "refs"
    monkeypatch.setattr(best_known, "best_known_dir", lambda: refs)  # none stored there yet
    assert main(["study", str(_study(tmp_path, [2, 7, 11])), "--out", str(out)]) == 0
    assert all(r["gap_to_best"] == "" for r in _rows(out))  # no reference for this scoring yet
    written = best_known.store_references(best_known.references_from_study(out), refs)
    assert [p.name for p in written] == ["dlr_hit2__parallelepiped.json"]
    stored = json.loads(written[0].read_text())
    qualities = [float(r["final_quality"]) for r in _rows(out)]
    assert stored["feasible"]["quality"] == max(qualities) and stored["runs"] == 3
    assert stored["holds"] is None  # nothing was validated

    assert main(["study", str(_study(tmp_path, [2, 7, 11])), "--out", str(out)]) == 0  # resumed
    rows = _rows(out)
    gaps = [float(r["gap_to_best"]) for r in rows]
    best = max(qualities)
    expected = [(best - float(r["final_quality"])) / abs(best) for r in rows]
    np.testing.assert_allclose(gaps, expected, rtol=0, atol=1e-12)
    assert min(gaps) == 0.0
    near = sum(g <= 0.05 for g in gaps)
    summary = (out / "summary.md").read_text()
    assert f"| {near}/3 |" in summary

    # a run scored otherwise (another friction coefficient) is not measured against it
    other = validate_run_config({"hand": {"name": "dlr_hit2"}, "object": {"name": "parallelepiped"},
                                 "contact": {"mu": 0.5}}).model_dump()
    assert math.isnan(best_known.gap_to_best(other, 0.1))
    same = validate_run_config(stored["feasible"]["config"]).model_dump()
    assert best_known.gap_to_best(same, best / 2) == pytest.approx(0.5)
    # how infeasible candidates are scored does not change Q: the same reference applies
    graded = dict(stored["feasible"]["config"])
    graded["feasibility"] = {**graded.get("feasibility", {}), "check_unreachable": True}
    graded = validate_run_config(graded).model_dump()
    assert graded["feasibility"]["check_unreachable"] is True
    assert best_known.gap_to_best(graded, best / 2) == pytest.approx(0.5)


def test_a_better_stored_reference_is_kept(tmp_path):
    refs = tmp_path / "refs"
    base = {"hand": "h", "object": "o", "scoring": {"a": 1}, "runs": 1, "study": "s"}
    good = {**base, "feasible": {"quality": 0.3}, "holds": {"quality": 0.2, "holds": True}}
    worse = {**base, "feasible": {"quality": 0.25}, "holds": None}
    best_known.store_references({("h", "o"): good}, refs)
    best_known.store_references({("h", "o"): worse}, refs)
    kept = best_known.load_best_known("h", "o", refs)
    assert kept.feasible["quality"] == 0.3 and kept.holds["quality"] == 0.2
    other = {**worse, "scoring": {"a": 2}}  # another scoring replaces it
    best_known.store_references({("h", "o"): other}, refs)
    assert best_known.load_best_known("h", "o", refs).feasible["quality"] == 0.25

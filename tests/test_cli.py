"""The command line on bad input: one line ``pinograsp: error: ...``, exit status 2, nothing lost."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from pinograsp.cli import main

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


@pytest.mark.parametrize(
    ("assignment", "message"),
    [
        ("seed=-1", "seed: Input should be greater than or equal to 0"),
        ("optimizer.c1=-5", "optimizer.c1: Input should be greater than or equal to 0"),
        ("optimizer.inertia_start=.nan", "optimizer.inertia_start: Input should be a finite number"),
        ("contact.num_edges=2", "contact.num_edges: Input should be greater than or equal to 3"),
        ("contact.mu=.inf", "contact.mu: Input should be a finite number"),
        ("optimizer.max_evaluations=10", "max_evaluations = 10 is too small for method 'cmaes'"),
        ("optimizer.method=annealing", "unknown search method 'annealing'; available: cmaes, cmaes_hybrid, cmaes_race, hybrid"),
    ],
)
def test_bad_values_are_one_line_errors(tmp_path, capsys, assignment, message):
    out = tmp_path / "out"
    code = main(["run", str(CONFIGS / "default.yaml"), "--out", str(out), "--set", assignment])
    err = capsys.readouterr().err
    assert code == 2 and message in err
    assert err.startswith("pinograsp: error: ") and err.count("\n") == 1
    assert "https://" not in err and not out.exists()  # refused before anything was written


def test_frictionless_contacts_are_refused_before_any_search(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["run", str(CONFIGS / "default.yaml"), "--out", str(out), "--set", "contact.mu=0"])
    assert code == 2
    assert "contact.mu = 0 (frictionless) needs at least 7 contacts" in capsys.readouterr().err
    assert not out.exists()


def test_out_that_is_a_file_or_not_writable(tmp_path, capsys, monkeypatch):
    target = tmp_path / "a_file"
    target.write_text("keep me")
    assert main(["run", str(CONFIGS / "default.yaml"), "--out", str(target)]) == 2
    assert "is a file, not a directory" in capsys.readouterr().err
    assert target.read_text() == "keep me"
    import pinograsp.experiments as experiments

    monkeypatch.setattr(experiments.os, "access", lambda path, mode: False)  # root ignores modes
    assert main(["run", str(CONFIGS / "default.yaml"), "--out", str(tmp_path / "new")]) == 2
    assert "cannot write into" in capsys.readouterr().err


@pytest.fixture
def finished_run_dir(tmp_path):
    """A real run directory (a short run of the parallelepiped)."""
    out = tmp_path / "run"
    code = main(
        ["run", str(CONFIGS / "paper_parallelepiped.yaml"), "--out", str(out), "--set", "seed=4",
         "--set", "optimizer.max_evaluations=84", "--set", "output.figures=false",
         "--set", "validation.enabled=false"]
    )
    assert code == 0
    return out


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b'{"name": "t", "hand', "not readable JSON"),
        (b"", "not readable JSON"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "not readable JSON"),
        (b"[1, 2, 3]", "does not hold a run record"),
        (b'{"name": "t"}', "hand: Field required"),
    ],
)
def test_show_on_a_damaged_result_json(finished_run_dir, capsys, content, message):
    (finished_run_dir / "result.json").write_bytes(content)
    assert main(["show", str(finished_run_dir)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("pinograsp: error: ") and message in err


@pytest.mark.parametrize("text", ["evaluations,wall\n1,x,y,z\n", "a,b\n1,2\n3,4\n", ""])
def test_show_on_a_corrupt_history(finished_run_dir, capsys, text):
    (finished_run_dir / "history.csv").write_text(text)
    assert main(["show", str(finished_run_dir)]) == 2
    assert "history.csv is missing or corrupt" in capsys.readouterr().err


def test_run_refuses_a_directory_holding_another_run(finished_run_dir, tmp_path, capsys):
    before = (finished_run_dir / "result.json").read_bytes()
    (finished_run_dir / "grasp_final.png").write_bytes(b"stale figure")
    args = ["run", str(CONFIGS / "paper_parallelepiped.yaml"), "--out", str(finished_run_dir),
            "--set", "seed=4", "--set", "optimizer.max_evaluations=42",
            "--set", "output.figures=false", "--set", "validation.enabled=false"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "already holds a run of dlr_hit2 on parallelepiped (status completed, 84" in err
    assert "--overwrite" in err
    assert (finished_run_dir / "result.json").read_bytes() == before  # nothing lost
    assert main([*args, "--overwrite"]) == 0
    record = json.loads((finished_run_dir / "result.json").read_text())
    assert record["evaluations"] == 42
    assert not (finished_run_dir / "grasp_final.png").exists()  # no stale figure of the old run


def test_a_failing_setup_writes_nothing(finished_run_dir, tmp_path, capsys):
    before = {p.name: p.read_bytes() for p in finished_run_dir.iterdir()}
    code = main(["run", str(CONFIGS / "default.yaml"), "--out", str(finished_run_dir),
                 "--overwrite", "--set", f"object.path={tmp_path / 'missing.stl'}"])
    assert code == 2 and "mesh file not found" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in finished_run_dir.iterdir()} == before


def test_show_says_which_object_when_a_directory_mixes_two_runs(finished_run_dir, tmp_path,
                                                                  capsys):
    mixed = tmp_path / "mixed"
    shutil.copytree(finished_run_dir, mixed)
    text = (mixed / "config.yaml").read_text().replace("name: parallelepiped", "name: duck")
    (mixed / "config.yaml").write_text(text)
    assert main(["show", str(mixed)]) == 2
    assert "describes dlr_hit2 on duck" in capsys.readouterr().err


def test_a_grasp_that_fails_names_the_fingers_whose_closing_path_sweeps_into_the_object():
    from pinograsp.cli import _closing_note

    plan = {"closing_dips_m": {"thumb": 0.00075, "index": 0.0, "little": 0.0001}}
    note = _closing_note(plan)
    assert "the thumb's by 0.75 mm" in note and "little" not in note
    plan["closing_dips_m"]["thumb"] = 0.0003  # below the 0.4 mm named
    assert _closing_note(plan) is None
    assert _closing_note({}) is None and _closing_note(None) is None  # older records


def test_the_grasps_line_counts_the_searched_and_the_holding_grasps():
    """pinograsp run's line for output.grasps: kept of asked, the further grasps searched and
    their evaluations, how many hold, and the best that holds when the first does not."""
    from types import SimpleNamespace as G

    from pinograsp.cli import _grasps_line

    grasps = [G(quality=0.32, source="search", validation={"holds": False}),
              G(quality=0.31, source="grasp_search", search_evaluations=1500,
                validation={"holds": False}),
              G(quality=0.30, source="grasp_search", search_evaluations=1200,
                validation={"holds": True})]
    record = G(grasps=grasps, grasp_searches=3, grasp_search_evaluations=4200)
    line = _grasps_line(record, 4)
    assert line.startswith("  3 of the 4 distinct grasps asked for, 2 of them searched from the "
                           "seed stage's other candidates (3 searches, 4200 evaluations more); "
                           "1 hold")
    assert "(the best of them: rank 3, Q 0.3)" in line
    grasps[0].validation = {"holds": True}
    assert "the best of them" not in _grasps_line(record, 4)
    plain = _grasps_line(G(grasps=[G(quality=0.3, source="search")]), 2)
    assert plain == "  1 of the 2 distinct grasps asked for; result.json's grasps, grasps.json"

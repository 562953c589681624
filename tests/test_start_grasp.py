"""A seed grasp read from a file (``seed_grasp.method: given``): the run starts exactly there, and a
start that is not this run's kind of grasp is refused before anything is written."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pinograsp.cli import main
from pinograsp.config import ConfigError, validate_run_config
from pinograsp.errors import InvalidInputError, MissingFileError, UnknownNameError
from pinograsp.resources import best_known_dir
from pinograsp.setup import build_setup
from pinograsp.start_grasp import read_start, start_vector

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
BOX_REFERENCE = best_known_dir() / "dlr_hit2__parallelepiped.json"
QUICK = ["optimizer.max_evaluations=84", "validation.enabled=false", "output.figures=false"]


def run_set(out: Path, *assignments: str) -> int:
    sets = [arg for a in (*QUICK, *assignments) for arg in ("--set", a)]
    return main(["run", str(CONFIGS / "default.yaml"), "--out", str(out), *sets])


@pytest.fixture(scope="module")
def first_run(tmp_path_factory) -> Path:
    """A short default run on the box (its result.json is the start of the tests below), from the
    approach seed with a wide first step so that 210 evaluations find several distinct grasps."""
    out = tmp_path_factory.mktemp("first")
    assert run_set(out, "seed=0", "output.grasps=3", "optimizer.max_evaluations=210",
                   "seed_grasp.method=approach", "optimizer.cma_sigma=0.02") == 0
    return out


@pytest.fixture(scope="module")
def box_setup():
    config = validate_run_config(
        {"hand": {"name": "dlr_hit2"}, "object": {"name": "parallelepiped"}}
    )
    setup = build_setup(config)
    yield setup
    setup.evaluator.close()


def _result(first_run: Path) -> dict:
    return json.loads((first_run / "result.json").read_text())


def test_a_run_starts_from_the_final_grasp_of_another(first_run, tmp_path):
    """The second run's initial grasp is the first run's final grasp, to the last bit, and its
    Q the same; the search then goes on from there (never below it)."""
    before = _result(first_run)
    out = tmp_path / "second"
    assert (
        run_set(
            out,
            "seed_grasp.method=given",
            f"seed_grasp.start={first_run / 'result.json'}",
            "seed=11",
        )
        == 0
    )
    after = json.loads((out / "result.json").read_text())
    assert after["initial"]["x"] == before["final"]["x"]
    assert after["initial"]["quality"] == pytest.approx(before["final"]["quality"], abs=1e-12)
    assert after["seed_evaluations"] == 1
    assert after["final"]["quality"] >= after["initial"]["quality"]


def test_the_initial_grasp_can_be_chosen(first_run, box_setup):
    record = _result(first_run)
    path = first_run / "result.json"
    assert start_vector(box_setup, path, "initial").tolist() == record["initial"]["x"]
    assert start_vector(box_setup, path).tolist() == record["final"]["x"]


def test_a_ranked_grasp_can_be_chosen(first_run, box_setup, tmp_path):
    """``start_grasp: 2`` is the second of the run's distinct grasps; a rank it does not have is
    refused with the ranks it has, and rank 0 is no rank."""
    record = _result(first_run)
    ranked = record["grasps"]
    assert len(ranked) >= 2
    path = first_run / "result.json"
    assert start_vector(box_setup, path, 2).tolist() == ranked[1]["x"]
    assert start_vector(box_setup, path, "1").tolist() == ranked[0]["x"]
    with pytest.raises(InvalidInputError, match=f"ranks 1 to {len(ranked)}"):
        start_vector(box_setup, path, len(ranked) + 1)
    with pytest.raises(InvalidInputError, match="no grasp 0"):
        start_vector(box_setup, path, 0)
    del record["grasps"]
    single = tmp_path / "single.json"
    single.write_text(json.dumps(record))
    with pytest.raises(InvalidInputError, match="0 ranked grasps.*use final or initial"):
        start_vector(box_setup, single, 1)
    config = validate_run_config(
        {"seed_grasp": {"method": "given", "start": str(path), "start_grasp": 2}}
    )
    assert config.seed_grasp.start_grasp == 2


def test_a_best_known_reference_is_a_start(box_setup):
    """The stored reference's grasp, checked against the run's sections, is its stored x."""
    data = json.loads(BOX_REFERENCE.read_text())
    x = start_vector(box_setup, BOX_REFERENCE)
    assert x.tolist() == data["feasible"]["x"]
    assert box_setup.evaluator.evaluate(x).quality == pytest.approx(
        data["feasible"]["quality"], abs=1e-9
    )


def test_a_grasp_of_another_object_is_refused(tmp_path, box_setup):
    """The duck's reference, on a box run: its object section is not the run's."""
    duck = best_known_dir() / "dlr_hit2__duck.json"
    with pytest.raises(InvalidInputError, match="object"):
        start_vector(box_setup, duck)


def _tamper_contact(entry):
    entry["contacts"][2]["point"][0] += 1e-6


def _tamper_finger(entry):
    entry["contacts"][0]["finger"] = "pinky"


def _tamper_length(entry):
    entry["x"] = entry["x"][:-1]


@pytest.mark.parametrize(
    "tamper, message",
    [
        (_tamper_contact, "middle contact 1e-06 m"),  # contacts x does not give
        (_tamper_finger, "fingers"),  # another hand's fingers
        (_tamper_length, r"shape \(15,\)"),  # a vector of the wrong length
    ],
)
def test_a_final_grasp_that_is_not_this_runs_kind_is_refused(
    first_run, tmp_path, box_setup, tamper, message
):
    record = _result(first_run)
    tamper(record["final"])
    path = tmp_path / "tampered.json"
    path.write_text(json.dumps(record))
    with pytest.raises(InvalidInputError, match=message):
        start_vector(box_setup, path)


def test_a_start_outside_the_search_box_is_refused(tmp_path, box_setup):
    """A palm position beyond the palm's box (the reference's, moved 10 m) names its
    coordinate and the box."""
    data = json.loads(BOX_REFERENCE.read_text())
    data["feasible"]["x"][-6] += 10.0
    path = tmp_path / "far.json"
    path.write_text(json.dumps(data))
    n = len(data["feasible"]["x"])
    with pytest.raises(InvalidInputError, match=f"coordinate {n - 6} of x"):
        start_vector(box_setup, path)


def test_files_that_hold_no_start_are_refused(tmp_path, first_run):
    with pytest.raises(MissingFileError, match="seed_grasp.start"):
        read_start(tmp_path / "absent.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(InvalidInputError, match="not JSON"):
        read_start(bad)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"grasps": []}))
    with pytest.raises(InvalidInputError, match="neither"):
        read_start(other)
    with pytest.raises(UnknownNameError, match="available: 1, 2, ... .*final, initial"):
        read_start(first_run / "result.json", "feasible")
    record = _result(first_run)
    del record["final"]["x"]
    stripped = tmp_path / "no_x.json"
    stripped.write_text(json.dumps(record))
    with pytest.raises(InvalidInputError, match="no final grasp"):
        read_start(stripped)


def test_a_bad_start_writes_nothing(tmp_path):
    out = tmp_path / "never"
    with pytest.raises(MissingFileError):
        main_raising(out)
    assert not out.exists()


def main_raising(out: Path) -> None:
    from pinograsp.config import load_run_config
    from pinograsp.experiments import run

    config, base = load_run_config(
        CONFIGS / "default.yaml",
        [*QUICK, "seed_grasp.method=given", f"seed_grasp.start={out.parent / 'absent.json'}"],
    )
    run(config, out, base)


@pytest.mark.parametrize(
    "section, message",
    [
        ({"method": "given"}, "needs seed_grasp.start"),
        ({"start": "a.json"}, "read only by method given"),
        ({"method": "random", "start_grasp": "final"}, "read only by method given"),
    ],
)
def test_the_configuration_says_what_goes_with_given(section, message):
    with pytest.raises(ConfigError, match=message):
        validate_run_config({"seed_grasp": section})

"""tools/contact_set_searches.py: with the run's draw, one of its searches is the run's own, bit
for bit; every set's final grasp is written as a start file that a run reads."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from pinograsp.cli import main as cli_main
from pinograsp.config import load_run_config
from pinograsp.setup import build_setup
from pinograsp.start_grasp import start_vector

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(ROOT / "tests"))
from conftest import QUICK_SEED_STAGE  # noqa: E402
from contact_set_searches import main  # noqa: E402

SMALL = ["optimizer.max_evaluations=210", "validation.enabled=false", "output.figures=false",
         *QUICK_SEED_STAGE]
DEFAULT = str(ROOT / "configs" / "default.yaml")


def test_the_run_draw_holds_the_runs_own_search(tmp_path, capsys):
    run_dir, sets_dir = tmp_path / "run", tmp_path / "sets"
    overrides = [a for s in SMALL for a in ("--set", s)]
    assert cli_main(["run", DEFAULT, "--out", str(run_dir), "--set", "seed=2", *overrides]) == 0
    record = json.loads((run_dir / "result.json").read_text())
    assert main(["--seed", "2", "--config", DEFAULT, "--sets", "4", "--out", str(sets_dir),
                 *overrides]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| ")]
    written = sorted(sets_dir.glob("set*.json"))
    assert len(rows) == 1 + len(written) and len(written) >= 2  # the header, one row a set
    finals = [json.loads(f.read_text())["final"] for f in written]
    # seed 2's start is feasible (the run keeps its search's best, no fallback), and it is the
    # best-scored candidate of one contact set: that set's search is the run's (the same
    # start, the same random stream, the same budget)
    assert record["initial"]["feasible"]
    same = [f for f in finals if f["x"] == record["final"]["x"]]
    assert len(same) == 1 and same[0]["quality"] == record["final"]["quality"]
    # the table's final Q is the file's, and the sets are listed sharpest first
    for row, final in zip(rows[1:], finals, strict=True):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert float(cells[-3]) == round(final["quality"], 4)
    epsilons = [float(row.strip("|").split("|")[1]) for row in rows[1:]]
    assert epsilons == sorted(epsilons, reverse=True)
    # each file is a start a run reads, its x where its contacts are
    config, base = load_run_config(DEFAULT, [*SMALL, "seed_grasp.method=given",
                                             f"seed_grasp.start={written[0]}"])
    setup = build_setup(config, base)
    assert np.array_equal(start_vector(setup, written[0]), np.array(finals[0]["x"]))
    setup.evaluator.close()


def test_a_seed_stage_other_than_contacts_first_is_a_clear_error(capsys):
    assert main(["--seed", "0", "--config", DEFAULT, "--set", "seed_grasp.method=approach"]) == 2
    assert "contact_set_searches: error: " in capsys.readouterr().err


def test_more_than_one_draw_is_a_clear_error(capsys):
    assert main(["--seed", "0", "--config", DEFAULT, "--set", "seed_grasp.draws=2"]) == 2
    assert "replays one hand-free draw, the configuration has seed_grasp.draws 2" in \
        capsys.readouterr().err


def test_streams_search_each_sets_start_on_its_own_random_streams(capsys):
    from contact_set_searches import set_starts

    from pinograsp.best_known import reference_for
    from pinograsp.methods import BoxProblem, run_method

    overrides = [a for s in SMALL for a in ("--set", s)]
    assert main(["--seed", "2", "--config", DEFAULT, "--sets", "2", "--streams", "2",
                 *overrides]) == 0
    out = capsys.readouterr().out
    table = out[out.index("further streams"):]
    rows = [line for line in table.splitlines() if line.startswith("| ")][1:]
    config, base = load_run_config(DEFAULT, [*SMALL, "seed=2"])
    setup = build_setup(config, base)
    ev = setup.evaluator
    starts = set_starts(ev, config, 2, 2, "run")
    reference = reference_for(config.model_dump())
    assert reference is not None and len(rows) == len(starts) == 2
    for j, (row, (_, x0, _, _)) in enumerate(zip(rows, starts, strict=True)):
        cells = [c.strip() for c in row.strip("|").split("|")]
        printed = [float(v) for v in cells[3].split(",")]
        finals = []
        for s in range(2):  # stream s of set j: its search from default_rng([seed, j, s])
            problem = BoxProblem(ev.lower, ev.upper, lambda Z: ev.evaluate_batch(Z).quality,
                                 budget=config.optimizer.max_evaluations, seeds=x0[None],
                                 label="x", evaluator=ev)
            finals.append(run_method(problem, config.optimizer,
                                     np.random.default_rng([2, j, s])).quality)
        assert printed == [round(q, 4) for q in finals]
        assert float(cells[4]) == round(float(np.median(finals)), 4)
        assert cells[5] == f"{sum(reference.gap(q) <= 0.05 for q in finals)}/2"
    ev.close()


def test_a_negative_stream_count_is_a_clear_error(capsys):
    assert main(["--seed", "0", "--config", DEFAULT, "--streams", "-1"]) == 2
    assert "--streams must be 0 or more" in capsys.readouterr().err

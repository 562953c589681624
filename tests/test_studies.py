"""Studies: runs.csv, summary, plots, resuming, and Dask against the local executor."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from pinograsp.cli import main
from pinograsp.contact_groups import contact_groups, groups_label
from pinograsp.studies import RUNS_COLUMNS

STUDY = {
    "name": "tiny",
    "base": {
        "optimizer": {"max_evaluations": 84, "swarm_size": 42},
        "output": {"figures": False},
        "threads": 1,
        "objective": {"kind": "weighted"},
        "chart": {"kind": "direction"},
    },
    "methods": ["pso", "pswarm"],
    "objects": ["parallelepiped"],
    "hands": ["dlr_hit2"],
    "seeds": [2, 7],  # seeds whose seed-grasp search is short under the default feasibility
    "workers": 2,
}


def write_study(tmp_path: Path, **changes) -> Path:
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({**STUDY, **changes}))
    return path


def read_rows(path: Path) -> list[dict]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def local_study(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("study")
    out = tmp / "out"
    assert main(["study", str(write_study(tmp)), "--out", str(out)]) == 0
    return tmp, out


def test_study_writes_runs_summary_and_plots(local_study):
    _, out = local_study
    rows = read_rows(out / "runs.csv")
    assert list(rows[0]) == RUNS_COLUMNS
    assert len(rows) == 4
    assert {(r["method"], r["seed"]) for r in rows} == {
        ("pso", "2"),
        ("pso", "7"),
        ("pswarm", "2"),
        ("pswarm", "7"),
    }
    assert all(r["evaluations"] == "84" for r in rows)  # equal exact budgets
    summary = (out / "summary.md").read_text()
    assert "| dlr_hit2 | parallelepiped | pso | 2 |" in summary and "Wilcoxon" in summary
    for r in rows:  # each run's contact groups, from its final grasp's contacts
        record = json.loads(
            (out / "runs" / f"dlr_hit2__parallelepiped__{r['method']}__seed{r['seed']}"
             / "result.json").read_text()
        )
        contacts = record["final"]["contacts"]
        expected = contact_groups(
            np.array([c["normal"] for c in contacts]), [c["finger"] for c in contacts]
        )
        assert r["contact_groups"] == groups_label(expected) != ""
    for name in ("final_quality.png", "convergence_evaluations.png", "convergence_time.png"):
        assert (out / name).is_file()


def test_interrupted_study_resumes_without_redoing_runs(local_study):
    tmp, out = local_study
    runs = sorted((out / "runs").iterdir())
    kept = runs[0] / "result.json"
    stamp = kept.stat().st_mtime_ns
    redo = runs[1] / "result.json"
    redo.unlink()  # as if the study had been stopped before this run finished
    before = read_rows(out / "runs.csv")
    assert main(["study", str(write_study(tmp)), "--out", str(out)]) == 0
    assert kept.stat().st_mtime_ns == stamp  # not redone
    assert redo.is_file()
    after = read_rows(out / "runs.csv")
    strip = [{k: v for k, v in r.items() if k != "wall_time_s"} for r in after]
    assert strip == [{k: v for k, v in r.items() if k != "wall_time_s"} for r in before]


def test_study_overrides_reach_into_the_base(tmp_path):
    from pinograsp.studies import expand_runs, load_study_config

    study, base = load_study_config(
        write_study(tmp_path), ["base.optimizer.max_evaluations=126", "seeds=[1]"]
    )
    runs = expand_runs(study, base)
    assert len(runs) == 2 and all(cfg.optimizer.max_evaluations == 126 for _, cfg, _ in runs)
    assert runs[0][0] == "dlr_hit2__parallelepiped__pso__seed1"


def test_unknown_study_key(tmp_path, capsys):
    path = write_study(tmp_path, method=["pso"])
    assert main(["study", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "unknown key 'method' in the study configuration; valid keys:" in capsys.readouterr().err


def test_dask_local_cluster_gives_the_same_numbers(local_study, tmp_path):
    _, local_out = local_study
    out = tmp_path / "dask"
    path = write_study(tmp_path, executor={"kind": "dask"})
    assert main(["study", str(path), "--out", str(out)]) == 0
    strip = lambda rows: [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]  # noqa: E731
    assert strip(read_rows(out / "runs.csv")) == strip(read_rows(local_out / "runs.csv"))


def test_a_failing_combination_is_recorded_and_the_study_goes_on(tmp_path, capsys):
    import trimesh

    tiny = tmp_path / "tiny_cube.stl"
    trimesh.creation.box(extents=(0.006, 0.006, 0.006)).export(tiny)
    base = {**STUDY["base"], "seed_grasp": {"max_poses": 120}}
    path = write_study(
        tmp_path,
        base=base,
        methods=["pso"],
        objects=["parallelepiped", {"path": str(tiny)}, {"path": str(tmp_path / "gone.stl")}],
        seeds=[2],  # a seed whose seed-grasp search is short under the default feasibility
    )
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "2 of 3 runs did not finish" in err and "--retry-failed" in err
    rows = {r["object"]: r for r in read_rows(out / "runs.csv")}
    assert rows["parallelepiped"]["status"] == "completed"
    assert rows["parallelepiped"]["feasible"] == "True"
    for name in ("tiny_cube", "gone"):
        assert rows[name]["status"] == "failed" and rows[name]["feasible"] == "False"
        assert rows[name]["final_quality"] == "nan"
    failed = out / "runs" / "dlr_hit2__tiny_cube__pso__seed2" / "result.json"
    record = json.loads(failed.read_text())
    assert record["stage"] == "seed_grasp"  # the seed search's spent evaluations, as it says
    assert f"({rows['tiny_cube']['evaluations']} evaluations)" in record["error"]
    summary = (out / "summary.md").read_text()
    assert "| dlr_hit2 | tiny_cube | pso | 1 | 1 | 0% | n/a |" in summary
    assert "no feasible grasp of tiny_cube with dlr_hit2 after 120 palm poses" in summary
    assert "MissingFileError: mesh file not found" in summary

    # resuming keeps the failed records (they would fail again under the same seed) ...
    stamp = failed.stat().st_mtime_ns
    assert main(["study", str(path), "--out", str(out)]) == 1
    assert failed.stat().st_mtime_ns == stamp
    # ... and --retry-failed reruns them
    assert main(["study", str(path), "--out", str(out), "--retry-failed"]) == 1
    assert failed.stat().st_mtime_ns != stamp


def test_runs_carry_the_simulated_success_and_validate_rewrites_them(local_study, tmp_path):
    import shutil

    _, out = local_study
    rows = read_rows(out / "runs.csv")
    assert all(r["holds"] in ("True", "False") for r in rows)
    assert all(0 <= int(r["directions_held"]) <= 6 for r in rows)
    assert "holds (sim)" in (out / "summary.md").read_text()
    # a copy whose runs lost their validation: pinograsp validate STUDY_DIR restores it
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    for result in (copy / "runs").glob("*/result.json"):
        record = json.loads(result.read_text())
        record.pop("validation")
        result.write_text(json.dumps(record))
        (result.parent / "validation.json").unlink()
    assert main(["validate", str(copy)]) == 0
    again = read_rows(copy / "runs.csv")
    assert [r["holds"] for r in again] == [r["holds"] for r in rows]
    assert all((p / "validation.json").is_file() for p in (copy / "runs").iterdir())


# ---------------------------------------------------------------------- robustness
@pytest.fixture
def study_copy(local_study, tmp_path):
    """A private copy of the finished tiny study (the tests below damage it)."""
    import shutil

    src_tmp, src = local_study
    out = tmp_path / "out"
    shutil.copytree(src, out)
    return out


def test_a_changed_configuration_is_rerun_and_said_so(study_copy, tmp_path, capfd):
    """Rerunning into the same --out with a larger budget reruns the runs (not silently keeping
    the old ones) and says why."""
    path = write_study(tmp_path, base={**STUDY["base"], "optimizer": {
        "max_evaluations": 126, "swarm_size": 42}})
    assert main(["study", str(path), "--out", str(study_copy)]) == 0
    err = capfd.readouterr().err
    assert "rerunning it: it was run with another configuration (optimizer.max_evaluations: " \
           "84 -> 126)" in err
    assert {r["evaluations"] for r in read_rows(study_copy / "runs.csv")} == {"126"}


def test_a_truncated_run_record_is_redone_and_said_so(study_copy, tmp_path, capfd):
    runs = sorted((study_copy / "runs").iterdir())
    (runs[0] / "result.json").write_text('{"name": "trunc')
    assert main(["study", str(write_study(tmp_path)), "--out", str(study_copy)]) == 0
    assert "redoing it, its result.json is unusable" in capfd.readouterr().err
    assert json.loads((runs[0] / "result.json").read_text())["status"] == "completed"


_ORIGINAL_RUN_ONE = None  # the real worker, for the wrappers below (module level: picklable)


def _killed_for_seed_7(config_dict, *args):
    import os
    import signal

    if config_dict["seed"] == 7 and config_dict["optimizer"]["method"] == "pso":
        os.kill(os.getpid(), signal.SIGKILL)  # as the out-of-memory killer would
    return _ORIGINAL_RUN_ONE(config_dict, *args)


def _interrupting_after_seed_2(config_dict, *args):
    import os
    import signal

    row = _ORIGINAL_RUN_ONE(config_dict, *args)
    if config_dict["seed"] == 2 and config_dict["optimizer"]["method"] == "pso":
        os.kill(os.getppid(), signal.SIGINT)  # Ctrl-C reaches the study's process
    return row


def _wrap_worker(monkeypatch, wrapper):
    global _ORIGINAL_RUN_ONE
    import pinograsp.studies as studies

    _ORIGINAL_RUN_ONE = studies._run_one
    monkeypatch.setattr(studies, "_run_one", wrapper)  # the workers are forked: they see it


def test_a_dead_worker_becomes_a_failed_row(tmp_path, monkeypatch, capfd):
    """A worker killed (as by the out-of-memory killer) while running one run: that run becomes a
    failed row, the runs it took along are redone in a fresh pool, and the study goes on."""
    _wrap_worker(monkeypatch, _killed_for_seed_7)
    out = tmp_path / "out"
    assert main(["study", str(write_study(tmp_path)), "--out", str(out)]) == 1
    rows = {(r["method"], r["seed"]): r for r in read_rows(out / "runs.csv")}
    assert len(rows) == 4
    assert rows["pso", "7"]["status"] == "failed"
    assert "worker process running it died, also when it ran alone" in (
        out / "summary.md"
    ).read_text()
    assert all(r["status"] == "completed" for k, r in rows.items() if k != ("pso", "7"))


def test_ctrl_c_on_a_study_writes_what_finished_and_exits_130(tmp_path, monkeypatch, capfd):
    _wrap_worker(monkeypatch, _interrupting_after_seed_2)
    out = tmp_path / "out"
    path = write_study(tmp_path, workers=1)
    assert main(["study", str(path), "--out", str(out)]) == 130
    err = capfd.readouterr().err
    assert "interrupted;" in err and "run the same command again to resume" in err
    rows = read_rows(out / "runs.csv")
    assert 1 <= len(rows) < 4  # what finished, and the queued runs were not started
    assert (out / "summary.md").is_file()
    started = [p for p in (out / "runs").iterdir() if (p / "result.json").is_file()]
    assert len(started) < 4


def _signal_self_then_report() -> str:
    import os
    import signal

    import pinograsp.studies as studies

    try:
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C while no run goes on (sending a result)
        for _ in range(10_000):
            pass
    except KeyboardInterrupt:
        return "raised"
    return "recorded" if studies._worker_stopping.is_set() else "lost"


def test_a_local_worker_records_a_signal_between_runs_and_starts_no_more(tmp_path):
    """Outside a run a pool worker must not raise (an exception while it writes a result to the
    pool's pipe leaves it half-written, and the study's shutdown then waits forever): it records
    the signal, and a run it is handed afterwards is refused without writing anything."""
    from concurrent.futures import ProcessPoolExecutor

    import pinograsp.studies as studies
    from pinograsp.studies import expand_runs, load_study_config

    study, base_dir = load_study_config(write_study(tmp_path))
    name, config, _ = expand_runs(study, base_dir)[0]
    out = tmp_path / "runs" / name
    with ProcessPoolExecutor(1, initializer=studies._init_local_worker) as pool:
        assert pool.submit(_signal_self_then_report).result() == "recorded"
        future = pool.submit(studies._run_one, config.model_dump(), str(out), str(tmp_path))
        with pytest.raises(KeyboardInterrupt, match="run not started"):
            future.result()
    assert not out.exists()


def test_study_errors_name_the_key_without_pydantic_dumps(tmp_path, capsys):
    path = write_study(tmp_path, seeds="many")
    assert main(["study", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "invalid study configuration: seeds: Input should be a valid list" in err
    assert "https://" not in err and err.count("\n") == 1
    path = write_study(tmp_path, base={**STUDY["base"], "optimizer": {"max_evaluation": 10}})
    assert main(["study", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "unknown key 'max_evaluation' in 'base.optimizer'" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def _table_rows(text: str, header: str) -> list[list[str]]:
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    out = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        out.append([cell.strip() for cell in line.strip("|").split("|")])
    return out


def test_the_summary_statistics_match_scipy_computed_from_the_rows():
    """Medians, IQRs, median(A - B) and the Wilcoxon p-values of summary.md against numpy and
    scipy on the same rows: a constant p, a flipped sign or a swapped pair would show."""
    from scipy.stats import wilcoxon

    from pinograsp.studies import summary_markdown

    rng = np.random.default_rng(0)
    rows = []
    for seed in range(12):
        base = rng.normal()
        for method, shift in (("hybrid", 0.3), ("pso", 0.0), ("pswarm", 0.01)):
            rows.append({
                "hand": "dlr_hit2", "object": "duck", "method": method, "seed": seed,
                "final_quality": base + shift + 0.05 * rng.normal(), "feasible": True,
                "wall_time_s": 1.0, "status": "completed", "holds": "",
            })
    text = summary_markdown(rows)
    q = {
        m: np.array([r["final_quality"] for r in rows if r["method"] == m])
        for m in ("hybrid", "pso", "pswarm")
    }
    for row in _table_rows(text, "| hand | object | method"):
        method, median, iqr = row[2], row[7], row[8]
        q25, q50, q75 = np.percentile(q[method], [25, 50, 75])
        assert float(median) == pytest.approx(q50, rel=1e-3)
        assert iqr == f"[{q25:.4g}, {q75:.4g}]"
    tests = _table_rows(text, "| hand | object | A | B |")
    assert len(tests) == 3
    for _, _, a, b, pairs, median_diff, p in tests:
        d = q[a] - q[b]  # rows of one method are in seed order
        assert int(pairs) == 12
        assert float(median_diff) == pytest.approx(np.median(d), rel=1e-3)
        assert float(p) == pytest.approx(wilcoxon(d).pvalue, rel=1e-2)
    by_pair = {(a, b): (float(m), float(p)) for _, _, a, b, _, m, p in tests}
    assert by_pair["hybrid", "pso"][0] > 0.2 and by_pair["hybrid", "pso"][1] < 0.01
    assert by_pair["pso", "pswarm"][1] > 0.01  # no real difference there


def test_execution_keys_do_not_make_a_stored_run_differ():
    """threads and workers change how a run is executed, not its results (test_evaluation_pool):
    a stored run is not redone for them, and any other key still counts."""
    from pinograsp.studies import config_changes

    stored = {"seed": 0, "threads": 1, "workers": None, "optimizer": {"method": "cmaes"}}
    assert config_changes(stored, {**stored, "threads": 2, "workers": 1}) == []
    changed = {**stored, "workers": 2, "optimizer": {"method": "pso"}}
    assert config_changes(stored, changed) == ["optimizer.method: 'cmaes' -> 'pso'"]


def test_the_summary_counts_final_grasps_by_contact_groups():
    """One row per (method, contact groups) with its runs, median and best Q, most runs first;
    infeasible and unfinished runs left out."""
    from pinograsp.studies import summary_markdown

    rng = np.random.default_rng(1)
    rows, q = [], {}
    for seed in range(9):
        label = "thumb+index / middle / ring+little" if seed % 3 == 0 else "thumb / index+middle"
        value = (0.28 if seed % 3 == 0 else 0.17) + 0.01 * rng.normal()
        rows.append({
            "hand": "dlr_hit2", "object": "parallelepiped", "method": "cmaes", "seed": seed,
            "final_quality": value, "feasible": True, "wall_time_s": 1.0,
            "status": "completed", "holds": "", "contact_groups": label,
        })
        q.setdefault(label, []).append(value)
    rows.append({**rows[0], "seed": 20, "feasible": False, "final_quality": -3.0})
    rows.append({**rows[0], "seed": 21, "status": "interrupted", "final_quality": 0.5})
    table = _table_rows(summary_markdown(rows), "| hand | object | method | contact groups")
    assert [row[3] for row in table] == ["thumb / index+middle", "thumb+index / middle / ring+little"]
    for row in table:
        values = q[row[3]]
        assert int(row[4]) == len(values)
        assert float(row[5]) == pytest.approx(np.median(values), rel=1e-3)
        assert float(row[6]) == pytest.approx(max(values), rel=1e-3)
    without = [{**r, "contact_groups": ""} for r in rows]
    assert "contact groups" not in summary_markdown(without)


def test_a_record_with_a_zero_normal_keeps_its_row_without_groups(local_study):
    """An edited or damaged result.json whose contact normal is zero: runs.csv still gets the
    row (blank contact_groups), the study does not stop."""
    from pinograsp.record import parse_run_record
    from pinograsp.studies import _row

    _, out = local_study
    path = sorted((out / "runs").iterdir())[0] / "result.json"
    data = json.loads(path.read_text())
    assert _row(parse_run_record(data))["contact_groups"] != ""
    data["final"]["contacts"][0]["normal"] = [0.0, 0.0, 0.0]
    row = _row(parse_run_record(data))
    assert row["contact_groups"] == "" and row["final_quality"] == data["final"]["quality"]


def test_a_runs_kept_grasps_are_counted_in_its_row_and_the_summary(local_study):
    """output.grasps > 1: runs.csv counts a run's kept grasps and those that hold; the summary
    sets the runs whose final grasp holds beside those with any kept grasp that holds."""
    from pinograsp.record import parse_run_record
    from pinograsp.studies import _row, summary_markdown

    _, out = local_study
    path = sorted((out / "runs").iterdir())[0] / "result.json"
    data = json.loads(path.read_text())
    assert (_row(parse_run_record(data))["grasps_kept"], _row(parse_run_record(data))[
        "grasps_holding"]) == ("", "")  # none asked for
    grasp = {k: data["final"][k] for k in data["final"] if k != "plan"}
    data["grasps"] = [{**grasp, "validation": {"holds": h, "directions_held": 6 * h}}
                      for h in (False, True, True)]
    row = _row(parse_run_record(data))
    assert (row["grasps_kept"], row["grasps_holding"]) == (3, 2)
    data["grasps"] = [grasp, grasp]  # not simulated
    row = _row(parse_run_record(data))
    assert (row["grasps_kept"], row["grasps_holding"]) == (2, "")
    base = {"hand": "dlr_hit2", "object": "duck", "method": "cmaes", "final_quality": 0.2,
            "feasible": True, "wall_time_s": 1.0, "status": "completed"}
    rows = [{**base, "seed": 0, "holds": False, "grasps_kept": 4, "grasps_holding": 2},
            {**base, "seed": 1, "holds": True, "grasps_kept": 3, "grasps_holding": 1},
            {**base, "seed": 2, "holds": False, "grasps_kept": 1, "grasps_holding": 0}]
    table = _table_rows(summary_markdown(rows), "| hand | object | method | runs whose final")
    assert table == [["dlr_hit2", "duck", "cmaes", "1/3", "2/3", "3"]]
    assert "runs whose final" not in summary_markdown(
        [{**r, "grasps_kept": "", "grasps_holding": ""} for r in rows])

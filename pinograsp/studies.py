"""Comparison studies: methods x objects x hands x seeds at equal budgets, in parallel, resumable.

``run_study(config, out_dir)`` runs one ``pinograsp run`` per (method, object, hand, seed) into
``out_dir/runs/<hand>__<object>__<method>__seed<seed>/`` and writes ``runs.csv`` (``docs/results.md``'s
columns), ``summary.md`` (median, IQR and success rate per method, paired Wilcoxon signed-rank
tests between methods) and plots. A run whose ``result.json`` says ``completed`` is not redone, so
an interrupted study resumes where it stopped. A run that fails with a pinograsp error (no feasible
seed grasp for that object and hand, a mesh that does not load) is recorded as a ``failed`` row
with its message in ``result.json`` and in ``summary.md``, and the study goes on; failed runs are
not redone on resume unless asked (``retry_failed``), since under a fixed seed they fail again. Runs go to worker processes (``executor: {kind:
local}``, a ``ProcessPoolExecutor``) or to a Dask cluster (``{kind: dask, address: ...}``; a
``LocalCluster`` when no address is given; needs ``pip install 'pinograsp[dask]'``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from itertools import combinations
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import Field, ValidationError

from .best_known import NEAR_BEST_GAP
from .config import (
    ConfigSection,
    RunConfig,
    check_keys,
    read_yaml,
    set_override,
    validate_run_config,
    validation_problems,
)
from .contact_groups import GROUP_ANGLE_DEG, groups_label
from .errors import ConfigError, PinograspError
from .files import write_text_atomic
from .record import RunRecord, parse_run_record, read_run_record, write_run_record

RUNS_COLUMNS = [
    "method",
    "object",
    "hand",
    "seed",
    "final_quality",
    "final_epsilon",
    "final_condition_number",
    "feasible",
    "evaluations",
    "wall_time_s",
    "status",
    "holds",
    "directions_held",
    "gap_to_best",
    "contact_groups",
    "grasps_kept",
    "grasps_holding",
]


class ExecutorConfig(ConfigSection):
    kind: Literal["local", "dask"] = "local"
    address: str | None = None


class StudyConfig(ConfigSection):
    """A study: ``base`` (a run configuration, inline or a path) and the axes to sweep."""

    name: str = "study"
    base: dict[str, Any] | str = Field(default_factory=dict)
    methods: list[str] = ["pso"]
    objects: list[str | dict[str, Any]] = ["parallelepiped"]
    hands: list[str | dict[str, Any]] = ["dlr_hit2"]
    seeds: list[int] = [0, 1, 2]
    workers: int = Field(2, ge=1)
    executor: ExecutorConfig = ExecutorConfig()


def _label(spec: str | dict) -> str:
    if isinstance(spec, str):
        return spec
    if spec.get("name"):
        return str(spec["name"])
    return Path(str(spec.get("path") or spec.get("metadata"))).stem


def load_study_config(
    path: str | Path, overrides: list[str] | None = None
) -> tuple[StudyConfig, Path]:
    data = read_yaml(path)
    for assignment in overrides or []:
        set_override(data, assignment)
    check_keys(data, StudyConfig, top="the study configuration")
    if isinstance(data.get("base"), dict):
        check_keys(data["base"], RunConfig, "base", top="the study configuration")
    try:
        config = StudyConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError("invalid study configuration: " + validation_problems(exc)) from exc
    return config, Path(path).resolve().parent


def expand_runs(study: StudyConfig, base_dir: Path) -> list[tuple[str, RunConfig, str]]:
    """Every (run directory name, run configuration, method) of the study, validated up front."""
    base = study.base
    if isinstance(base, str):
        path = base_dir / base
        base = read_yaml(path)
        base_dir = path.parent
        check_keys(base, RunConfig, top=f"the study's base configuration {path}")
    runs = []
    for hand in study.hands:
        for obj in study.objects:
            for method in study.methods:
                for seed in study.seeds:
                    data = json.loads(json.dumps(base))  # a deep copy
                    data["hand"] = {"name": hand} if isinstance(hand, str) else dict(hand)
                    data["object"] = {"name": obj} if isinstance(obj, str) else dict(obj)
                    data.setdefault("optimizer", {})["method"] = method
                    data["seed"] = seed
                    data["name"] = f"{_label(hand)}__{_label(obj)}__{method}__seed{seed}"
                    try:
                        config = validate_run_config(data)
                    except ConfigError as exc:
                        raise ConfigError(f"study run {data['name']}: {exc}") from exc
                    runs.append((data["name"], config, method))
    return runs


def _flat(data: Any, prefix: str = "") -> dict:
    if isinstance(data, dict):
        out: dict = {}
        for k, v in data.items():
            out.update(_flat(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: data}


#: configuration keys that say how a run is executed, not what it computes (its results do not
#: depend on them: ``tests/test_evaluation_pool.py``), so a stored run is not redone for them
EXECUTION_KEYS = frozenset({"threads", "workers"})


def config_changes(stored: dict, current: dict, most: int = 3) -> list[str]:
    """``key: old -> new`` for the keys where two resolved run configurations differ (beyond
    :data:`EXECUTION_KEYS`)."""
    a, b = _flat(stored), _flat(current)
    keys = sorted(
        k for k in set(a) | set(b) if a.get(k) != b.get(k) and k not in EXECUTION_KEYS
    )
    return [f"{k}: {a.get(k)!r} -> {b.get(k)!r}" for k in keys[:most]] + (
        [f"... {len(keys) - most} more"] if len(keys) > most else []
    )


def _stored_changes(out: Path, config: RunConfig) -> list[str] | None:
    """How the run stored in ``out`` was configured differently (None: unknown, [] : same)."""
    try:
        stored = validate_run_config(read_yaml(out / "config.yaml")).model_dump()
    except PinograspError:
        return None
    return config_changes(stored, config.model_dump())


def _notice(text: str) -> None:
    print(f"pinograsp study: {text}", file=sys.stderr, flush=True)


def _run_one(config_dict: dict, out_dir: str, base_dir: str, retry_failed: bool = False) -> dict:
    """Worker: one run (skipped when already completed with the same configuration, or failed
    and not retried); its row. A stored run of another configuration is rerun, saying so; a run
    record that cannot be read is redone, saying so."""
    from .experiments import run
    from .interrupts import requested, signals_as_interrupts
    from .record import RunRecordError
    from .seed import NoFeasibleGraspError

    out = Path(out_dir)
    result_path = out / "result.json"
    config = validate_run_config(config_dict)
    if config.workers is None:  # the study already runs runs side by side, one a core
        config = config.model_copy(update={"workers": 1})
    if result_path.is_file():
        try:
            record = read_run_record(result_path)
        except RunRecordError as exc:  # truncated or foreign: the run is redone
            _notice(f"{config.name}: redoing it, its result.json is unusable ({exc})")
            record = None
        if record is not None and (
            record.status == "completed" or (record.status == "failed" and not retry_failed)
        ):
            changes = _stored_changes(out, config)
            if changes == []:
                return _row(record, config_dict)
            why = "its config.yaml is missing or invalid" if changes is None else (
                "it was run with another configuration (" + "; ".join(changes) + ")"
            )
            _notice(f"{config.name}: rerunning it: {why}")
    start = time.perf_counter()
    try:
        with signals_as_interrupts():  # a worker's SIGTERM ends its run as Ctrl-C does
            try:
                if _worker_stopping is not None and _worker_stopping.is_set():
                    raise KeyboardInterrupt("the study is being interrupted: run not started")
                outcome = run(config, out, Path(base_dir), overwrite=True)
            finally:
                if _worker_stopping is not None and requested():
                    _worker_stopping.set()
    except NoFeasibleGraspError:  # run() has recorded it, with the seed search's evaluations
        return _row(read_run_record(result_path), config_dict)
    except PinograspError as exc:  # before run() had a record to write (a mesh, a hand)
        record = {
            "name": config.name,
            "hand": _label(config_dict["hand"]),
            "object": {"name": _label(config_dict["object"])},
            "seed": config.seed,
            "method": config.optimizer.method,
            "status": "failed",
            "stage": "setup",
            "error": f"{type(exc).__name__}: {exc}",
            "evaluations": 0,
            "wall_time_s": time.perf_counter() - start,
        }
        out.mkdir(parents=True, exist_ok=True)
        write_text_atomic(
            out / "config.yaml", yaml.safe_dump(config.model_dump(), sort_keys=False)
        )
        return _row(parse_run_record(write_run_record(result_path, record)))
    return _row(outcome.record, config_dict)


def _row(record: RunRecord, config_dict: dict | None = None) -> dict:
    """The runs.csv row of a run record (NaN qualities for a failed run); with the run's
    configuration (a complete ``RunConfig.model_dump()``), its gap to the best-known grasp
    (:mod:`pinograsp.best_known`; blank where there is no reference for its scoring)."""
    row = {
        "method": record.method,
        "object": record.object.name,
        "hand": record.hand,
        "seed": record.seed,
        "final_quality": math.nan,
        "final_epsilon": math.nan,
        "final_condition_number": math.nan,
        "feasible": False,
        "evaluations": record.evaluations,
        "wall_time_s": record.wall_time_s,
        "status": record.status,
        "error": record.error or "",
        "holds": "",
        "directions_held": "",
    }
    validation = record.validation
    if isinstance(validation, dict) and "holds" in validation:
        row.update(holds=bool(validation["holds"]), directions_held=validation["directions_held"])
    final = record.final
    if final is not None:
        row.update(
            final_quality=final.quality,
            final_epsilon=final.epsilon,
            final_condition_number=final.condition,
            feasible=final.feasible,
        )
    row["contact_groups"] = ""
    if final is not None and final.contacts:
        try:
            row["contact_groups"] = groups_label(final.contact_groups)
        except ValueError:  # a record with a zero or non-finite normal: no groups, the row stays
            pass
    row.update(grasps_kept="", grasps_holding="")
    if record.grasps is not None:  # output.grasps > 1
        row["grasps_kept"] = len(record.grasps)
        held = [g.validation for g in record.grasps if getattr(g, "validation", None)]
        if held:
            row["grasps_holding"] = sum(bool(v.get("holds")) for v in held)
    row["gap_to_best"] = ""
    if config_dict is not None and final is not None and final.feasible:
        from .best_known import gap_to_best

        gap = gap_to_best(config_dict, final.quality)
        row["gap_to_best"] = "" if math.isnan(gap) else gap
    return row


def _executor(study: StudyConfig):
    if study.executor.kind == "local":
        return ProcessPoolExecutor(max_workers=study.workers), None
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:
        raise ConfigError(
            "executor kind 'dask' needs dask.distributed: pip install 'pinograsp[dask]'"
        ) from exc
    if study.executor.address:
        client = Client(study.executor.address)
        return client, None
    cluster = LocalCluster(n_workers=study.workers, threads_per_worker=1, processes=True)
    return Client(cluster), cluster


def run_study(
    study: StudyConfig,
    out_dir: str | Path,
    base_dir: Path | None = None,
    retry_failed: bool = False,
) -> list[dict]:
    """Run (or resume) a study and write runs.csv, summary.md and the plots.

    Returns one row per run (``RUNS_COLUMNS`` plus ``error``, the message of a failed run).
    """
    from .files import write_text_atomic

    base_dir = base_dir or Path.cwd()
    out_dir = Path(out_dir)
    (out_dir / "runs").mkdir(parents=True, exist_ok=True)
    write_text_atomic(out_dir / "study.yaml", yaml.safe_dump(study.model_dump(), sort_keys=False))
    runs = expand_runs(study, base_dir)
    jobs = [
        (cfg.model_dump(), str(out_dir / "runs" / name), str(base_dir), retry_failed)
        for name, cfg, _ in runs
    ]
    try:
        if study.executor.kind == "local":
            rows = _run_local(study, jobs)
        else:
            rows = _run_dask(study, jobs)
    except StudyInterrupted as stop:  # runs.csv and summary.md for what finished
        done = [r for r in stop.rows if r is not None]
        write_runs_csv(out_dir / "runs.csv", done)
        write_text_atomic(out_dir / "summary.md", summary_markdown(done))
        stop.rows = done
        raise
    write_runs_csv(out_dir / "runs.csv", rows)
    write_text_atomic(out_dir / "summary.md", summary_markdown(rows))
    save_study_plots(out_dir, rows)
    return rows


class StudyInterrupted(PinograspError):
    """Ctrl-C or SIGTERM stopped a study; ``rows`` are the runs that finished."""

    def __init__(self, rows: list):
        self.rows = rows
        super().__init__("study interrupted")


def _dead_worker_row(job: tuple) -> dict:
    config = validate_run_config(job[0])
    return {
        "method": config.optimizer.method,
        "object": _label(job[0]["object"]),
        "hand": _label(job[0]["hand"]),
        "seed": config.seed,
        "final_quality": math.nan,
        "final_epsilon": math.nan,
        "final_condition_number": math.nan,
        "feasible": False,
        "evaluations": 0,
        "wall_time_s": 0.0,
        "status": "failed",
        "error": "the worker process running it died, also when it ran alone (killed by the "
        "out-of-memory killer or a signal?)",
        "holds": "",
        "directions_held": "",
        "grasps_kept": "",
        "grasps_holding": "",
    }


_POLL_S = 0.2  # how often the study's process looks for Ctrl-C while its workers run


def _pool_pass(jobs: list, indices: list[int], workers: int, rows: list) -> list[int]:
    """Run ``indices`` of ``jobs`` in a fresh pool, filling ``rows``; the indices whose future
    the pool's breaking took along (a dead worker breaks the whole pool).

    Ctrl-C and SIGTERM are recorded, not raised, while the pool runs (an exception inside the
    executor's waiting could leave its pipes half-written and its shutdown hanging): the loop
    polls for them, then cancels the queued runs, signals the running ones (they record
    ``interrupted``), waits for them and raises :class:`StudyInterrupted`.
    """
    import os
    import signal
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    from .interrupts import requested, signals_as_requests

    broken = []
    with signals_as_requests():
        pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_local_worker)
        try:
            futures = {pool.submit(_run_one, *jobs[i]): i for i in indices}
            pending = set(futures)
            while pending and not requested():
                done, pending = wait(pending, timeout=_POLL_S, return_when=FIRST_COMPLETED)
                for future in done:
                    i = futures[future]
                    try:
                        rows[i] = future.result()
                    except BrokenProcessPool:
                        broken.append(i)
                    except Exception as exc:  # a bug in a worker: a failed row, the study goes on
                        rows[i] = {
                            **_dead_worker_row(jobs[i]), "error": f"{type(exc).__name__}: {exc}"
                        }
            if not requested():
                return broken
            for future in futures:
                future.cancel()  # the queued ones
            # the running ones: interrupted, they record what they have (pool._processes is
            # the executor's own table of its worker processes)
            for process in list((getattr(pool, "_processes", None) or {}).values()):
                try:
                    os.kill(process.pid, signal.SIGINT)
                except (ProcessLookupError, OSError):
                    pass
            pool.shutdown(wait=True, cancel_futures=True)
            for future, i in futures.items():
                if future.done() and not future.cancelled() and future.exception() is None:
                    rows[i] = future.result()
            raise StudyInterrupted(rows)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


_worker_stopping = None  # in a local pool's worker: set once the study is being interrupted


def _init_local_worker() -> None:
    """A local pool's worker records SIGINT and SIGTERM outside a run instead of raising them (an
    exception while it sends a result back would corrupt the pool's pipe); a run it starts after
    one is refused, and a run interrupted stops the worker's later runs too."""
    import signal
    import threading

    global _worker_stopping
    _worker_stopping = threading.Event()
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda signum, frame: _worker_stopping.set())


def _run_local(study: StudyConfig, jobs: list) -> list:
    """The jobs in worker processes. A dead worker breaks the pool; the runs it took along are
    then run again one at a time, each in its own worker, and the one whose worker dies again
    becomes a failed row (the study goes on). Ctrl-C cancels the queued runs, interrupts the
    running ones (they record ``interrupted``) and raises :class:`StudyInterrupted`."""
    rows: list = [None] * len(jobs)
    broken = _pool_pass(jobs, list(range(len(jobs))), study.workers, rows)
    for i in broken:
        if _pool_pass(jobs, [i], 1, rows):
            rows[i] = _dead_worker_row(jobs[i])
    return rows


def _run_dask(study: StudyConfig, jobs: list) -> list:
    executor, cluster = _executor(study)
    try:
        futures = [executor.submit(_run_one, *job, pure=False) for job in jobs]
        try:
            rows = executor.gather(futures)
        except KeyboardInterrupt:
            done = [f.result() if f.status == "finished" else None for f in futures]
            executor.cancel(futures)
            raise StudyInterrupted(done) from None
        executor.close()
        return rows
    finally:
        if cluster is not None:
            cluster.close()


def validate_study(out_dir: Path, base_dir: Path | None = None) -> list[dict]:
    """Validate every finished run of a study directory that has no validation yet; rewrite
    runs.csv and summary.md with the simulated success. Returns the rows."""
    from .files import write_text_atomic
    from .validation import RunRecordError, validate_run_dir

    out_dir = Path(out_dir)
    runs_dir = out_dir / "runs"
    if not runs_dir.is_dir():
        raise RunRecordError(f"{out_dir} has no runs/ directory: not a pinograsp study")
    rows = []
    for run_dir in sorted(p for p in runs_dir.iterdir() if (p / "result.json").is_file()):
        record = read_run_record(run_dir)
        if record.final is not None and record.validation is None:
            validate_run_dir(run_dir, base_dir)  # writes the record's validation entry
            record = read_run_record(run_dir)
        try:
            stored = validate_run_config(read_yaml(run_dir / "config.yaml")).model_dump()
        except (PinograspError, OSError):  # no gap for a run without a readable config
            stored = None
        rows.append(_row(record, stored))
    write_runs_csv(out_dir / "runs.csv", rows)
    write_text_atomic(out_dir / "summary.md", summary_markdown(rows))
    return rows


def write_runs_csv(path: Path, rows: list[dict]) -> None:
    from .files import write_text_atomic

    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=RUNS_COLUMNS, extrasaction="ignore")
    writer.writeheader()
    for row in sorted(rows, key=lambda r: (r["hand"], r["object"], r["method"], r["seed"])):
        writer.writerow(row)
    write_text_atomic(path, buf.getvalue())


def summary_markdown(rows: list[dict]) -> str:
    """Median, IQR and success rate per (hand, object, method); paired Wilcoxon tests.

    Qualities are taken over the runs that finished (``status`` ``completed``); ``success`` is the
    share of all runs whose final grasp is feasible, so a failed run counts against it. Failed
    runs are listed with their messages at the end.
    """
    from scipy.stats import wilcoxon

    def finished(r: dict) -> bool:
        return r.get("status", "completed") == "completed" and np.isfinite(r["final_quality"])

    out = [
        "# Study summary",
        "",
        "| hand | object | method | runs | failed | success | holds (sim) | median Q | IQR Q "
        "| median wall time [s] | within 5 % of best known |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["hand"], r["object"], r["method"]), []).append(r)
    for (hand, obj, method), rs in sorted(groups.items()):
        q = np.array([r["final_quality"] for r in rs if finished(r)])
        failed = sum(not finished(r) for r in rs)
        ok = np.mean([bool(r["feasible"]) for r in rs])
        if len(q):
            q25, q50, q75 = np.percentile(q, [25, 50, 75])
            median, iqr = f"{q50:.4g}", f"[{q25:.4g}, {q75:.4g}]"
        else:
            median = iqr = "n/a"
        wall = np.median([r["wall_time_s"] for r in rs])
        validated = [r for r in rs if r.get("holds", "") != ""]
        holds = f"{sum(bool(r['holds']) for r in validated)}/{len(rs)}" if validated else "n/a"
        gaps = [r.get("gap_to_best", "") for r in rs]
        if any(g != "" for g in gaps):  # a failed or infeasible run counts against it
            near = f"{sum(g != '' and float(g) <= NEAR_BEST_GAP for g in gaps)}/{len(rs)}"
        else:
            near = "n/a"
        out.append(
            f"| {hand} | {obj} | {method} | {len(rs)} | {failed} | {ok:.0%} | {holds} | {median} "
            f"| {iqr} | {wall:.1f} | {near} |"
        )
    kept = [r for r in rows if r.get("grasps_holding", "") != ""]
    if kept:  # output.grasps > 1, validated
        out += ["", "| hand | object | method | runs whose final grasp holds | runs with a kept "
                "grasp that holds | median grasps kept |", "|---|---|---|---|---|---|"]
        for (hand, obj, method), rs in sorted(groups.items()):
            ks = [r for r in rs if r.get("grasps_holding", "") != ""]
            if not ks:
                continue
            final_holds = sum(bool(r["holds"]) for r in rs if r.get("holds", "") != "")
            any_holds = sum(int(r["grasps_holding"]) > 0 for r in ks)
            median_kept = np.median([int(r["grasps_kept"]) for r in ks])
            out.append(f"| {hand} | {obj} | {method} | {final_holds}/{len(rs)} | "
                       f"{any_holds}/{len(rs)} | {median_kept:g} |")
    out += [
        "",
        "holds (sim): final grasps that hold in all six directions of the MuJoCo validation, of",
        "all runs (a failed or unvalidated run counts against it). within 5 % of best known: runs",
        "whose final Q is at least 95 % of the best feasible grasp known for the same scoring",
        "(`docs/best_known.md`; n/a: no reference for it).",
        "",
        "Paired Wilcoxon signed-rank tests on the final quality (pairs: same hand, object, seed,",
        "both runs finished):",
        "",
        "| hand | object | A | B | pairs | median(A - B) | p |",
        "|---|---|---|---|---|---|---|",
    ]
    methods = sorted({r["method"] for r in rows})
    for hand, obj in sorted({(r["hand"], r["object"]) for r in rows}):
        for a, b in combinations(methods, 2):
            qa, qb = (
                {
                    r["seed"]: r["final_quality"]
                    for r in rows
                    if (r["hand"], r["object"], r["method"]) == (hand, obj, m) and finished(r)
                }
                for m in (a, b)
            )
            seeds = sorted(set(qa) & set(qb))
            d = np.array([qa[s] - qb[s] for s in seeds])
            if len(d) < 2 or np.all(d == 0):
                p = "n/a"
            else:
                p = f"{wilcoxon(d).pvalue:.3g}"
            med = f"{np.median(d):.4g}" if len(d) else "n/a"
            out.append(f"| {hand} | {obj} | {a} | {b} | {len(d)} | {med} | {p} |")
    out += _groups_section(rows, finished)
    failures = [r for r in rows if not finished(r)]
    if failures:
        out += ["", "Runs that did not finish:", ""]
        for r in sorted(failures, key=lambda r: (r["hand"], r["object"], r["method"], r["seed"])):
            message = r.get("error") or r.get("status", "")
            out.append(
                f"- {r['hand']} / {r['object']} / {r['method']} / seed {r['seed']} "
                f"({r.get('status', '?')}): {message}"
            )
    return "\n".join(out) + "\n"


def _groups_section(rows: list[dict], finished) -> list[str]:
    """summary.md's table of the finished feasible runs by their final grasp's contact groups:
    per (hand, object, method, groups) the runs and their median Q, most runs first."""
    groups: dict[tuple, list[float]] = {}
    for r in rows:
        label = r.get("contact_groups", "")
        if label and finished(r) and bool(r["feasible"]):
            key = (r["hand"], r["object"], r["method"], label)
            groups.setdefault(key, []).append(float(r["final_quality"]))
    if not groups:
        return []
    out = [
        "",
        "Final grasps by contact groups (fingers whose contact normals are within "
        f"{GROUP_ANGLE_DEG:g}°",
        "of each other press on the same side; feasible finished runs; `docs/best_known.md`):",
        "",
        "| hand | object | method | contact groups | runs | median Q | best Q |",
        "|---|---|---|---|---|---|---|",
    ]
    order = sorted(groups.items(), key=lambda kv: (kv[0][:3], -len(kv[1]), -max(kv[1]), kv[0][3]))
    for (hand, obj, method, label), q in order:
        out.append(
            f"| {hand} | {obj} | {method} | {label} | {len(q)} | {np.median(q):.4g} "
            f"| {max(q):.4g} |"
        )
    return out


def save_study_plots(out_dir: Path, rows: list[dict]) -> None:
    """final_quality.png (per method), convergence_evaluations.png and convergence_time.png."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = sorted({(r["hand"], r["object"]) for r in rows})
    methods = sorted({r["method"] for r in rows})
    fig, axes = plt.subplots(1, len(keys), figsize=(4 * len(keys), 4), squeeze=False)
    for ax, (hand, obj) in zip(axes[0], keys, strict=True):
        data = [
            [
                r["final_quality"]
                for r in rows
                if (r["hand"], r["object"], r["method"]) == (hand, obj, m)
                and np.isfinite(r["final_quality"])
            ]
            for m in methods
        ]
        ax.boxplot(data)
        ax.set_xticks(range(1, len(methods) + 1), methods)
        ax.set_title(f"{hand} / {obj}", fontsize=9)
        ax.set_ylabel("final quality Q")
    fig.tight_layout()
    fig.savefig(out_dir / "final_quality.png", dpi=90)
    plt.close(fig)
    for column, fname, label in (
        (0, "convergence_evaluations.png", "evaluations"),
        (1, "convergence_time.png", "wall time [s]"),
    ):
        fig, axes = plt.subplots(1, len(keys), figsize=(5 * len(keys), 4), squeeze=False)
        for ax, (hand, obj) in zip(axes[0], keys, strict=True):
            for m in methods:
                curves = []
                for r in rows:
                    if (r["hand"], r["object"], r["method"]) != (hand, obj, m):
                        continue
                    name = f"{hand}__{obj}__{m}__seed{r['seed']}"
                    path = out_dir / "runs" / name / "history.csv"
                    if path.is_file():
                        curves.append(np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2))
                if not curves:
                    continue
                top = max(c[-1, column] for c in curves)
                grid = np.linspace(0, top, 200)
                values = np.array(
                    [np.interp(grid, c[:, column], c[:, 2], left=np.nan) for c in curves]
                )
                with warnings.catch_warnings():  # before a run's first point: all NaN
                    warnings.simplefilter("ignore", RuntimeWarning)
                    med = np.nanmedian(values, axis=0)
                    lo, hi = (
                        np.nanpercentile(values, 25, axis=0),
                        np.nanpercentile(values, 75, axis=0),
                    )
                ax.plot(grid, med, label=m)
                ax.fill_between(grid, lo, hi, alpha=0.25)
            ax.set_xlabel(label)
            ax.set_ylabel("best quality Q (median, IQR)")
            ax.set_title(f"{hand} / {obj}", fontsize=9)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out_dir / fname, dpi=90)
        plt.close(fig)

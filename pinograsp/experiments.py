"""Runs: a validated configuration -> hand, object, chart, evaluator -> optimisation -> files.

``run(config, out_dir)`` writes (``docs/results.md``): ``config.yaml`` (fully resolved),
``result.json``, ``history.csv``, ``grasp_initial.png``, ``grasp_final.png`` and
``convergence.png``. Every file is written atomically (a temporary file, then a rename), the
history is checkpointed while the swarm runs, and Ctrl-C stops the run cleanly with everything
computed so far on disk (status ``interrupted``).
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import numpy as np
import yaml

from .archive import DistinctArchive, distinct
from .config import RunConfig
from .errors import OutputDirError
from .evaluation import EvaluationResult, GraspEvaluator
from .files import write_json_atomic, write_text_atomic
from .further_grasps import FurtherGrasps, searched_grasps
from .methods import BoxProblem, run_method
from .optimizers import OptimizationResult
from .record import RunRecord, RunRecordError, parse_run_record, read_run_record, write_run_record
from .seed import (
    FIT_SETTINGS,
    HAND_FREE_SETTINGS,
    NoFeasibleGraspError,
    SeedResult,
    find_seed_grasp,
)
from .setup import RunSetup, build_setup

_VERSIONED = ("pinograsp", "pin", "coal", "casadi", "numpy", "scipy", "trimesh")


def _finite_or_none(value: float) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def library_versions() -> dict[str, str]:
    out = {}
    for name in _VERSIONED:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def grasp_record(setup: RunSetup, result: EvaluationResult) -> dict:
    """The ``initial`` / ``final`` entry of result.json for one evaluated grasp."""
    return {
        "quality": float(result.quality),
        "objective_value": _finite_or_none(result.objective),
        "epsilon": float(result.epsilon),
        "condition_number": _finite_or_none(result.condition_number),
        "feasible": bool(result.feasible),
        "palm_pose": {
            "position": result.palm.position.tolist(),
            "quaternion_xyzw": result.palm.quaternion_xyzw.tolist(),
        },
        "joint_positions": setup.hand.joint_positions(result.q),
        "contacts": [
            {"finger": c.finger, "point": c.point.tolist(), "normal": c.normal.tolist()}
            for c in result.contacts
        ],
        "violations": [
            {"kind": v.kind, "where": v.where, "size": float(v.size)} for v in result.violations
        ],
        **({"x": [float(v) for v in result.x]} if result.x is not None else {}),
    }


# ---------------------------------------------------------------------- running
@dataclass
class RunOutcome:
    """What :func:`run` did: its status, where, and the result.json mapping it wrote."""

    status: str
    out_dir: Path
    result: dict
    #: a signal stopped the figures or exports (result.json is complete; ``show`` redraws)
    outputs_interrupted: bool = False

    @property
    def record(self) -> RunRecord:
        return parse_run_record(self.result, str(self.out_dir / "result.json"))


def _history_csv(history) -> str:
    lines = ["evaluations,wall_time_s,best_quality"]
    lines += [f"{h.evaluations},{h.wall_time_s:.6f},{h.best_quality:.12g}" for h in history]
    return "\n".join(lines) + "\n"


#: the files a run writes into its directory (``docs/results.md``)
RUN_FILES = (
    "config.yaml",
    "result.json",
    "history.csv",
    "validation.json",
    "grasps.json",
    "grasp_initial.png",
    "grasp_final.png",
    "convergence.png",
    "grasp_final.glb",
    "grasp_final.obj",
)


def check_out_dir(out_dir: Path, overwrite: bool = False) -> None:
    """Refuse an output directory that cannot be written, or that holds another run (unless
    ``overwrite``), before anything is computed or written.

    Raises:
        OutputDirError: naming the problem and the option that solves it.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise OutputDirError(f"--out {out_dir} is a file, not a directory")
    existing = out_dir if out_dir.exists() else next(p for p in out_dir.parents if p.exists())
    if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
        raise OutputDirError(f"cannot write into {existing} (for --out {out_dir}): permission denied")
    held = [name for name in RUN_FILES if (out_dir / name).exists()]
    if held and not overwrite:
        what = "a run"
        try:
            r = read_run_record(out_dir)
            what = f"a run of {r.hand} on {r.object.name} (status {r.status}, {r.evaluations} evaluations)"
        except RunRecordError:
            pass
        raise OutputDirError(
            f"{out_dir} already holds {what}; pass --overwrite to replace it, or choose "
            "another --out"
        )


def _remove_run_files(out_dir: Path) -> None:
    for name in RUN_FILES:
        (out_dir / name).unlink(missing_ok=True)


@dataclass
class _Latest:
    """The search's last snapshot (for a Ctrl-C that escapes a method)."""

    result: OptimizationResult | None = None


def run(
    config: RunConfig, out_dir: Path, base_dir: Path | None = None, overwrite: bool = False
) -> RunOutcome:
    """Run one configuration and write its results into ``out_dir``.

    Nothing is written before the setup (hand, object, chart, evaluator) succeeds; a directory
    holding another run is refused unless ``overwrite`` (then its run files are replaced). Ctrl-C
    or SIGTERM (under :func:`pinograsp.interrupts.signals_as_interrupts`) in any stage ends the run
    with status ``interrupted`` and the best grasp so far in result.json (``docs/robustness.md``).
    """
    out_dir = Path(out_dir)
    check_out_dir(out_dir, overwrite)
    start = time.perf_counter()
    helpers = _start_helpers(config, base_dir)  # they set up while this process does
    setup = build_setup(config, base_dir)
    given = _given_start(config, setup, base_dir)  # a bad start file is refused before any write
    ev = setup.evaluator
    ev.attach_helpers(helpers)
    try:
        return _run_stages(config, setup, out_dir, overwrite, start, given)
    finally:
        ev.detach_helpers()


def _start_helpers(config: RunConfig, base_dir: Path | None) -> list:
    """The helper processes of a run with ``workers`` > 1 (:mod:`pinograsp.evaluation_pool`)."""
    from .evaluation_pool import default_workers, helpers_for

    workers = config.workers or default_workers()
    if workers <= 1:
        return []
    return helpers_for(workers, config.model_dump(), str(base_dir or Path.cwd()))


def _given_start(config: RunConfig, setup, base_dir: Path | None) -> np.ndarray | None:
    """``seed_grasp.method: given``: the start's candidate vector, checked; else None."""
    if config.seed_grasp.method != "given":
        return None
    from .setup import resolve_path
    from .start_grasp import start_vector

    path = resolve_path(base_dir or Path.cwd(), config.seed_grasp.start)
    return start_vector(setup, path, config.seed_grasp.start_grasp)


def _run_stages(
    config: RunConfig,
    setup,
    out_dir: Path,
    overwrite: bool,
    start: float,
    given: np.ndarray | None = None,
) -> RunOutcome:
    """The stages of :func:`run` after the setup (seed grasp, search, final grasp, outputs)."""
    ev = setup.evaluator
    stage_start = {"setup": start, "seed_grasp": time.perf_counter()}
    rng = np.random.default_rng(config.seed)
    base_record = {
        "name": config.name,
        "hand": setup.hand.name,
        "object": {
            "name": setup.object.name,
            "faces": int(len(setup.object.faces)),
            "scale": setup.object.scale,
            "torque_scale": ev.torque_scale,
            "repairs": list(setup.object.repairs),
        },
        "chart": config.chart.kind if config.chart.kind != "auto" else f"auto:{setup.chart.kind}",
        "objective": {
            "kind": config.objective.kind,
            "rho_weight": config.objective.rho_weight,
            "isotropy_weight": config.objective.isotropy_weight,
            "mu": config.contact.mu,
            "num_edges": config.contact.num_edges,
            "terms": ev.objective.term_weights,
        },
        "contact": ev.contact_model.describe(),
        "seed": config.seed,
        "method": config.optimizer.method,
        "versions": library_versions(),
    }
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        if overwrite:
            _remove_run_files(out_dir)
        write_text_atomic(
            out_dir / "config.yaml", yaml.safe_dump(config.model_dump(), sort_keys=False)
        )
        try:
            if given is not None:
                seed = SeedResult(given, ev.evaluate(given), 1, 0)
            else:
                seed = find_seed_grasp(
                    ev,
                    rng,
                    max_poses=config.seed_grasp.max_poses,
                    method=config.seed_grasp.method,
                    samples_per_pose=config.seed_grasp.samples_per_pose,
                    combinations_per_pose=config.seed_grasp.combinations_per_pose,
                    census_poses=config.seed_grasp.census_poses,
                    contact_sets=config.seed_grasp.contact_sets,
                    assignments=config.seed_grasp.assignments,
                    hand_free_evaluations=config.seed_grasp.hand_free_evaluations,
                    fit_evaluations=config.seed_grasp.fit_evaluations,
                    repairable_violation=config.seed_grasp.repairable_violation,
                    alternatives=config.seed_grasp.alternatives,
                    hand_free={
                        key: getattr(config.seed_grasp, f"hand_free_{key}")
                        for key in HAND_FREE_SETTINGS
                    },
                    fit={key: getattr(config.seed_grasp, f"fit_{key}") for key in FIT_SETTINGS},
                    near_feasible=config.seed_grasp.near_feasible,
                    near_valid=config.seed_grasp.near_valid,
                    rival=config.seed_grasp.rival,
                    rival_sets=config.seed_grasp.rival_sets,
                    draws=config.seed_grasp.draws,
                    max_palm_offset=(
                        config.optimizer.palm_offset_range
                        if config.optimizer.palm_coordinates == "grasp_centre"
                        else None
                    ),
                )
        except KeyboardInterrupt:
            record = {
                **base_record,
                "status": "interrupted",
                "stage": "seed_grasp",
                "wall_time_s": time.perf_counter() - start,
            }
            record = write_run_record(out_dir / "result.json", record)
            return RunOutcome("interrupted", out_dir, record)
        except NoFeasibleGraspError as exc:  # recorded, then raised to the caller
            record = {
                **base_record,
                "status": "failed",
                "stage": "seed_grasp",
                "error": str(exc),
                "evaluations": exc.evaluations,
                "wall_time_s": time.perf_counter() - start,
            }
            record = write_run_record(out_dir / "result.json", record)
            raise

        stage_start["search"] = time.perf_counter()
        last_checkpoint = [0.0]
        latest = _Latest()

        def checkpoint(partial: OptimizationResult) -> None:
            latest.result = partial
            now = time.perf_counter()
            if now - last_checkpoint[0] > 2.0:  # at most every two seconds
                write_text_atomic(out_dir / "history.csv", _history_csv(partial.history))
                last_checkpoint[0] = now

        # the best distinct feasible grasps of the whole search, for the final validation
        archive = DistinctArchive(
            ev.lower, ev.upper, max(config.validation.candidates, config.output.grasps)
        )

        def objective(X: np.ndarray) -> np.ndarray:
            batch = ev.evaluate_batch(X)
            archive.update(X, batch.quality, batch.feasible)
            return batch.quality

        problem = BoxProblem(
            ev.lower,
            ev.upper,
            objective,
            budget=config.optimizer.max_evaluations,
            seeds=seed.seeds(),
            rival=seed.rival,
            label=config.name,
            on_iteration=checkpoint,
            evaluator=ev,
            start_time=start,
        )
        try:
            result = run_method(problem, config.optimizer, rng)
        except KeyboardInterrupt:  # outside a method's own handling: its last snapshot
            result = latest.result or _seed_only(seed, start)
            result.status = "interrupted"
        status, stage = result.status, None
        stage_start["final"] = time.perf_counter()
        final, validation, plan, ranked, further = seed.result, None, None, None, None
        try:
            evaluated = ev.evaluate(result.x)
            if evaluated.quality >= seed.result.quality:  # always, with an elitist swarm
                final = evaluated
            if seed.fallback is not None and not final.feasible:  # census, contacts_first
                fallback = ev.evaluate(seed.fallback)
                if fallback.quality > final.quality:
                    final = fallback
            if status == "completed":  # an interrupted search is not planned or simulated
                final, validation, plan = validate_final(setup, result, final, archive)
        except KeyboardInterrupt:  # during the final evaluation, plan or simulation
            status, stage = "interrupted", "validation"
        try:
            if status == "completed" and config.output.grasps > 1:
                ranked, further = ranked_grasps(
                    setup, result, archive, config.output.grasps, final, seed.pool
                )
        except KeyboardInterrupt:  # the final grasp and its validation are kept
            status, stage = "interrupted", "grasps"
        record = {
            **base_record,
            "status": status,
            **({"stage": stage} if stage else {}),
            "initial": grasp_record(setup, seed.result),
            "final": {**grasp_record(setup, final), "plan": plan},
            **({"grasps": ranked} if ranked is not None else {}),
            **(
                {"grasp_searches": further.searches,
                 "grasp_search_evaluations": further.evaluations}
                if ranked is not None
                else {}
            ),
            "evaluations": result.evaluations,
            "optimizer_info": result.info,
            "seed_evaluations": seed.evaluations,
            "optimizer_wall_time_s": result.wall_time_s,
            "wall_time_s": time.perf_counter() - start,
            "timings": {**_stage_timings(stage_start, ev.timings), "workers": _workers(ev)},
        }
        if validation is not None:
            from .validation import validation_summary

            record["validation"] = validation_summary(validation)
            write_json_atomic(out_dir / "validation.json", validation)
        write_text_atomic(out_dir / "history.csv", _history_csv(result.history))
        record = write_run_record(out_dir / "result.json", record)
        if status != "completed":  # after a signal: out quickly (pinograsp show draws them)
            return RunOutcome(status, out_dir, record, outputs_interrupted=True)
        try:
            write_outputs(setup, record, out_dir, result.history)
        except KeyboardInterrupt:  # the record is complete; only some figures or exports are not
            return RunOutcome(status, out_dir, record, outputs_interrupted=True)
        return RunOutcome(status, out_dir, record)
    finally:
        ev.close()


def _workers(ev) -> dict:
    """How the run's batches were shared between processes (result.json ``timings.workers``)."""
    return {
        "processes": 1 + ev.helper_processes,
        "helper_candidates": int(ev.helper_candidates),
        "helper_jobs": int(ev.helper_jobs),
        "helper_failures": list(ev.helper_failures),
    }


def _stage_timings(stage_start: dict[str, float], evaluator_timings: dict) -> dict:
    """[s] each stage (setup, seed_grasp, search, final: the final evaluation, plan and
    validation) and, under ``evaluator``, the evaluator's cumulative split by step."""
    names = list(stage_start)
    ends = [stage_start[n] for n in names[1:]] + [time.perf_counter()]
    stages = {n: ends[i] - stage_start[n] for i, n in enumerate(names)}
    return {**stages, "evaluator": {k: float(v) for k, v in evaluator_timings.items()}}


def _seed_only(seed, start: float) -> OptimizationResult:
    """The search result of a search that was interrupted before its first iteration."""
    return OptimizationResult(
        x=seed.x,
        quality=seed.result.quality,
        evaluations=0,
        wall_time_s=time.perf_counter() - start,
        status="interrupted",
        history=[],
        method="none",
    )


def _best_x(result: OptimizationResult, final: EvaluationResult | None) -> np.ndarray:
    """The run's best grasp: its final (the seed grasp where the search found nothing better),
    else the search's best candidate."""
    return final.x if final is not None and final.x is not None else result.x


def _distinct_candidates(
    ev: GraspEvaluator, best: np.ndarray, archive: DistinctArchive | None, k: int
) -> list:
    """The run's best grasp ``best`` (:func:`_best_x`), then the archive's best distinct
    feasible ones: k at most."""
    chosen = [best]
    for x, _ in archive.best() if archive is not None else []:
        if len(chosen) >= k:
            break
        if distinct(x, chosen, ev.upper - ev.lower, archive.threshold):
            chosen.append(x)
    return chosen


def validate_final(
    setup: RunSetup,
    result: OptimizationResult,
    final: EvaluationResult,
    archive: DistinctArchive | None = None,
):
    """Plan the final grasp and, when validation is enabled, simulate it.

    With ``validation.candidates`` k > 1 the run's best and the archive's next best distinct
    feasible grasps (k in all) are simulated in order of quality and the first that holds becomes
    the final grasp (the best one when none does). Returns (final, validation.json dict or None, the final's plan record).
    """
    from .validation import grasp_from_record, make_validator, plan_record, validation_record

    config = setup.config
    if not config.validation.enabled:
        from .sim.validator import planner_from_config

        planner = setup.evaluator.planner or planner_from_config(config, setup.hand, setup.object)
        plan = planner.plan(*grasp_from_record(setup.hand, grasp_record(setup, final)))
        return final, None, plan_record(setup.hand, plan)
    validator = make_validator(config, setup.hand, setup.object)
    tried = []
    chosen = None
    best = _best_x(result, final)
    for x in _distinct_candidates(setup.evaluator, best, archive, config.validation.candidates):
        candidate = setup.evaluator.evaluate(x) if x is not best else final
        if not candidate.feasible and tried:
            continue
        # the grasp as result.json will hold it (joint positions by name, the palm as a
        # quaternion), so that `pinograsp validate` of the run reproduces this simulation
        plan, outcome = validator.validate(
            *grasp_from_record(setup.hand, grasp_record(setup, candidate))
        )
        tried.append(
            {
                "quality": candidate.quality,
                "holds": outcome.holds,
                "directions_held": outcome.directions_held,
            }
        )
        if chosen is None or (outcome.holds and not chosen[2].holds):
            chosen = (candidate, plan, outcome)
        if outcome.holds:
            break
    candidate, plan, outcome = chosen
    record = {**validation_record(outcome, plan, setup.hand), "candidates": tried}
    return candidate, record, plan_record(setup.hand, plan)


def ranked_grasps(
    setup: RunSetup,
    result: OptimizationResult,
    archive: DistinctArchive,
    k: int,
    final: EvaluationResult | None = None,
    pool: np.ndarray | None = None,
) -> tuple[list[dict], FurtherGrasps]:
    """The run's ``k`` best distinct feasible grasps (its final grasp, else the search's best,
    then the archive's; where those are fewer than ``k``, grasps searched from the seed stage's
    other candidates ``pool``, :mod:`pinograsp.further_grasps`), ranked by quality, each
    evaluated exactly, planned and (when validation is enabled) simulated: the ``grasps`` entry
    of result.json (``output.grasps``). Each entry's ``source`` is ``search`` (the run's
    search) or ``grasp_search`` (with ``search_start``, the pool row, and
    ``search_evaluations``). Returns (the entries, the further searches'
    :class:`~pinograsp.further_grasps.FurtherGrasps`)."""
    from .validation import grasp_from_record, make_validator, plan_record

    config, hand = setup.config, setup.hand
    if config.validation.enabled:
        validator, planner = make_validator(config, hand, setup.object), None
    else:
        from .sim.validator import planner_from_config

        validator = None
        planner = setup.evaluator.planner or planner_from_config(config, hand, setup.object)
    ev = setup.evaluator
    kept = [
        (x, grasp, {"source": "search"})
        for x in _distinct_candidates(ev, _best_x(result, final), archive, k)
        if (grasp := ev.evaluate(x)).feasible
    ]
    threshold = archive.threshold if archive is not None else DistinctArchive.THRESHOLD
    further = searched_grasps(ev, config.optimizer, pool, [x for x, _, _ in kept], k,
                              config.output.grasp_search, config.seed, threshold)
    for found in further.grasps:
        kept.append((found.x, found.result, {
            "source": "grasp_search", "search_start": found.start,
            "search_evaluations": found.evaluations,
        }))
    out = []
    for _, grasp, source in kept:
        entry = {**grasp_record(setup, grasp), **source}
        q, palm, points, normals = grasp_from_record(hand, entry)
        if validator is not None:
            plan, outcome = validator.validate(q, palm, points, normals)
            entry["validation"] = {
                "holds": outcome.holds,
                "directions_held": outcome.directions_held,
            }
        else:
            plan = planner.plan(q, palm, points, normals)
        entry["plan"] = plan_record(hand, plan)
        out.append(entry)
    return sorted(out, key=lambda e: -e["quality"]), further


def write_outputs(setup: RunSetup, record: RunRecord | dict, out_dir: Path, history=None) -> list:
    """Every writer ``config.output`` asks for (:mod:`pinograsp.outputs`); the paths written."""
    from .outputs import RunOutputs, writers_for

    if isinstance(record, dict):
        record = parse_run_record(record)
    run = RunOutputs(setup, record, Path(out_dir), history)
    return [path for writer in writers_for(setup.config.output) for path in writer.write(run)]


def draw_run_figures(setup: RunSetup, record: RunRecord | dict, out_dir: Path, history=None) -> None:
    """grasp_initial.png, grasp_final.png and convergence.png from a result record."""
    from .outputs import FiguresWriter, RunOutputs

    if isinstance(record, dict):
        record = parse_run_record(record)
    FiguresWriter().write(RunOutputs(setup, record, Path(out_dir), history))

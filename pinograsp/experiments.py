"""Runs: a validated configuration -> hand, object, chart, evaluator -> optimisation -> files.

``run(config, out_dir)`` writes (DESIGN's "Results on disk"): ``config.yaml`` (fully resolved),
``result.json``, ``history.csv``, ``grasp_initial.png``, ``grasp_final.png`` and
``convergence.png``. Every file is written atomically (a temporary file, then a rename), the
history is checkpointed while the swarm runs, and Ctrl-C stops the run cleanly with everything
computed so far on disk (status ``interrupted``).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from dataclasses import dataclass, replace
from importlib import metadata
from pathlib import Path

import numpy as np
import yaml

from .archive import DistinctArchive
from .charts import Chart, make_chart
from .config import RunConfig
from .errors import ConfigError
from .evaluation import EvaluationResult, GraspEvaluator, Tolerances
from .hands import Hand, load_hand
from .objects import GraspObject, load_object
from .optimizers import (
    HistoryPoint,
    OptimizationResult,
    PatternSearchSettings,
    PSOSettings,
    run_pso,
)
from .quality import Objective
from .seed import NoFeasibleGraspError, find_seed_grasp

_VERSIONED = ("pinograsp", "pin", "coal", "casadi", "numpy", "scipy", "trimesh")


# ---------------------------------------------------------------------- atomic files
def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the new one, never half."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: Path, data: dict) -> None:
    write_text_atomic(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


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


# ---------------------------------------------------------------------- setup
@dataclass
class RunSetup:
    """Everything a run needs, built from a configuration."""

    config: RunConfig
    hand: Hand
    object: GraspObject
    chart: Chart
    evaluator: GraspEvaluator


def _resolve(base_dir: Path, path: str) -> Path:
    """A relative path is tried against the current directory (where ``--set`` values come
    from), then against the configuration file's directory."""
    p = Path(path).expanduser()
    if p.is_absolute() or p.exists():
        return p
    return base_dir / p


def load_hand_and_object(
    config: RunConfig, base_dir: Path | None = None
) -> tuple[Hand, GraspObject]:
    """The hand and the object a configuration names."""
    base_dir = base_dir or Path.cwd()
    h = config.hand
    if h.name is not None:
        hand = load_hand(h.name)
    else:
        hand = load_hand(
            urdf=_resolve(base_dir, h.urdf) if h.urdf else None,
            metadata=_resolve(base_dir, h.metadata),
        )
    o = config.object
    obj = load_object(o.name if o.name is not None else _resolve(base_dir, o.path), scale=o.scale)
    return hand, obj


def contact_model_from_config(config: RunConfig):
    """The :class:`~pinograsp.contact_models.ContactModel` of ``config.contact``."""
    from .contact_models import make_contact_model

    return make_contact_model(config.contact.model, **config.contact.model_parameters())


def build_setup(config: RunConfig, base_dir: Path | None = None) -> RunSetup:
    """Load hand, object and chart and build the evaluator for a configuration."""
    base_dir = base_dir or Path.cwd()
    hand, obj = load_hand_and_object(config, base_dir)
    chart = make_chart(config.chart.kind, obj, **config.chart.options())
    objective = Objective(
        config.objective.kind, config.objective.rho_weight, config.objective.isotropy_weight
    )
    f = config.feasibility
    planner = None
    if f.squeeze:
        from .sim.validator import planner_from_config

        planner = planner_from_config(config, hand, obj)
    evaluator = GraspEvaluator(
        hand,
        obj,
        chart,
        objective=objective,
        contact_model=contact_model_from_config(config),
        torque_scale=config.contact.torque_scale,
        tolerances=Tolerances(
            f.contact_tolerance,
            f.penetration_tolerance,
            f.finger_collisions,
            f.link_clearance,
            f.force_closure_tolerance,
        ),
        palm_range=config.optimizer.palm_range,
        threads=config.threads,
        planner=planner,
    )
    return RunSetup(config, hand, obj, chart, evaluator)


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
    }


# ---------------------------------------------------------------------- running
@dataclass
class RunOutcome:
    status: str
    out_dir: Path
    result: dict


def _history_csv(history) -> str:
    lines = ["evaluations,wall_time_s,best_quality"]
    lines += [f"{h.evaluations},{h.wall_time_s:.6f},{h.best_quality:.12g}" for h in history]
    return "\n".join(lines) + "\n"


def run(config: RunConfig, out_dir: Path, base_dir: Path | None = None) -> RunOutcome:
    """Run one configuration and write its results into ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out_dir / "config.yaml", yaml.safe_dump(config.model_dump(), sort_keys=False))
    start = time.perf_counter()
    setup = build_setup(config, base_dir)
    ev = setup.evaluator
    rng = np.random.default_rng(config.seed)
    base_record = {
        "name": config.name,
        "hand": setup.hand.name,
        "object": {
            "name": setup.object.name,
            "faces": int(len(setup.object.faces)),
            "scale": setup.object.scale,
            "torque_scale": ev.torque_scale,
        },
        "chart": config.chart.kind if config.chart.kind != "auto" else f"auto:{setup.chart.kind}",
        "objective": {
            "kind": config.objective.kind,
            "rho_weight": config.objective.rho_weight,
            "isotropy_weight": config.objective.isotropy_weight,
            "mu": config.contact.mu,
            "num_edges": config.contact.num_edges,
        },
        "seed": config.seed,
        "method": config.optimizer.method,
        "versions": library_versions(),
    }
    opt = config.optimizer
    # the hybrid keeps part of the budget for the refinements' exact evaluations
    refined = opt.method in ("hybrid", "pswarm_hybrid")
    reserve = opt.refine_starts * (opt.refine_rounds + 1) if refined else 0
    if reserve and opt.max_evaluations - reserve < opt.swarm_size:
        ev.close()
        raise ConfigError(
            f"hybrid needs max_evaluations >= swarm_size + {reserve} (the refinements' "
            "exact evaluations)"
        )
    try:
        try:
            seed = find_seed_grasp(
                ev,
                rng,
                max_poses=config.seed_grasp.max_poses,
                samples_per_pose=config.seed_grasp.samples_per_pose,
                combinations_per_pose=config.seed_grasp.combinations_per_pose,
            )
        except KeyboardInterrupt:
            record = {
                **base_record,
                "status": "interrupted",
                "stage": "seed_grasp",
                "wall_time_s": time.perf_counter() - start,
            }
            write_json_atomic(out_dir / "result.json", record)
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
            write_json_atomic(out_dir / "result.json", record)
            raise

        opt = config.optimizer
        settings = PSOSettings(
            swarm_size=opt.swarm_size,
            max_evaluations=opt.max_evaluations,
            c1=opt.c1,
            c2=opt.c2,
            inertia_start=opt.inertia_start,
            inertia_end=opt.inertia_end,
            velocity_clamp=opt.velocity_clamp,
        )
        last_checkpoint = [0.0]

        def checkpoint(partial: OptimizationResult) -> None:
            now = time.perf_counter()
            if now - last_checkpoint[0] > 2.0:  # at most every two seconds
                write_text_atomic(out_dir / "history.csv", _history_csv(partial.history))
                last_checkpoint[0] = now

        pattern = (
            PatternSearchSettings(opt.poll_alpha_start, opt.poll_expand, opt.poll_contract)
            if opt.method in ("pswarm", "pswarm_hybrid")
            else None
        )
        if reserve:
            settings = replace(settings, max_evaluations=opt.max_evaluations - reserve)
        local_search = None
        if opt.method == "memetic":  # IPOPT on the leader whenever the swarm stalls
            refiner = make_refiner(ev, opt)

            def local_search(x: np.ndarray) -> tuple[np.ndarray, float, int]:
                out = refiner.refine(x)
                return out.x, float(out.result.quality), out.exact_evaluations

        # the best distinct feasible grasps of the whole search, for the final validation
        archive = DistinctArchive(ev.lower, ev.upper, config.validation.candidates)

        def objective(X: np.ndarray) -> np.ndarray:
            batch = ev.evaluate_batch(X)
            archive.update(X, batch.quality, batch.feasible)
            return batch.quality

        result = run_pso(
            objective,
            ev.lower,
            ev.upper,
            settings,
            rng,
            seeds=seed.x[None],
            progress_label=config.name,
            on_iteration=checkpoint,
            pattern_search=pattern,
            local_search=local_search,
            local_interval=opt.refine_interval,
            local_cost=opt.refine_rounds + 1,
        )
        if refined and result.status == "completed":
            result = refine_swarm(ev, result, opt, start)
        final = ev.evaluate(result.x)
        if final.quality < seed.result.quality:  # cannot happen with an elitist swarm
            final = seed.result
        final, validation, plan = validate_final(setup, result, final, archive)
        record = {
            **base_record,
            "status": result.status,
            "initial": grasp_record(setup, seed.result),
            "final": {**grasp_record(setup, final), "plan": plan},
            "evaluations": result.evaluations,
            "optimizer_info": result.info,
            "seed_evaluations": seed.evaluations,
            "optimizer_wall_time_s": result.wall_time_s,
            "wall_time_s": time.perf_counter() - start,
        }
        if validation is not None:
            from .validation import validation_summary

            record["validation"] = validation_summary(validation)
            write_json_atomic(out_dir / "validation.json", validation)
        write_text_atomic(out_dir / "history.csv", _history_csv(result.history))
        write_json_atomic(out_dir / "result.json", record)
        if config.output.figures:
            draw_run_figures(setup, record, out_dir, result.history)
        return RunOutcome(result.status, out_dir, record)
    finally:
        ev.close()


def _distinct_candidates(
    ev: GraspEvaluator, result: OptimizationResult, archive: DistinctArchive | None, k: int
) -> list:
    """The run's best grasp, then the archive's best distinct feasible ones: k at most."""
    chosen = [result.x]
    for x, _ in archive.best() if archive is not None else []:
        if len(chosen) >= k:
            break
        if all(np.abs((x - y) / (ev.upper - ev.lower)).max() > archive.threshold for y in chosen):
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
    from .validation import make_validator, plan_record, validation_record

    config = setup.config
    if not config.validation.enabled:
        from .sim.validator import planner_from_config

        planner = setup.evaluator.planner or planner_from_config(config, setup.hand, setup.object)
        plan = planner.plan(
            final.q,
            final.palm,
            final.contact_points,
            final.contact_normals,
        )
        return final, None, plan_record(setup.hand, plan)
    validator = make_validator(config, setup.hand, setup.object)
    tried = []
    chosen = None
    for x in _distinct_candidates(setup.evaluator, result, archive, config.validation.candidates):
        candidate = setup.evaluator.evaluate(x) if x is not result.x else final
        if not candidate.feasible and tried:
            continue
        plan, outcome = validator.validate(
            candidate.q,
            candidate.palm,
            candidate.contact_points,
            candidate.contact_normals,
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


def make_refiner(ev: GraspEvaluator, opt):
    """The IPOPT refiner of a run's ``optimizer.refine_*`` settings."""
    from .refinement import GraspRefiner, RefinementSettings

    return GraspRefiner(
        ev,
        RefinementSettings(
            rounds=opt.refine_rounds,
            facets=opt.refine_facets,
            max_iterations=opt.refine_max_iterations,
            trust_radius=opt.refine_trust_radius,
            surface_model=opt.refine_surface_model,
            epsilon_model=opt.refine_epsilon_model,
            hessian=opt.refine_hessian,
        ),
    )


def refine_swarm(
    ev: GraspEvaluator, result: OptimizationResult, opt, start: float
) -> OptimizationResult:
    """The hybrid's second stage: IPOPT from the best distinct feasible particles."""
    refiner = make_refiner(ev, opt)
    span = ev.upper - ev.lower
    order = np.argsort(-result.swarm_quality)
    starts: list[tuple[np.ndarray, float]] = []
    for k in order:
        x, qk = result.swarm_x[k], float(result.swarm_quality[k])
        if qk < ev.floor:
            break  # the rest are infeasible
        if all(np.abs((x - y) / span).max() > 0.02 for y, _ in starts):  # distinct particles
            starts.append((x, qk))
        if len(starts) == opt.refine_starts:
            break
    best_x, best_q = result.x, result.quality
    history = list(result.history)
    evaluations = result.evaluations
    records = []
    for x, qk in starts:
        out = refiner.refine(x)
        evaluations += out.exact_evaluations  # the start's re-scoring and one per round
        records.append(
            {
                "start_quality": qk,
                "final_quality": float(out.result.quality),
                "improved": out.improved,
                "ipopt_status": out.ipopt_status,
                "ipopt_iterations": out.ipopt_iterations,
                "steps": out.steps,
                "wall_time_s": out.wall_time_s,
            }
        )
        if out.result.quality > best_q:
            best_x, best_q = out.x, out.result.quality
        history.append(HistoryPoint(evaluations, time.perf_counter() - start, best_q))
    info = dict(result.info, pso_evaluations=result.evaluations, refinements=records)
    return OptimizationResult(
        x=best_x,
        quality=best_q,
        evaluations=evaluations,
        wall_time_s=result.wall_time_s + sum(r["wall_time_s"] for r in records),
        status=result.status,
        history=history,
        method=opt.method,
        info=info,
    )


def draw_run_figures(setup: RunSetup, record: dict, out_dir: Path, history=None) -> None:
    """grasp_initial.png, grasp_final.png and convergence.png from a result record."""
    from .contact import Contact
    from .spatial import PalmPose
    from .viz import save_convergence_figure, save_grasp_figure

    c = setup.config
    for key in ("initial", "final"):
        g = record[key]
        palm = PalmPose.from_quaternion_xyzw(
            g["palm_pose"]["position"], g["palm_pose"]["quaternion_xyzw"]
        )
        q = setup.hand.q_from_joint_positions(g["joint_positions"])
        contacts = [Contact(k["finger"], k["point"], k["normal"]) for k in g["contacts"]]
        nc = g["condition_number"]
        title = (
            f"{c.name}: {key} Q = {g['quality']:.4g}, eps = {g['epsilon']:.3g}, "
            f"n_c = {'inf' if nc is None else format(nc, '.4g')}"
        )
        save_grasp_figure(
            out_dir / f"grasp_{key}.png",
            setup.hand,
            setup.object,
            q,
            palm,
            contacts,
            c.contact.mu,
            c.contact.num_edges,
            title,
        )
    if history is None:
        rows = np.loadtxt(out_dir / "history.csv", delimiter=",", skiprows=1, ndmin=2)
        evals, best = rows[:, 0], rows[:, 2]
    else:
        evals = [h.evaluations for h in history]
        best = [h.best_quality for h in history]
    save_convergence_figure(
        out_dir / "convergence.png",
        evals,
        best,
        f"{c.name} ({c.optimizer.method}, {c.objective.kind})",
    )

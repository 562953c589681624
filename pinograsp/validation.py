"""Validation of runs: plan and simulate a run's grasps, write ``validation.json``.

Used by ``pinograsp run`` (the final grasp, unless ``validation.enabled`` is false) and by
``pinograsp validate RUN_DIR|STUDY_DIR``. A run's plan (pre-grasp, grasp and squeeze joint
positions by name, planned forces) goes into ``result.json``'s ``final.plan``; the simulation's
outcome into ``validation.json`` and a short ``validation`` entry of ``result.json``.
See ``docs/validation.md``.
"""

from __future__ import annotations

from pathlib import Path

from .hands import Hand
from .objects import GraspObject
from .plan import GraspPlan
from .record import GraspRecord, RunRecordError, read_run_record, write_run_record
from .sim.protocol import ValidationResult
from .sim.validator import GraspValidator, settings_from_config, validator_for

__all__ = ["RunRecordError", "grasp_from_record", "validate_run_dir", "validation_summary"]


def plan_record(hand: Hand, plan: GraspPlan) -> dict:
    """The ``plan`` entry of a grasp in result.json."""
    return {
        "status": plan.status,
        "pregrasp_clear": plan.pregrasp_clear,
        "pregrasp": hand.joint_positions(plan.pregrasp),
        "grasp": hand.joint_positions(plan.grasp),
        "squeeze": hand.joint_positions(plan.squeeze),
        "forces_n": plan.forces.tolist(),
        "joint_torques_nm": plan.torques.tolist(),
        "closing_dips_m": None
        if plan.closing_dips is None
        else {f.name: float(d) for f, d in zip(hand.fingers, plan.closing_dips, strict=True)},
    }


def grasp_from_record(hand: Hand, grasp: GraspRecord | dict):
    """(q (nq,), palm, points (F, 3), normals (F, 3)) of a result.json grasp entry."""
    if isinstance(grasp, dict):
        try:
            grasp = GraspRecord.model_validate(grasp)
        except ValueError as exc:
            raise RunRecordError(f"the grasp record is incomplete or malformed: {exc}") from exc
    q, palm = grasp.configuration(hand)
    return q, palm, grasp.points, grasp.normals


def validate_grasp(
    validator: GraspValidator, hand: Hand, grasp: GraspRecord | dict
) -> tuple[GraspPlan, ValidationResult]:
    q, palm, points, normals = grasp_from_record(hand, grasp)
    return validator.validate(q, palm, points, normals)


def validation_record(result: ValidationResult, plan: GraspPlan, hand: Hand) -> dict:
    return {**result.to_dict(), "plan": plan_record(hand, plan)}


def validation_summary(validation: dict) -> dict:
    """The ``validation`` entry of result.json from a validation.json dict."""
    keys = ("holds", "directions_held", "settle_rotation_deg", "candidates")
    return {k: validation[k] for k in keys if k in validation}


def make_validator(config, hand: Hand, obj: GraspObject) -> GraspValidator:
    return validator_for(hand, obj, settings_from_config(config))


def validate_run_dir(run_dir: Path, base_dir: Path | None = None) -> dict:
    """Validate the final grasp of a finished run; writes and returns ``validation.json``, and
    puts its summary into ``result.json``'s ``validation`` entry (both written atomically).

    Raises:
        RunRecordError: no result.json or config.yaml, a run that failed or holds no final grasp.
    """
    from .config import read_yaml, validate_run_config
    from .files import write_json_atomic
    from .setup import load_hand_and_object

    run_dir = Path(run_dir)
    record = read_run_record(run_dir)
    final = record.require_final(str(run_dir))
    config = validate_run_config(read_yaml(run_dir / "config.yaml"))
    hand, obj = load_hand_and_object(config, base_dir)  # no chart or evaluator needed
    validator = make_validator(config, hand, obj)
    plan, result = validate_grasp(validator, hand, final)
    out = validation_record(result, plan, hand)
    write_json_atomic(run_dir / "validation.json", out)
    record.validation = validation_summary(out)
    write_run_record(run_dir / "result.json", record)
    return out

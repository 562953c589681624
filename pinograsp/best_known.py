"""The best grasp known per hand and object: the reference a study's runs are measured against.

A reference (``pinograsp/data/best_known/<hand>__<object>.json``, written by ``tools/best_known.py``
from a study; procedure in ``docs/best_known.md``) holds, for one scoring (the configuration parts
that define Q and feasibility: hand, object, objective, contact model, feasibility and squeeze
settings), the best feasible grasp found and the best that held in all six directions of the
simulated validation, each with the full configuration of its run and its candidate vector ``x``,
so that anyone can re-score it (``tests/test_best_known.py`` does).

A run's **gap to the best known** is ``(Q_best - Q) / |Q_best|`` (0: as good; negative: better
than the reference, which should then be updated), reported only where the run's scoring equals the
reference's.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import PinograspError
from .resources import best_known_dir

#: a run whose gap to the best known is at most this is "within 5 %" of it (issue 13's measure:
#: the studies' summary.md, tools/contact_set_searches.py)
NEAR_BEST_GAP = 0.05
#: the configuration sections that define a grasp's Q and its feasibility
SCORING_SECTIONS = ("hand", "object", "objective", "contact", "feasibility", "squeeze")
#: settings that change how Q is computed but not its value (to round-off), or only the scores
#: of infeasible candidates
_NOT_SCORING = {"objective": ("epsilon_solver",), "feasibility": ("check_unreachable", "grade_force_closure")}


def scoring(config_dict: dict[str, Any]) -> dict[str, Any]:
    """The parts of a run configuration (``RunConfig.model_dump()``) that define Q and
    feasibility: two runs with equal scorings give a grasp the same Q."""
    out = {}
    for section in SCORING_SECTIONS:
        value = dict(config_dict.get(section) or {})
        for key in _NOT_SCORING.get(section, ()):
            value.pop(key, None)
        out[section] = value
    return json.loads(json.dumps(out))  # as stored: tuples become lists


@dataclass(frozen=True)
class BestKnown:
    """A reference: the best feasible grasp and the best that holds, for one scoring."""

    hand: str
    object: str
    scoring: dict[str, Any]
    feasible: dict[str, Any]
    holds: dict[str, Any] | None
    path: Path

    def gap(self, quality: float, which: str = "feasible") -> float:
        """(Q_best - Q) / |Q_best| against the best feasible (``which="feasible"``) or the best
        that holds (``"holds"``); nan where there is no such reference or Q is not finite."""
        ref = self.feasible if which == "feasible" else self.holds
        if ref is None or not math.isfinite(quality) or ref["quality"] == 0:
            return math.nan
        return (ref["quality"] - quality) / abs(ref["quality"])


def reference_path(hand: str, obj: str, directory: Path | None = None) -> Path:
    return (directory or best_known_dir()) / f"{hand}__{obj}.json"


def load_best_known(hand: str, obj: str, directory: Path | None = None) -> BestKnown | None:
    """The stored reference for ``hand`` and ``obj``, or None when there is none.

    Raises:
        PinograspError: the file exists but is not a reference.
    """
    path = reference_path(hand, obj, directory)
    data = _read_reference(path)
    return None if data is None else _reference(data, path)


def _read_reference(path: Path) -> dict | None:
    """The stored mapping at ``path``, or None when there is no file."""
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise PinograspError(f"{path} is not a best-known reference: {exc}") from exc


def _reference(data: dict, path: Path) -> BestKnown:
    try:
        return BestKnown(
            data["hand"], data["object"], data["scoring"], data["feasible"], data.get("holds"), path
        )
    except (KeyError, TypeError) as exc:
        raise PinograspError(f"{path} is not a best-known reference: {exc}") from exc


def reference_for(config_dict: dict[str, Any], directory: Path | None = None) -> BestKnown | None:
    """The stored reference of a run configuration (``RunConfig.model_dump()``): the one of its
    hand and object, if it is scored the same way; None otherwise (or for a user's files)."""
    hand = (config_dict.get("hand") or {}).get("name")
    obj = (config_dict.get("object") or {}).get("name")
    if not hand or not obj:
        return None
    reference = load_best_known(hand, obj, directory)
    if reference is None or reference.scoring != scoring(config_dict):
        return None
    return reference


def gap_to_best(config_dict: dict[str, Any], quality: float, directory: Path | None = None) -> float:
    """The gap of a run's final quality to the best feasible grasp known for its hand and
    object; nan when there is no reference or the run is scored differently."""
    reference = reference_for(config_dict, directory)
    return math.nan if reference is None else reference.gap(quality)


def _entry(run_dir: Path, record, config_dict: dict) -> dict:
    final = record.final
    validation = record.validation or {}
    return {
        "quality": final.quality,
        "epsilon": final.epsilon,
        "condition_number": final.condition_number,
        "holds": validation.get("holds"),
        "directions_held": validation.get("directions_held"),
        "run": run_dir.name,
        "seed": record.seed,
        "method": record.method,
        "evaluations": record.evaluations,
        "x": final.x,
        "config": config_dict,
    }


def references_from_study(study_dir: Path) -> dict[tuple[str, str], dict]:
    """The best feasible grasp and the best that holds per (hand, object, scoring) among a
    study's completed runs (those whose final grasp carries its vector ``x``).

    Returns:
        {(hand, object): reference mapping as stored}; where runs of one hand and object were
        scored differently, the scoring with the best feasible grasp wins.
    """
    from .config import read_yaml, validate_run_config
    from .record import RunRecordError, read_run_record

    found: dict[tuple[str, str], dict] = {}
    for run_dir in sorted(p for p in (Path(study_dir) / "runs").glob("*") if p.is_dir()):
        try:
            record = read_run_record(run_dir / "result.json")
            config_dict = validate_run_config(read_yaml(run_dir / "config.yaml")).model_dump()
        except (RunRecordError, PinograspError, OSError):
            continue
        final = record.final
        if record.status != "completed" or final is None or not final.feasible or final.x is None:
            continue
        key = (record.hand, record.object.name)
        score = scoring(config_dict)
        ref = found.setdefault(
            key,
            {"hand": key[0], "object": key[1], "scoring": score, "feasible": None, "holds": None,
             "runs": 0, "study": Path(study_dir).name},
        )
        if ref["scoring"] != score:
            if ref["feasible"]["quality"] >= final.quality:
                continue
            ref.update(scoring=score, feasible=None, holds=None, runs=0)
        ref["runs"] += 1
        entry = _entry(run_dir, record, config_dict)
        if ref["feasible"] is None or final.quality > ref["feasible"]["quality"]:
            ref["feasible"] = entry
        if entry["holds"] and (ref["holds"] is None or final.quality > ref["holds"]["quality"]):
            ref["holds"] = entry
    return found


def store_references(
    references: dict[tuple[str, str], dict], directory: Path | None = None
) -> list[Path]:
    """Write each reference, keeping a stored one of the same scoring where it is better (the
    best feasible and the best that holds are kept apart). Returns the files written."""
    from .files import write_json_atomic

    written = []
    for (hand, obj), new in sorted(references.items()):
        ref = dict(new)
        path = reference_path(hand, obj, directory)
        stored = _read_reference(path)
        old = None if stored is None else _reference(stored, path)
        ref["studies"] = [ref.pop("study")] if "study" in ref else list(ref.get("studies", []))
        if old is not None and old.scoring == ref["scoring"]:
            ref["runs"] = ref.get("runs", 0) + stored.get("runs", 0)
            ref["studies"] = sorted(set(ref["studies"]) | set(stored.get("studies", [])))
            if old.feasible["quality"] > ref["feasible"]["quality"]:
                ref["feasible"] = old.feasible
            if old.holds is not None and (
                ref["holds"] is None or old.holds["quality"] > ref["holds"]["quality"]
            ):
                ref["holds"] = old.holds
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(path, ref)
        written.append(path)
    return written

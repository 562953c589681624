"""The run record: ``result.json`` as a typed, validated value (``docs/results.md``).

Every reader of ``result.json`` (``pinograsp show``, ``pinograsp validate``, studies' ``runs.csv``,
the figures) goes through :func:`read_run_record`, and the run writes through
:func:`write_run_record`, which validates the record first. A record carries
``schema_version`` (:data:`SCHEMA_VERSION`); files without one are version 1 (before the field
existed; the same layout). Unknown extra keys are kept (``extra="allow"``), so a newer writer's
additions survive a read-modify-write by this version.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import PinograspError
from .files import write_json_atomic
from .spatial import PalmPose

#: the layout version this code writes (2: ``contact`` and ``objective.terms`` added)
SCHEMA_VERSION = 2


class RunRecordError(PinograspError):
    """A result.json that is missing, unreadable, not a run record, or lacks what is asked."""


class _Record(BaseModel):
    model_config = ConfigDict(extra="allow")


class PalmPoseRecord(_Record):
    position: list[float] = Field(min_length=3, max_length=3, description="[m] object frame")
    quaternion_xyzw: list[float] = Field(min_length=4, max_length=4)

    def pose(self) -> PalmPose:
        return PalmPose.from_quaternion_xyzw(self.position, self.quaternion_xyzw)


class ContactRecord(_Record):
    finger: str
    point: list[float] = Field(min_length=3, max_length=3, description="[m] object frame")
    normal: list[float] = Field(min_length=3, max_length=3, description="outward unit normal")


class ViolationRecord(_Record):
    kind: str
    where: str
    size: float


class GraspRecord(_Record):
    """One evaluated grasp (``initial`` / ``final``)."""

    quality: float
    objective_value: float | None = None
    epsilon: float
    condition_number: float | None = Field(description="null: inf (singular)")
    feasible: bool
    palm_pose: PalmPoseRecord
    joint_positions: dict[str, float] = Field(description="[rad or m] by joint name")
    contacts: list[ContactRecord]
    violations: list[ViolationRecord] = []
    plan: dict[str, Any] | None = None
    x: list[float] | None = Field(
        None, description="the candidate vector (chart coordinates per finger, palm position and "
        "rotation vector): evaluator.evaluate(x) re-scores the grasp"
    )

    @property
    def points(self) -> np.ndarray:
        """(F, 3) [m] contact points."""
        return np.array([c.point for c in self.contacts], dtype=float).reshape(-1, 3)

    @property
    def normals(self) -> np.ndarray:
        """(F, 3) outward unit normals."""
        return np.array([c.normal for c in self.contacts], dtype=float).reshape(-1, 3)

    @property
    def contact_groups(self) -> list[list[str]]:
        """The fingers grouped by the side they press on (:mod:`pinograsp.contact_groups`)."""
        from .contact_groups import contact_groups

        return contact_groups(self.normals, [c.finger for c in self.contacts])

    @property
    def condition(self) -> float:
        """n_c (inf where the record says null)."""
        return math.inf if self.condition_number is None else float(self.condition_number)

    def configuration(self, hand) -> tuple[np.ndarray, PalmPose]:
        """(q (nq,), palm pose) of this grasp for ``hand``.

        Raises:
            RunRecordError: the joint names are not the hand's.
        """
        try:
            q = hand.q_from_joint_positions(self.joint_positions)
        except (KeyError, ValueError, PinograspError) as exc:
            raise RunRecordError(f"the grasp's joints do not fit hand {hand.name!r}: {exc}") from exc
        return q, self.palm_pose.pose()


class ObjectRecord(_Record):
    name: str
    faces: int | None = None
    scale: float | None = None
    torque_scale: float | None = None
    repairs: list[str] = Field([], description="what loading changed in the mesh")


class RunRecord(_Record):
    """The whole of result.json."""

    schema_version: int = 1
    name: str
    hand: str
    object: ObjectRecord
    seed: int
    method: str
    status: Literal["completed", "interrupted", "failed"]
    stage: str | None = None
    error: str | None = None
    chart: str | None = None
    objective: dict[str, Any] | None = None
    contact: dict[str, Any] | None = None
    initial: GraspRecord | None = None
    final: GraspRecord | None = None
    grasps: list[GraspRecord] | None = None  # output.grasps > 1: the best distinct, ranked
    evaluations: int = 0
    seed_evaluations: int | None = None
    optimizer_info: dict[str, Any] | None = None
    optimizer_wall_time_s: float | None = None
    wall_time_s: float = 0.0
    timings: dict[str, Any] | None = None  # [s] by stage and evaluator step (docs/results.md)
    validation: dict[str, Any] | None = None
    versions: dict[str, str] | None = None

    def require_final(self, where: str = "the run") -> GraspRecord:
        """The final grasp, or :class:`RunRecordError` saying why there is none."""
        if self.final is None:
            raise RunRecordError(
                f"{where} holds no final grasp (status {self.status}"
                + (f": {self.error}" if self.error else "")
                + ")"
            )
        return self.final

    def to_dict(self) -> dict:
        """The JSON mapping (only the keys the record holds, in their order)."""
        return self.model_dump(mode="json", exclude_unset=True)


def parse_run_record(data: Any, source: str = "the run record") -> RunRecord:
    """Validate a mapping as a run record (:class:`RunRecordError` naming the field)."""
    if not isinstance(data, dict):
        raise RunRecordError(f"{source} does not hold a run record (a JSON mapping)")
    version = data.get("schema_version", 1)
    if isinstance(version, int) and version > SCHEMA_VERSION:
        raise RunRecordError(
            f"{source} has schema_version {version}, newer than this pinograsp reads "
            f"({SCHEMA_VERSION}); upgrade pinograsp"
        )
    try:
        return RunRecord.model_validate(data)
    except ValidationError as exc:
        problems = [
            f"{'.'.join(str(p) for p in e['loc']) or '(top)'}: {e['msg']}" for e in exc.errors()
        ]
        raise RunRecordError(f"{source} is not a valid run record: " + "; ".join(problems)) from exc


def read_run_record(path: str | Path) -> RunRecord:
    """Read and validate ``result.json`` (a path to the file or to its run directory)."""
    path = Path(path)
    if path.is_dir():
        path = path / "result.json"
    if not path.is_file():
        raise RunRecordError(f"{path} not found: not a pinograsp run directory")
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise RunRecordError(f"{path} is not readable JSON ({exc}); rerun the run") from exc
    return parse_run_record(data, str(path))


def write_run_record(path: str | Path, record: dict | RunRecord) -> dict:
    """Validate and write a run record atomically; returns the mapping written."""
    data = record.to_dict() if isinstance(record, RunRecord) else dict(record)
    data = {"schema_version": SCHEMA_VERSION, **{k: v for k, v in data.items()
                                                   if k != "schema_version"}}
    parse_run_record(data, str(path))  # a writer's bug is caught here, not by a reader
    write_json_atomic(Path(path), data)
    return data

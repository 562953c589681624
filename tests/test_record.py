"""The run record: validation of result.json with errors that say what is wrong."""

import json

import pytest

from pinograsp.record import (
    SCHEMA_VERSION,
    RunRecordError,
    parse_run_record,
    read_run_record,
    write_run_record,
)

MINIMAL = {"name": "t", "hand": "h", "object": {"name": "o"}, "seed": 0, "method": "pso",
           "status": "failed", "error": "no grasp"}


def test_write_then_read_keeps_every_key(tmp_path):
    data = write_run_record(tmp_path / "result.json", {**MINIMAL, "future_key": [1, 2]})
    assert data["schema_version"] == SCHEMA_VERSION
    record = read_run_record(tmp_path)
    assert record.to_dict() == data  # extra keys survive a read-modify-write
    with pytest.raises(RunRecordError, match=r"holds no final grasp \(status failed: no grasp\)"):
        record.require_final()
    assert parse_run_record({k: v for k, v in MINIMAL.items() if k != "error"}).schema_version == 1


def test_bad_files_are_named(tmp_path):
    bad = tmp_path / "result.json"
    with pytest.raises(RunRecordError, match="not found"):
        read_run_record(bad)
    bad.write_text('{"name": "t", "hand"')
    with pytest.raises(RunRecordError, match="not readable JSON"):
        read_run_record(bad)
    bad.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(RunRecordError, match="not readable JSON"):
        read_run_record(bad)
    bad.write_text("[1, 2]")
    with pytest.raises(RunRecordError, match="does not hold a run record"):
        read_run_record(bad)
    bad.write_text(json.dumps({**MINIMAL, "status": "done"}))
    with pytest.raises(RunRecordError, match="status"):
        read_run_record(bad)
    bad.write_text(json.dumps({**MINIMAL, "final": {"quality": 1.0}}))
    with pytest.raises(RunRecordError, match="final.epsilon: Field required"):
        read_run_record(bad)
    bad.write_text(json.dumps({"schema_version": 99}))
    with pytest.raises(RunRecordError, match="newer than this pinograsp reads"):
        read_run_record(bad)
    with pytest.raises(RunRecordError, match="not a valid run record"):
        write_run_record(tmp_path / "x.json", {"name": "only"})
    assert not (tmp_path / "x.json").exists()  # nothing written for an invalid record

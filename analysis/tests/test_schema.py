"""The Python reader and the C++ writer agree on the results schema.

schema.json is `duet schema`'s output (a C++ test checks that it still is); the fixtures
schema-*-n16.jsonl were written by the C++ side (see fixtures/README.md). Here: every key the C++
side wrote is in the schema, with its "when" rule; every key this reader uses is in the schema; the
name tables the analysis uses are the schema's."""

import json
import os
import subprocess

import pytest

from conftest import duet_binary
from duet_analysis import results
from duet_analysis.replans import CAUSE_TITLES

FIXTURES = os.path.join(os.path.dirname(__file__), "fixtures")
MOTION = os.path.join(FIXTURES, "schema-motion-n16.jsonl")
TASK = os.path.join(FIXTURES, "schema-task-n16.jsonl")


def records(path):
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    return json.loads(lines[0]), [json.loads(line) for line in lines[1:]]


def expected_keys(record, motion, coordinated=False):
    return results.record_keys_when(motion, record["success"], coordinated)


def check_written_keys(path, motion, coordinated):
    top, recs = records(path)
    assert top["format"] == results.RESULTS_FORMAT
    assert set(top["header"]) == set(results.SCHEMA["header_keys"]) - {"shard"}
    assert (top["header"]["parameters"]["motion"] == results.SCHEMA["motion_none"]) == (not motion)
    assert (top["header"]["scene"].get("coordination", "composite") == "coordinated") == coordinated
    assert recs
    for r in recs:
        assert set(r) == expected_keys(r, motion, coordinated), (path, r["instance"], r["method"])
    return recs


def test_every_written_key_is_in_the_schema_with_its_rule():
    for path, motion in ((MOTION, True), (TASK, False)):
        check_written_keys(path, motion, coordinated=False)


def test_the_schemas_when_rules_are_the_ones_this_reader_knows():
    assert set(results.RECORD_KEYS.values()) <= set(results.RECORD_WHENS), results.RECORD_KEYS
    assert results.RECORD_KEYS["step_arms"] == "coordinated"
    assert results.RECORD_KEYS["step_durations_s"] == "makespan"
    plain = results.record_keys_when(True, True, False)
    assert results.record_keys_when(True, True, True) == plain | {"step_arms"}
    assert results.record_keys_when(True, False, True) == results.record_keys_when(True, False, False)
    assert "step_arms" not in results.record_keys_when(False, True, True)


@pytest.fixture(scope="module")
def coordinated_files(tmp_path_factory):
    """A coordinated scene's results, made with the real duet (the paper preset; 2 instances)."""
    duet = duet_binary()
    if duet is None:
        pytest.skip("no duet binary (set DUET_BINARY or build build/experiments/duet)")
    folder = tmp_path_factory.mktemp("coordinated")
    inst = folder / "i.json"
    subprocess.run([duet, "generate", "--scene", "paper", "--objects", "16", "--count", "2", "--seed", "5",
                    "--out", str(inst)], check=True, capture_output=True, timeout=120)
    out = {}
    for motion in ("rrtconnect", "none"):
        path = folder / f"r-{motion}.jsonl"
        subprocess.run([duet, "run", "--instances", str(inst), "--methods", "search,greedy", "--motion", motion,
                        "--no-progress", "--out", str(path)], check=True, capture_output=True, timeout=300)
        out[motion] = str(path)
    return out


def test_coordinated_records_carry_step_arms_by_the_schemas_rule(coordinated_files):
    recs = check_written_keys(coordinated_files["rrtconnect"], motion=True, coordinated=True)
    assert any("step_arms" in r for r in recs)
    check_written_keys(coordinated_files["none"], motion=False, coordinated=True)
    data = results.load_results([coordinated_files["rrtconnect"]])
    assert data.files[0].coordination == "coordinated"
    for run in data.runs:
        assert (run.step_arms is not None) == (run.makespan_s is not None)
        if run.step_arms is not None:
            assert len(run.step_arms) == len(run.step_durations_s)


def test_the_reader_uses_only_schema_keys_and_reads_the_fixtures():
    assert set(results.RECORD_FIELDS_READ) <= set(results.RECORD_KEYS)
    for path in (MOTION, TASK):
        data = results.load_results([path])
        assert len(data.runs) == 12


def test_names_come_from_the_schema():
    _, recs = records(MOTION)
    causes = {e["cause"] for r in recs for e in r["replan_log"]}
    assert causes and causes <= set(results.REPLAN_CAUSES)
    blockers = {k for r in recs for e in r["replan_log"] for k in e["collisions"]}
    assert blockers <= set(results.BLOCKERS)
    assert set(CAUSE_TITLES) == set(results.REPLAN_CAUSES)
    for r in recs:
        if r["failure"] is not None:
            assert any(r["failure"].startswith(name) for name in results.FAILURES), r["failure"]
    assert results.INTERNAL_ERROR in results.FAILURES

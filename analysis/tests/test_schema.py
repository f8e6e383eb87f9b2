"""The Python reader and the C++ writer agree on the results schema (issue 10).

schema.json is `duet schema`'s output (a C++ test checks that it still is); the fixtures
schema-*-n16.jsonl were written by the C++ side (see fixtures/README.md). Here: every key the C++
side wrote is in the schema, with its "when" rule; every key this reader uses is in the schema; the
name tables the analysis uses are the schema's."""

import json
import os

from duet_analysis import results
from duet_analysis.replans import CAUSE_TITLES

FIXTURES = os.path.join(os.path.dirname(__file__), "fixtures")
MOTION = os.path.join(FIXTURES, "schema-motion-n16.jsonl")
TASK = os.path.join(FIXTURES, "schema-task-n16.jsonl")


def records(path):
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    return json.loads(lines[0]), [json.loads(line) for line in lines[1:]]


def expected_keys(record, motion):
    when = {"always"}
    if motion:
        when.add("motion")
        if record["success"]:
            when.add("makespan")
    return {k for k, w in results.RECORD_KEYS.items() if w in when}


def test_every_written_key_is_in_the_schema_with_its_rule():
    for path, motion in ((MOTION, True), (TASK, False)):
        top, recs = records(path)
        assert top["format"] == results.RESULTS_FORMAT
        assert set(top["header"]) == set(results.SCHEMA["header_keys"]) - {"shard"}
        assert (top["header"]["parameters"]["motion"] == results.SCHEMA["motion_none"]) == (not motion)
        assert recs
        for r in recs:
            assert set(r) == expected_keys(r, motion), (path, r["instance"], r["method"])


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

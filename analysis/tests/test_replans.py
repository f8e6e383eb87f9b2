"""replan_log in results records and the report's "Replan causes" section (replans.md)."""

import json
import os

import numpy as np
import pytest

from conftest import FIXTURES, MOTION, PAPER_DIR, TASK, cli, header, read_records, run, write_jsonl
from duet_analysis.replans import cause_cells, location_bins, render_replans
from duet_analysis.results import InputError, load_results

REPLANS = [os.path.join(FIXTURES, f"replans-n{n}.jsonl") for n in (12, 20)]  # hand-written


def _cells():
    return {(c.objects, c.method): c for c in cause_cells(load_results(REPLANS))}


def test_replan_log_entries_load_with_their_fields():
    data = load_results(REPLANS)
    search = next(r for r in data.runs if r.objects == 20 and r.method == "search" and r.instance == "hand-0")
    first, second = search.replan_log
    assert (first.step, first.robot, first.object, first.x, first.y, first.r, first.cause, first.solutions) == \
        (0, 1, 5, 0.45, 0.45, 0.03, "unreachable", 0)
    assert second.cause == "collision" and second.solutions == 37
    assert dict(second.collisions) == {"shelf": 20, "other_arm": 10, "self": 2, "object 3": 5}
    assert second.blocker_totals() == {"shelf": 20, "other_arm": 10, "self": 2, "objects": 5}
    old = next(r for r in data.runs if r.objects == 12 and r.method == "random")
    assert old.replan_log is None and old.replans == 1  # an older record: replan_causes {"ik": 1}, no log


def test_records_without_replan_log_still_load():
    for paths in (MOTION, TASK):
        assert all(r.replan_log is None for r in load_results(paths).runs)


def test_counts_by_cause_and_the_most_frequent_blocker():
    cells = _cells()
    s = cells[(20, "search")]
    assert (s.runs, s.replans, s.not_logged) == (2, 3, 0)
    assert s.causes == {"unreachable": 1, "collision": 2, "no_path": 0, "injected": 0}
    # summed first contacts of both collision replans: objects 5 + 1342, shelf 20 + 154, other arm 10, self 2
    assert s.blockers == {"shelf": 174, "other_arm": 10, "self": 2, "objects": 1347}
    assert s.top_blocker() == ("objects", pytest.approx(1347 / 1533))
    assert cells[(20, "greedy")].causes == {"unreachable": 1, "collision": 1, "no_path": 1, "injected": 0}
    assert cells[(20, "distance")].top_blocker() == ("other_arm", pytest.approx(0.75))
    assert cells[(20, "random")].causes["injected"] == 1
    r12 = cells[(12, "random")]
    assert (r12.replans, r12.not_logged, sum(r12.causes.values())) == (1, 1, 0)
    assert cells[(12, "distance")].replans == 0


def test_location_bins_per_n_summed_over_methods():
    grids, xs, ys, outside = location_bins(load_results(REPLANS))
    assert np.allclose(xs, [-0.55, -0.33, -0.11, 0.11, 0.33, 0.55]) and np.allclose(ys, [0, 0.1, 0.2, 0.3, 0.4, 0.5])
    want = np.zeros((5, 5), int)  # [y band, x band]
    want[4, 4] = 2  # (0.45, 0.45) unreachable, (0.54, 0.49) injected
    want[1, 1] = 1  # (-0.2, 0.15)
    want[0, 2] = 1  # (0.0, 0.05)
    want[2, 4] = 3  # (0.5151, 0.2282) three times
    want[4, 0] = 1  # (-0.52, 0.41)
    assert (grids[20] == want).all()
    assert grids[12].sum() == 3 and grids[12][3, 1] == 2 and grids[12][1, 2] == 1
    assert outside == {12: 0, 20: 0}


def test_rendered_section():
    text = render_replans(load_results(REPLANS))
    lines = text.splitlines()
    assert lines[0] == "# Replan causes"
    assert ("| N | method | runs | replans | unreachable | collision (most frequent blocker) | no path | injected "
            "| not logged |") in lines
    assert "| 20 | SEARCH | 2 | 3 | 1 | 2 (object 88 %) | 0 | 0 | 0 |" in lines
    assert "| 20 | GREEDY | 2 | 3 | 1 | 1 (object 90 %) | 1 | 0 | 0 |" in lines
    assert "| 20 | DISTANCE | 2 | 1 | 0 | 1 (other arm 75 %) | 0 | 0 | 0 |" in lines
    assert "| 20 | RANDOM | 2 | 1 | 0 | 0 | 0 | 1 | 0 |" in lines
    assert "| 12 | RANDOM | 1 | 1 | 0 | 0 | 0 | 0 | 1 |" in lines
    assert "## Where the failed objects stand" in lines
    assert "N = 20: 8 replan entries." in lines
    i = lines.index("N = 20: 8 replan entries.")
    assert lines[i + 2] == "| y (m) \\ x (m) | −0.55 … −0.33 | −0.33 … −0.11 | −0.11 … 0.11 | 0.11 … 0.33 | 0.33 … 0.55 |"
    assert lines[i + 4] == "| 0.40 … 0.50 (back) | 1 | 0 | 0 | 0 | 2 |"
    assert lines[i + 8] == "| 0.00 … 0.10 (front) | 0 | 0 | 1 | 0 | 0 |"


def test_a_collision_replan_without_blocker_counts_and_all_logged_results(tmp_path):
    rec = run(replans=1, replan_log=[{"step": 0, "robot": 1, "object": 2, "x": 0.0, "y": 0.3, "r": 0.03,
                                      "cause": "collision", "solutions": 4}])
    text = render_replans(load_results([write_jsonl(tmp_path / "rl.jsonl", [header(), rec])]))
    assert "| 20 | SEARCH | 1 | 1 | 0 | 1 (–) | 0 | 0 |" in text.splitlines()  # no "not logged" column


def test_results_without_any_log_say_so():
    text = render_replans(load_results(MOTION))
    assert "carry no `replan_log`" in text and "|" not in text


def test_report_writes_replans_md_and_the_section(tmp_path):
    out = tmp_path / "out"
    proc = cli(["--paper-dir", PAPER_DIR, "--out", str(out)] + REPLANS)
    assert proc.returncode == 0, proc.stderr
    replans = (out / "replans.md").read_text()
    report = (out / "report.md").read_text()
    assert replans.startswith("# Replan causes")
    assert "## Replan causes" in report and "### Where the failed objects stand" in report
    assert report.index("## Headline claim") < report.index("## Replan causes") < report.index("## Figures")


def _error(tmp_path, log, replans=None, **extra):
    rec = run(replans=len(log) if replans is None else replans, replan_log=log, **extra)
    p = write_jsonl(tmp_path / "r.jsonl", [header(), rec])
    with pytest.raises(InputError) as e:
        load_results([p])
    return str(e.value), p


ENTRY = {"step": 3, "robot": 1, "object": 5, "x": 0.123, "y": 0.432, "r": 0.03, "cause": "collision",
         "solutions": 37, "collisions": {"shelf": 20, "other_arm": 10, "self": 2, "objects": {"3": 5}}}


def _with(**kw):
    e = json.loads(json.dumps(ENTRY))
    for k, v in kw.items():
        if v is None:
            del e[k]
        else:
            e[k] = v
    return e


@pytest.mark.parametrize("entry,pointer,message", [
    (_with(cause="ik"), "/replan_log/0/cause", 'expected one of unreachable, collision, no_path, injected, found "ik"'),
    (_with(step=-1), "/replan_log/0/step", "expected an integer >= 0"),
    (_with(robot=0), "/replan_log/0/robot", "expected an integer >= 1"),
    (_with(x="left"), "/replan_log/0/x", "expected a number, found a string"),
    (_with(r=-0.01), "/replan_log/0/r", "expected a number >= 0"),
    (_with(object=None), "/replan_log/0", 'missing key "object"'),
    (_with(solutions=2.5), "/replan_log/0/solutions", "expected an integer"),
    (_with(collisions=[1]), "/replan_log/0/collisions", "expected an object, found an array"),
    (_with(collisions={"shelf": -1}), "/replan_log/0/collisions/shelf", "expected an integer >= 0"),
    (_with(collisions={"objects": {"three": 1}}), "/replan_log/0/collisions/objects/three", "expected an object id"),
    (_with(collisions={"objects": [3]}), "/replan_log/0/collisions/objects", "expected an object (object id → count)"),
    (_with(solutions=3), "/replan_log/0/collisions", "counts 37 first contacts, more than the 3 solutions"),
    (_with(cause="unreachable"), "/replan_log/0/collisions", 'the cause is "unreachable", not "collision"'),
    ("x", "/replan_log/0", "expected a replan entry (an object), found a string"),
])
def test_bad_replan_entries_name_line_and_pointer(tmp_path, entry, pointer, message):
    text, p = _error(tmp_path, [entry])
    assert text.startswith(f"{p}:2: {pointer}: "), text
    assert message in text


def test_replan_log_must_hold_one_entry_per_replan_and_agree_with_replan_causes(tmp_path):
    text, p = _error(tmp_path, [ENTRY], replans=2)
    assert text == f"{p}:2: /replan_log: has 1 entries, but replans is 2 (one entry per replan)"
    text, p = _error(tmp_path, [ENTRY], replan_causes={"collision": 2})
    assert text == f'{p}:2: /replan_causes/collision: counts 2 "collision" replans, but replan_log has 1'
    text, p = _error(tmp_path, [ENTRY], replan_causes={})
    assert text.startswith(f'{p}:2: /replan_causes: counts 0 "collision" replans')
    text, p = _error(tmp_path, [ENTRY], replan_causes={"collision": 1, "ik": 0})
    assert text.startswith(f'{p}:2: /replan_causes/ik: expected one of unreachable')
    text, p = _error(tmp_path, "none")
    assert text.startswith(f"{p}:2: /replan_log: expected an array")
    ok = write_jsonl(tmp_path / "ok.jsonl", [header(), run(replans=1, replan_log=[ENTRY], replan_causes={"collision": 1})])
    assert load_results([ok]).runs[0].replan_log[0].cause == "collision"


def test_the_fixtures_agree_with_their_own_replan_causes():
    for path in REPLANS:
        for rec in read_records(path)[1:]:
            if "replan_log" in rec:
                counts = {}
                for e in rec["replan_log"]:
                    counts[e["cause"]] = counts.get(e["cause"], 0) + 1
                assert rec["replan_causes"] == counts and rec["replans"] == len(rec["replan_log"])

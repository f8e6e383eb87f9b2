"""replan_log in results records and the report's "Replan causes" section (replans.md)."""

import json
import os
import subprocess

import numpy as np
import pytest

from conftest import FIXTURES, MOTION, PAPER_DIR, TASK, cli, duet_binary, header, read_records, run, write_jsonl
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


# --- the failure atlas: replan_log[].contacts and .nearest ------------------------------------

Q = [0.1, -0.8, 0.2, -2.3, 0.3, 1.9, 0.7]
# 200 first contacts of 240 solutions: shelf 60 + 20 + 12 + 8 + 16 + 4 = 120, other arm 8, self 4, objects 40 + 28
ATLAS_A = {"step": 2, "robot": 1, "object": 4, "x": 0.1, "y": 0.3, "r": 0.03, "cause": "collision", "solutions": 240,
           "collisions": {"shelf": 120, "other_arm": 8, "self": 4, "objects": {"7": 40, "3": 28}},
           "contacts": {"link 5 / front edge of the floor": 60, "link 5 / floor": 20, "hand / object 7": 40,
                        "link 7 / object 3": 28, "link 6 / front edge of the left wall": 12, "link 6 / back wall": 8,
                        "link 4 / table": 16, "finger / robot 2": 8, "link 5 / hand": 4,
                        "carried object / front edge of the ceiling": 4},
           "nearest": {"q": Q, "contact": "link 7 / object 3"}}
# 200 first contacts of 250 solutions
ATLAS_B = {"step": 0, "robot": 2, "object": 2, "x": -0.2, "y": 0.1, "r": 0.03, "cause": "collision", "solutions": 250,
           "collisions": {"shelf": 104, "objects": {"2": 96}},
           "contacts": {"link 5 / floor": 100, "hand / object 2": 96, "link 6 / right wall": 4},
           "nearest": {"q": [-v for v in Q], "contact": "link 5 / floor"}}
OLD_COLLISION = {"step": 1, "robot": 2, "object": 6, "x": 0.0, "y": 0.2, "r": 0.03, "cause": "collision",
                 "solutions": 3, "collisions": {"shelf": 3}}  # an older build's entry: no atlas
UNREACHABLE = {"step": 3, "robot": 1, "object": 5, "x": 0.4, "y": 0.4, "r": 0.03, "cause": "unreachable",
               "solutions": 0, "collisions": {"objects": {}}}


def _atlas_results(tmp_path):
    recs = [header(),
            run(method="search", replans=2, replan_log=[ATLAS_A, UNREACHABLE],
                replan_causes={"collision": 1, "unreachable": 1}),
            run(method="greedy", replans=2, replan_log=[ATLAS_B, OLD_COLLISION], replan_causes={"collision": 2}),
            run(method="distance")]
    return load_results([write_jsonl(tmp_path / "atlas.jsonl", recs)])


def test_contacts_and_nearest_are_read_in_file_order_and_older_entries_have_none(tmp_path):
    data = _atlas_results(tmp_path)
    a, unreachable = data.runs[0].replan_log
    assert a.contacts == tuple(ATLAS_A["contacts"].items())
    assert a.nearest.q == tuple(Q) and a.nearest.contact == "link 7 / object 3"
    assert dict(a.collisions) == {"shelf": 120, "other_arm": 8, "self": 4, "object 3": 28, "object 7": 40}
    assert (unreachable.contacts, unreachable.nearest) == ((), None)
    b, old = data.runs[1].replan_log
    assert sum(n for _, n in b.contacts) == 200 and b.nearest.q == tuple(-v for v in Q)
    assert (old.contacts, old.nearest) == ((), None)
    for r in load_results(REPLANS).runs:  # files before the atlas read as before
        assert all(e.contacts == () and e.nearest is None for e in r.replan_log or ())


def test_atlas_columns_group_what_was_touched():
    from duet_analysis.replans import atlas_column, split_contact
    assert split_contact("link 5 / front edge of the floor") == ("link 5", "front edge of the floor")
    assert split_contact("robot 1 / robot 2") == ("robot 1", "robot 2")
    want = {"floor": "floor", "front edge of the floor": "front edge of the floor", "left wall": "walls",
            "front edge of the right wall": "walls", "back wall": "walls", "front edge of the back wall": "walls",
            "ceiling": "ceiling", "front edge of the ceiling": "ceiling", "table": "table", "object 7": "objects",
            "object 12": "objects", "robot 2": "other arm", "hand": "self", "link 3": "self", "finger": "self",
            "carried object": "self", "shelf": "other", "objects": "other"}
    assert {w: atlas_column(w) for w in want} == want


def test_the_atlas_tables_give_each_pieces_share_of_the_first_contacts(tmp_path):
    from duet_analysis.replans import failure_atlas
    data = _atlas_results(tmp_path)
    fa = failure_atlas(data)
    assert (fa.contacts.total, fa.contacts.replans, fa.collision_replans, fa.without_contacts) == (400, 2, 3, 1)
    assert fa.contacts.counts["link 5"] == {"front edge of the floor": 60, "floor": 120, "self": 4}
    assert fa.contacts.counts["hand"] == {"objects": 136}
    assert (fa.nearest.total, fa.nearest.replans) == (2, 2)
    lines = render_replans(data).splitlines()
    assert "## Failure atlas" in lines
    i = lines.index("## Failure atlas")
    assert lines[i + 2].startswith("What touched what first, over the collision replans' `contacts` (all sizes and "
                                   "methods together): 400 first contacts of the colliding IK solutions of 2 "
                                   "collision replans.")
    assert lines[i + 4] == ("1 of the 3 collision replans carry no `contacts` (results of an older build) and are "
                            "not counted.")
    table = lines[i + 6:i + 17]
    assert table == [
        "| piece \\ touched | floor | front edge of the floor | walls | ceiling | table | objects | other arm | self | all |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        "| link 4 | – | – | – | – | 4.0 | – | – | – | 4.0 |",
        "| link 5 | 30.0 | 15.0 | – | – | – | – | – | 1.0 | 46.0 |",
        "| link 6 | – | – | 6.0 | – | – | – | – | – | 6.0 |",
        "| link 7 | – | – | – | – | – | 7.0 | – | – | 7.0 |",
        "| hand | – | – | – | – | – | 34.0 | – | – | 34.0 |",
        "| finger | – | – | – | – | – | – | 2.0 | – | 2.0 |",
        "| carried object | – | – | – | 1.0 | – | – | – | – | 1.0 |",
        "| all | 30.0 | 15.0 | 6.0 | 1.0 | 4.0 | 41.0 | 2.0 | 1.0 | 100.0 |",
        "",
    ]
    j = lines.index(table[0], i + 7)  # the nearest solutions' table: one contact per replan
    assert "counted the same way over 2 collision replans" in lines[j - 2]
    assert lines[j + 2:j + 5] == ["| link 5 | 50.0 | – | – | – | – | – | – | – | 50.0 |",
                                  "| link 7 | – | – | – | – | – | 50.0 | – | – | 50.0 |",
                                  "| all | 50.0 | – | – | – | – | 50.0 | – | – | 100.0 |"]
    assert "### Failure atlas" in render_replans(data, "##").splitlines()  # the report's section


def test_an_unknown_kind_of_contact_gets_an_other_column_and_no_atlas_without_contacts(tmp_path):
    entry = dict(ATLAS_B, contacts={"link 5 / floor": 3, "robot 1 / shelf": 1})
    rec = run(replans=1, replan_log=[entry])
    lines = render_replans(load_results([write_jsonl(tmp_path / "o.jsonl", [header(), rec])])).splitlines()
    head = "| piece \\ touched | floor | front edge of the floor | walls | ceiling | table | objects | other arm | self | other | all |"
    assert head in lines
    assert "| robot 1 | – | – | – | – | – | – | – | – | 25.0 | 25.0 |" in lines  # a piece not of the arm: last
    assert "Failure atlas" not in render_replans(load_results(REPLANS))
    old = run(replans=1, replan_log=[OLD_COLLISION])
    assert "Failure atlas" not in render_replans(load_results([write_jsonl(tmp_path / "n.jsonl", [header(), old])]))


def _atlas_with(**kw):
    e = json.loads(json.dumps(ENTRY))  # 37 solutions, 37 first contacts by blocker
    e.update(kw)
    return {k: v for k, v in e.items() if v is not None}


@pytest.mark.parametrize("entry,pointer,message", [
    (_atlas_with(contacts=[["hand / object 3", 2]]), "/replan_log/0/contacts",
     'expected an object ("PIECE / WHAT" → count), found an array'),
    (_atlas_with(cause="unreachable", collisions=None, contacts={"hand / object 3": 2}), "/replan_log/0/contacts",
     'counts first contacts, but the cause is "unreachable", not "collision"'),
    (_atlas_with(contacts={"hand-object 3": 2}), "/replan_log/0/contacts/hand-object 3",
     'expected a contact "PIECE / WHAT" as the key, found "hand-object 3"'),
    (_atlas_with(contacts={"link 5 / floor": 0}), "/replan_log/0/contacts/link 5 ~1 floor",
     "expected an integer >= 1, found 0"),
    (_atlas_with(contacts={"link 5 / floor": 2.5}), "/replan_log/0/contacts/link 5 ~1 floor",
     "expected an integer, found 2.5"),
    (_atlas_with(contacts={"link 5 / floor": 30, "hand / object 3": 8}), "/replan_log/0/contacts",
     "counts 38 first contacts, more than the 37 solutions"),
    (_atlas_with(nearest=[1]), "/replan_log/0/nearest", 'expected an object {"q", "contact"}, found an array'),
    (_atlas_with(cause="no_path", collisions=None, nearest={"q": Q, "contact": "hand / table"}),
     "/replan_log/0/nearest", 'is the nearest colliding solution, but the cause is "no_path", not "collision"'),
    (_atlas_with(nearest={"q": Q[:6], "contact": "hand / table"}), "/replan_log/0/nearest/q",
     "expected 7 joint values, found 6"),
    (_atlas_with(nearest={"q": Q[:3] + [12.5] + Q[4:], "contact": "hand / table"}), "/replan_log/0/nearest/q/3",
     "expected a joint value in [-10, 10] rad, found 12.5"),
    (_atlas_with(nearest={"q": [-11] + Q[1:], "contact": "hand / table"}), "/replan_log/0/nearest/q/0",
     "expected a joint value in [-10, 10] rad, found -11"),
    (_atlas_with(nearest={"q": ["a"] + Q[1:], "contact": "hand / table"}), "/replan_log/0/nearest/q/0",
     "expected a number, found a string"),
    (_atlas_with(nearest={"q": Q}), "/replan_log/0/nearest", 'missing key "contact"'),
    (_atlas_with(nearest={"q": Q, "contact": "hand"}), "/replan_log/0/nearest/contact",
     'expected a contact "PIECE / WHAT", found "hand"'),
    (_atlas_with(nearest={"q": Q, "contact": 3}), "/replan_log/0/nearest/contact", "expected a string, found 3"),
])
def test_bad_atlas_entries_give_one_line_naming_the_pointer(tmp_path, entry, pointer, message):
    text, p = _error(tmp_path, [entry])
    assert text.startswith(f"{p}:2: {pointer}: "), text
    assert message in text and "\n" not in text


def test_a_huge_joint_value_is_not_finite(tmp_path):
    q = [0.987654321] + Q[1:]
    rec = json.dumps(run(replans=1, replan_log=[_atlas_with(nearest={"q": q, "contact": "hand / table"})]))
    assert rec.count("0.987654321") == 1
    rec = rec.replace("0.987654321", "1e400")  # parsed as infinity
    p = write_jsonl(tmp_path / "r.jsonl", [header(), rec])
    with pytest.raises(InputError) as e:
        load_results([p])
    assert str(e.value).startswith(f"{p}:2: /replan_log/0/nearest/q/0: expected a finite number")


def test_a_real_run_writes_an_atlas_that_agrees_with_its_blocker_counts(tmp_path):
    """The duet binary's records (the paper preset, 2 instances of 20 objects, seed 2: collision replans)
    load with their atlas, which counts every colliding solution once, as `collisions` does."""
    duet = duet_binary()
    if duet is None:
        pytest.skip("no duet binary (set DUET_BINARY or build build/experiments/duet)")
    inst, results = tmp_path / "i.json", tmp_path / "r.jsonl"
    subprocess.run([duet, "generate", "--scene", "paper", "--objects", "20", "--count", "2", "--seed", "2",
                    "--out", str(inst)], check=True, capture_output=True, timeout=120)
    subprocess.run([duet, "run", "--instances", str(inst), "--methods", "search,greedy", "--no-progress",
                    "--out", str(results)], check=True, capture_output=True, timeout=300)
    data = load_results([str(results)])
    entries = [e for r in data.runs for e in r.replan_log or () if e.contacts]
    assert entries, "this run has no collision replan with contacts any more: pick another seed"
    for e in entries:
        assert e.cause == "collision" and e.nearest is not None and " / " in e.nearest.contact
        assert sum(n for _, n in e.contacts) == sum(n for _, n in e.collisions) <= e.solutions
        objects = {}
        for key, n in e.contacts:
            what = key.split(" / ", 1)[1]
            if what.startswith("object "):
                objects[what] = objects.get(what, 0) + n
        assert objects == {k: n for k, n in e.collisions if k.startswith("object ")}
    assert "## Failure atlas" in render_replans(data).splitlines()

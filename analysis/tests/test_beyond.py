"""analysis/beyond.py on hand-made results whose answers are known: the reductions, their pairing,
verdicts, the three-against-two comparison, and bad input."""

import json
import os

from conftest import ANALYSIS, METHODS, cli, header, run, write_jsonl

from duet_analysis.beyond import reduction, verdict
from duet_analysis.results import load_results

SCRIPT = os.path.join(ANALYSIS, "beyond.py")
SIX = METHODS + [{"label": "SEARCH-L", "name": "search-l", "offline": True},
                 {"label": "MAKESPAN", "name": "makespan", "offline": True}]


def protocol(folder, makespans, n_list=(12, 16, 20), count=20):
    """results-nN.jsonl with makespans[method](i) for instance i; failures where it returns None."""
    paths = []
    for n in n_list:
        recs = [header(objects=n, methods=SIX)]
        for i in range(count):
            for m in SIX:
                v = makespans[m["name"]](i)
                recs.append(run(instance=f"i{i}", method=m["name"], objects=n, success=v is not None, makespan=v))
        paths.append(write_jsonl(folder / f"results-n{n}.jsonl", recs))
    return paths


def test_reduction_pairs_successes_and_is_the_papers_ratio(tmp_path):
    # MAKESPAN is 10 % shorter than DISTANCE on every instance; instance 0 fails for DISTANCE.
    base = {m["name"]: (lambda i: 10.0 + i) for m in SIX}
    base["makespan"] = lambda i: 0.9 * (10.0 + i)
    base["distance"] = lambda i: None if i == 0 else 10.0 + i
    data = load_results(protocol(tmp_path, base))
    r = reduction(data, 20, "makespan", "distance")
    assert r["pairs"] == 19
    assert abs(r["reduction"] - 0.1) < 1e-12
    assert r["ci95"][0] > 0.09 and r["ci95"][1] < 0.11 + 1e-12
    assert verdict(r) == "shorter"
    same = reduction(data, 20, "search-l", "search")
    assert same["reduction"] == 0.0 and same["p"] == 1.0 and verdict(same) == "no clear difference"
    longer = reduction(data, 20, "search", "makespan")
    assert verdict(longer) == "longer"


def test_report_and_three_arms(tmp_path):
    k300 = tmp_path / "k300"
    k300.mkdir()
    protocol(k300, {m["name"]: (lambda i: 10.0 + (i % 3)) for m in SIX})
    three = tmp_path / "three"
    three.mkdir()
    for level in ("task", "motion"):
        for arms, scale in (("three", 0.8), ("two", 1.0)):
            for n in (12, 16, 20):
                recs = [header(objects=n, methods=SIX, motion="none" if level == "task" else "rrtconnect")]
                for i in range(10):
                    for m in SIX:
                        mk = None if level == "task" else scale * (10.0 + i)
                        recs.append(run(instance=f"i{i}", method=m["name"], objects=n, makespan=mk))
                write_jsonl(three / f"{level}-{arms}-n{n}.jsonl", recs)
    out = tmp_path / "out"
    r = cli(["--out", str(out), "--k300", str(k300), "--three", str(three)], script=SCRIPT)
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "beyond.json").read_text())
    pairs = doc["three"]["three_vs_two"]
    assert len(pairs) == 3 * 6 and all(abs(p["reduction"] - 0.2) < 1e-12 and p["pairs"] == 10 for p in pairs)
    assert all(p["reduction"] == 0.0 for p in doc["k300"]["reductions"])
    text = (out / "beyond.md").read_text()
    assert "| 20 | MAKESPAN | DISTANCE | 20 |" in text
    for f in ("k300-reductions.png", "three-arms.svg"):
        assert (out / f).stat().st_size > 1000


def test_bad_input_is_one_line_and_writes_nothing(tmp_path):
    k300 = tmp_path / "k300"
    k300.mkdir()
    write_jsonl(k300 / "results-n12.jsonl", [header(objects=12, methods=SIX), run(objects=12)])
    out = tmp_path / "out"
    r = cli(["--out", str(out), "--k300", str(k300)], script=SCRIPT)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "results-n16.jsonl" in r.stderr
    assert not out.exists()
    r = cli(["--out", str(out)], script=SCRIPT)
    assert r.returncode == 2 and "nothing to report" in r.stderr

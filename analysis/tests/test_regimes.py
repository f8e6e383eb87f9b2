"""The regime report of `duet study` (regimes.py): claims decided per cell, numbers against direct
computations, byte-identical outputs, and bad input (one line, exit 2, nothing written).

Hand-made study folders (instances files that carry only what the report reads, results files from
conftest's helpers) pin the verdicts exactly; study folders made with the real duet tool (skipped
when it is not built) pin the numbers against the files."""

import copy
import json
import os
import subprocess

import numpy as np
import pytest

from conftest import REGIMES_SCRIPT, cli, duet_binary, header, run, write_jsonl
from duet_analysis import regimes

METHODS = ("search", "greedy", "distance", "random")


# --- hand-made study folders ---------------------------------------------------------------------


def _instances(ids, objects, draws=None):
    gen = {"seed": 1, "objects": objects, "count": len(ids)}
    if draws is not None:
        gen["draws"] = draws
    return {"format": "duet.instances/1", "scene": {}, "generator": gen,
            "instances": [{"id": i, "seed": 1, "target": 0, "objects": []} for i in ids]}


def _write_cell(folder, cid, objects, scaling, per_method, motion, draws):
    """per_method[method] = [(success, switches, relocated, makespan), ...], one per instance i0, i1, ..."""
    os.makedirs(os.path.join(folder, cid), exist_ok=True)
    n_inst = len(next(iter(per_method.values())))
    ids = [f"i{k}" for k in range(n_inst)]
    inst = f"{cid}/instances-n{objects}-v{scaling:g}.json"
    res = f"{cid}/results-n{objects}-v{scaling:g}.jsonl"
    with open(os.path.join(folder, inst), "w") as f:
        json.dump(_instances(ids, objects, draws), f)
    h = header(objects, "rrtconnect" if motion else "none")
    h["header"]["instances"]["generator"]["count"] = n_inst
    records = [h]
    for i, iid in enumerate(ids):
        for m, rows in per_method.items():
            ok, sw, k, ms = rows[i]
            records.append(run(iid, m, objects, success=ok, switches=sw, relocated=k,
                               makespan=ms if motion else None))
    write_jsonl(os.path.join(folder, res), records)
    return {"objects": objects, "velocity_scaling": scaling, "instances": inst, "results": res}


def _rows(spec, n=4):
    """spec: (success, switches, relocated, makespan) for every instance, or a list of them."""
    return spec if isinstance(spec, list) else [spec] * n


# SEARCH's switching rate 1.0 against 0 (DISTANCE) and 0 or 0.5 (RANDOM), 30 % shorter: every claim holds.
GOOD = {"search": _rows((True, 2, 3, 7.0)), "greedy": _rows((True, 1, 3, 9.0)),
        "distance": _rows((True, 0, 3, 10.0)),
        "random": [(True, 0, 3, 10.0), (True, 1, 3, 10.0), (True, 0, 3, 10.0), (True, 1, 3, 10.0)]}
# SEARCH never switches, relocates one more and is 20 % slower: every claim fails.
BAD = {"search": _rows((True, 0, 4, 12.0)), "greedy": _rows((True, 2, 3, 10.0)),
       "distance": _rows((True, 2, 3, 10.0)), "random": _rows((True, 2, 3, 10.0))}
# Differences of both signs: C1 and C4 undecided, C3 holds (SEARCH relocates one more or one fewer);
# GREEDY equal to SEARCH (C2 holds); C5 falls short.
MIXED = {"search": [(True, 3, 4, 10.0), (True, 0, 2, 10.0)] * 2, "greedy": [(True, 3, 4, 10.0), (True, 0, 2, 10.0)] * 2,
         "distance": [(True, 0, 3, 8.0), (True, 2, 3, 12.0)] * 2, "random": [(True, 0, 3, 8.0), (True, 2, 3, 12.0)] * 2}
# SEARCH succeeds on one instance only: one pair, too few to judge anything.
FEW = {"search": [(True, 2, 3, 7.0)] + [(False, 0, 1, None)] * 3, "greedy": _rows((True, 1, 3, 9.0)),
       "distance": _rows((True, 0, 3, 10.0)), "random": _rows((True, 0, 3, 10.0))}

DRAWS = {"total": 50, "accepted": 4, "infeasible": 5, "trivial": 40, "no_target": 1}


def make_study(folder, cells=None, motion=True, scalings=(1.0,), objects=12, axes=None, draws=DRAWS):
    cells = cells if cells is not None else {"good": GOOD, "bad": BAD, "mixed": MIXED, "few": FEW}
    os.makedirs(folder, exist_ok=True)
    study = {"format": "duet.study/1", "plan": {"name": "test plan", "count": 4}, "objects": [objects],
             "velocity_scalings": list(scalings), "methods": list(METHODS),
             "motion": "rrtconnect" if motion else "none",
             "axes": axes if axes is not None else
             [{"name": "rule", "key": "objects.rule",
               "values": [{"label": c, "x": None, "cell": c} for c in cells]}],
             "cells": [{"id": c, "files": [_write_cell(folder, c, objects, v, per, motion, draws) for v in scalings]}
                       for c, per in cells.items()]}
    with open(os.path.join(folder, "study.json"), "w") as f:
        json.dump(study, f, indent=1)
    return str(folder)


def _files(folder):
    return {name: open(os.path.join(folder, name), "rb").read() for name in sorted(os.listdir(folder))}


@pytest.fixture(scope="module")
def hand_study(tmp_path_factory):
    folder = make_study(str(tmp_path_factory.mktemp("hand") / "study"))
    files = regimes.build(folder)
    return folder, files, json.loads(files["regimes.json"])


def _claim(doc, cid):
    return next(c for c in doc["claims"] if c["id"] == cid)


# --- claims, exactly ---------------------------------------------------------------------------


def test_claim_verdicts_per_cell(hand_study):
    _, _, doc = hand_study
    verdicts = {c["cell"]: c["claims"] for c in doc["cells"]}
    assert verdicts["good"] == {"C1": "holds", "C2": "holds", "C3": "holds", "C4": "holds", "C5": "holds"}
    assert verdicts["bad"] == {k: "does_not_hold" for k in ("C1", "C2", "C3", "C4", "C5")}
    assert verdicts["mixed"] == {"C1": "undecided", "C2": "holds", "C3": "holds", "C4": "undecided",
                                 "C5": "does_not_hold"}
    assert verdicts["few"] == {k: "too_few_pairs" for k in ("C1", "C2", "C3", "C4", "C5")}


def test_claim_lines_name_the_cells(hand_study):
    _, files, doc = hand_study
    lines = {c["id"]: c["line"] for c in doc["claims"]}
    assert lines["C1"] == ("C1 SEARCH switches more than DISTANCE and RANDOM: holds in 1 of 4 cells; does not hold "
                           "in: rule=bad (N=12); undecided (a CI contains 0) in: rule=mixed (N=12); too few pairs "
                           "(< 2) in: rule=few (N=12)")
    assert lines["C5"] == ("C5 the makespan reductions reach the paper's (27.3 % vs DISTANCE, 22.9 % vs RANDOM): "
                           "holds in 1 of 4 cells; does not hold in: rule=bad (N=12), rule=mixed (N=12); too few "
                           "pairs (< 2) in: rule=few (N=12)")
    claims_md = files["claims.md"].decode()
    report_md = files["regimes.md"].decode()
    for line in lines.values():
        assert f"- {line}\n" in claims_md and f"- {line}\n" in report_md
    assert "both methods succeeded" in claims_md


def test_claim_that_must_fail_fails_by_its_ci(tmp_path):
    """SEARCH relocates 0.5 more objects in every pair but one: C3's CI lies above 0, and the verdict follows
    the interval's lower end alone (a single non-positive pair cannot make it hold)."""
    per = copy.deepcopy(GOOD)
    per["search"] = [(True, 2, 4, 7.0)] * 7 + [(True, 2, 3, 7.0)]
    for m in ("greedy", "distance", "random"):
        per[m] = _rows(per[m][0], 8)
    doc = json.loads(regimes.build(make_study(str(tmp_path / "s"), {"c": per}))["regimes.json"])
    cell = doc["cells"][0]
    rel = {p["method"]: p for p in cell["relocated"]}
    assert rel["distance"]["mean_difference"] == pytest.approx(7 / 8)
    assert rel["distance"]["ci95"][0] > 0
    assert cell["claims"]["C3"] == "does_not_hold"
    assert cell["claims"]["C1"] == "holds"


def test_ties_and_a_contradiction_beside_too_few_pairs(tmp_path):
    """Equal switching everywhere: the CI is [0, 0], so C1 (above 0) is undecided and C2 (not below 0) holds.
    DISTANCE switching more decides C1 against SEARCH even though RANDOM has too few pairs."""
    tie = {m: _rows((True, 1, 3, 10.0)) for m in METHODS}
    worse = copy.deepcopy(GOOD)
    worse["search"] = _rows((True, 1, 3, 7.0))
    worse["distance"] = _rows((True, 2, 3, 10.0))
    worse["random"] = [(True, 0, 3, 10.0)] + [(False, 0, 1, None)] * 3
    spread = copy.deepcopy(GOOD)  # a 30 % reduction whose CI reaches from 0 past the paper's values
    spread["distance"] = spread["random"] = [(True, 0, 3, 7.0), (True, 0, 3, 13.0)] * 2
    doc = json.loads(regimes.build(make_study(str(tmp_path / "s"), {"tie": tie, "worse": worse, "spread": spread}))
                     ["regimes.json"])
    cells = {c["cell"]: c for c in doc["cells"]}
    lo, hi = {p["method"]: p["ci95"] for p in cells["spread"]["makespan_reduction"]}["distance"]
    assert lo <= 0 < 0.273 < hi
    assert cells["spread"]["claims"]["C4"] == "undecided" and cells["spread"]["claims"]["C5"] == "holds"
    assert {p["method"]: p["ci95"] for p in cells["tie"]["switching_rate"]}["distance"] == [0.0, 0.0]
    assert cells["tie"]["claims"]["C1"] == "undecided" and cells["tie"]["claims"]["C2"] == "holds"
    assert cells["tie"]["claims"]["C4"] == "undecided" and cells["tie"]["claims"]["C5"] == "does_not_hold"
    assert cells["worse"]["claims"]["C1"] == "does_not_hold"
    assert cells["worse"]["claims"]["C4"] == "too_few_pairs"  # DISTANCE supports, RANDOM has one pair


def test_task_level_study_leaves_the_motion_claims_unchecked(tmp_path):
    files = regimes.build(make_study(str(tmp_path / "s"), {"good": GOOD, "bad": BAD}, motion=False))
    doc = json.loads(files["regimes.json"])
    c4 = _claim(doc, "C4")
    assert not c4["checked"] and "task-level" in c4["line"]
    assert set(doc["cells"][0]["claims"]) == {"C1", "C2", "C3"}
    assert "makespan_reduction" not in doc["cells"][0]
    assert "reduction vs" not in files["regimes.md"].decode()


def test_a_study_without_greedy_does_not_check_c2(tmp_path):
    cells = {"good": {m: v for m, v in GOOD.items() if m != "greedy"}}
    folder = make_study(str(tmp_path / "s"), cells)
    with open(os.path.join(folder, "study.json")) as f:
        study = json.load(f)
    study["methods"] = ["search", "distance", "random"]
    with open(os.path.join(folder, "study.json"), "w") as f:
        json.dump(study, f)
    doc = json.loads(regimes.build(folder)["regimes.json"])
    assert _claim(doc, "C2")["line"] == "C2 GREEDY does not switch more than SEARCH: not checked: the study has no GREEDY"
    assert _claim(doc, "C3")["checked"]  # against DISTANCE and RANDOM, those the study has
    assert doc["cells"][0]["claims"]["C3"] == "holds"


# --- numbers against direct computations -----------------------------------------------------


def _percentile_ci(d):
    d = np.asarray(d, dtype=float)
    idx = np.random.default_rng(2022).integers(0, d.size, size=(10_000, d.size))
    return np.percentile(d[idx].mean(axis=1), [2.5, 97.5])


def test_bootstrap_ci_matches_a_direct_numpy_computation(hand_study):
    _, _, doc = hand_study
    mixed = next(c for c in doc["cells"] if c["cell"] == "mixed")
    sw = {p["method"]: p for p in mixed["switching_rate"]}
    lo, hi = _percentile_ci([100.0, -100.0, 100.0, -100.0])
    assert sw["distance"]["ci95"] == pytest.approx([lo, hi], rel=1e-9, abs=1e-9)
    assert lo < 0 < hi
    red = {p["method"]: p for p in mixed["makespan_reduction"]}
    s, o = np.full(4, 10.0), np.array([8.0, 12.0, 8.0, 12.0])
    idx = np.random.default_rng(2022).integers(0, 4, size=(10_000, 4))
    ratios = (o[idx].mean(axis=1) - s[idx].mean(axis=1)) / o[idx].mean(axis=1)
    assert red["distance"]["ci95"] == pytest.approx(list(np.percentile(ratios, [2.5, 97.5])), rel=1e-9)
    assert red["distance"]["reduction"] == pytest.approx(0.0, abs=1e-12)
    good = next(c for c in doc["cells"] if c["cell"] == "good")
    assert {p["method"]: p["ci95"] for p in good["makespan_reduction"]}["random"] == pytest.approx([0.3, 0.3])


def test_cell_numbers_and_infeasible_fraction(hand_study):
    _, files, doc = hand_study
    good = next(c for c in doc["cells"] if c["cell"] == "good")
    assert good["methods"]["search"]["switching_rate"]["mean"] == pytest.approx(100.0)
    assert good["methods"]["random"]["switching_rate"]["mean"] == pytest.approx(25.0)
    assert good["infeasible_fraction"] == pytest.approx(0.1) and good["trivial_fraction"] == pytest.approx(0.8)
    assert good["all_succeeded"] == 4 and good["instances"] == 4
    few = next(c for c in doc["cells"] if c["cell"] == "few")
    assert few["all_succeeded"] == 1 and few["methods"]["search"]["success_rate"]["mean"] == pytest.approx(25.0)
    md = files["regimes.md"].decode()
    assert "| good | 12 | 4/4 | 3.00 | 100 | 50.0 | 0 | 25.0 | 10.0 | 100 | 100 | 100 | 100 | 30.0 % [30.0 %, " \
           "30.0 %] | 30.0 % [30.0 %, 30.0 %] | C1 ✓ C2 ✓ C3 ✓ C4 ✓ C5 ✓ |" in md


def test_missing_draws_are_shown_as_unknown(tmp_path):
    files = regimes.build(make_study(str(tmp_path / "s"), {"good": GOOD}, draws=None))
    doc = json.loads(files["regimes.json"])
    assert doc["cells"][0]["draws"] is None and doc["cells"][0]["infeasible_fraction"] is None
    assert "| good | 12 | 4/4 | 3.00 | 100 | 50.0 | 0 | 25.0 | – |" in files["regimes.md"].decode()


def test_shared_cells_count_once_and_are_named_by_every_axis(tmp_path):
    axes = [{"name": "width", "key": "objects.rule_width",
             "values": [{"label": "0.03", "x": 0.03, "cell": "good"}, {"label": "0.06", "x": 0.06, "cell": "bad"}]},
            {"name": "separation", "key": "layout.node_separation",
             "values": [{"label": "0.5", "x": 0.5, "cell": "good"}]}]
    files = regimes.build(make_study(str(tmp_path / "s"), {"good": GOOD, "bad": BAD}, axes=axes,
                                     scalings=(1.0, 0.5)))
    doc = json.loads(files["regimes.json"])
    assert len(doc["cells"]) == 4  # two scenes × one N × two scalings, the shared scene once
    assert _claim(doc, "C1")["line"] == ("C1 SEARCH switches more than DISTANCE and RANDOM: holds in 2 of 4 cells; "
                                         "does not hold in: width=0.06 (N=12 at v=1, 0.5)")
    assert next(c for c in doc["cells"] if c["cell"] == "good")["name"] == "width=0.03 / separation=0.5"
    assert sorted(n for n in files if n.endswith(".png")) == ["separation-v0.5.png", "separation-v1.png",
                                                              "width-v0.5.png", "width-v1.png"]


# --- the command line: outputs, determinism, bad input -----------------------------------------


def test_cli_writes_the_report_byte_identically(tmp_path):
    make_study(str(tmp_path / "study"), {"good": GOOD, "mixed": MIXED})
    outs = []
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = tmp_path / f"out{seed}"
        proc = subprocess.run(["/usr/bin/python3", REGIMES_SCRIPT, "--study", "study", "--out", str(out)],
                              cwd=str(tmp_path), env=env, capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stderr
        assert proc.stderr == ""
        outs.append(_files(str(out)))
    assert outs[0] == outs[1]
    assert sorted(outs[0]) == ["claims.md", "regimes.json", "regimes.md", "rule.png", "rule.svg"]
    assert outs[0]["rule.png"].startswith(b"\x89PNG") and b"Software" not in outs[0]["rule.png"]
    assert b"<dc:date>" not in outs[0]["rule.svg"]
    assert b"![rule](rule.png)" in outs[0]["regimes.md"]
    doc = json.loads(outs[0]["regimes.json"])
    assert outs[0]["regimes.json"] == (json.dumps(doc, indent=1, sort_keys=True, ensure_ascii=False) + "\n").encode()
    assert doc["study"]["plan"] == {"name": "test plan", "count": 4}


def test_default_out_is_the_study_report_folder(tmp_path):
    folder = make_study(str(tmp_path / "study"), {"good": GOOD}, motion=False)
    assert regimes.main(["--study", folder]) == 0
    assert sorted(os.listdir(os.path.join(folder, "report"))) == ["claims.md", "regimes.json", "regimes.md",
                                                                   "rule.png", "rule.svg"]


def _edit_json(path, edit):
    with open(path) as f:
        doc = json.load(f)
    edit(doc)
    with open(path, "w") as f:
        json.dump(doc, f)


def _drop_method_from_header(folder):
    path = os.path.join(folder, "good", "results-n12-v1.jsonl")
    with open(path) as f:
        lines = [json.loads(line) for line in f]
    lines[0]["header"]["methods"] = [m for m in lines[0]["header"]["methods"] if m["name"] != "random"]
    write_jsonl(path, [lines[0]] + [r for r in lines[1:] if r["method"] != "random"])


def _drop_one_run(folder):
    path = os.path.join(folder, "good", "results-n12-v1.jsonl")
    with open(path) as f:
        lines = [json.loads(line) for line in f]
    write_jsonl(path, [r for r in lines if not (r.get("instance") == "i2" and r.get("method") == "greedy")])


BAD_INPUTS = [
    ("missing results file", lambda d: os.remove(os.path.join(d, "good", "results-n12-v1.jsonl")),
     "good/results-n12-v1.jsonl: (document): cannot open the file"),
    ("wrong format", lambda d: _edit_json(os.path.join(d, "study.json"), lambda s: s.update(format="duet.study/0")),
     'study.json: /format: expected "duet.study/1", found "duet.study/0"'),
    ("axis names an unknown cell",
     lambda d: _edit_json(os.path.join(d, "study.json"),
                          lambda s: s["axes"][0]["values"].append({"label": "x", "x": None, "cell": "nowhere"})),
     'study.json: /axes/0/values/2/cell: names the cell "nowhere", which /cells lacks'),
    ("results file lacks a method", _drop_method_from_header,
     'good/results-n12-v1.jsonl:1: /header/methods: lacks the study\'s method "random"'),
    ("a method misses an instance", _drop_one_run,
     'good/results-n12-v1.jsonl: (document): no run of method "greedy" on instance "i2"'),
    ("missing (N, scaling) file",
     lambda d: _edit_json(os.path.join(d, "study.json"), lambda s: s["cells"][1].update(files=[])),
     "study.json: /cells/1/files: no file for N = 12 at velocity scaling 1"),
    ("instances of another N",
     lambda d: _edit_json(os.path.join(d, "bad", "instances-n12-v1.json"),
                          lambda s: s["generator"].update(objects=16)),
     "bad/instances-n12-v1.json: /generator/objects: 16 differs from study.json's N (12) for this file"),
    ("draws without a count",
     lambda d: _edit_json(os.path.join(d, "bad", "instances-n12-v1.json"),
                          lambda s: s["generator"]["draws"].pop("infeasible")),
     'bad/instances-n12-v1.json: /generator/draws: missing key "infeasible"'),
    ("a path out of the study folder",
     lambda d: _edit_json(os.path.join(d, "study.json"),
                          lambda s: s["cells"][0]["files"][0].update(results="../elsewhere.jsonl")),
     "study.json: /cells/0/files/0/results: expected a path inside the study folder"),
    ("motion disagrees", lambda d: _edit_json(os.path.join(d, "study.json"), lambda s: s.update(motion="none")),
     'good/results-n12-v1.jsonl:1: /header/parameters/motion: is "rrtconnect", but study.json\'s motion is "none"'),
]


@pytest.mark.parametrize("what,spoil,message", BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, what, spoil, message):
    folder = make_study(str(tmp_path / "study"), {"good": GOOD, "bad": BAD})
    spoil(folder)
    out = tmp_path / "out"
    assert regimes.main(["--study", folder, "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"regimes: {folder}/"), lines[0]
    assert message in lines[0], lines[0]
    assert not out.exists()
    assert not os.path.exists(os.path.join(folder, "report"))
    assert not [n for n in os.listdir(str(tmp_path)) if n.startswith(".duet-analysis-")]


def test_bad_option_and_out_naming_a_file(tmp_path):
    folder = make_study(str(tmp_path / "study"), {"good": GOOD})
    proc = cli(["--out", str(tmp_path / "o")], script=REGIMES_SCRIPT)
    assert proc.returncode == 2 and proc.stderr.startswith("regimes: ") and len(proc.stderr.splitlines()) == 1
    (tmp_path / "file").write_text("x")
    proc = cli(["--study", folder, "--out", str(tmp_path / "file")], script=REGIMES_SCRIPT)
    assert proc.returncode == 2
    assert proc.stderr == f"regimes: {tmp_path / 'file'}: (document): exists and is not a folder (--out)\n"


# --- study folders made with the real tool ----------------------------------------------------

DUET = duet_binary()
needs_duet = pytest.mark.skipif(DUET is None, reason="the duet binary is not built (build/experiments/duet)")


def _duet(*args):
    proc = subprocess.run([DUET] + [str(a) for a in args], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc


def _real_study(folder, motion, objects, scalings, count, radii):
    """Scenes that differ in tgraph.gripper_radius; draws set by hand in the first cell's instances files
    and removed from the others' (whether or not this build of the tool writes them)."""
    os.makedirs(folder)
    # The first preset: its rule is `disc`, whose parameter the axis varies.
    _duet("generate", "--scene", "paper-v1", "--objects", 12, "--count", 1, "--seed", 1, "--out", folder / "paper.json")
    with open(folder / "paper.json") as f:
        paper_scene = json.load(f)["scene"]
    cells = []
    for c, radius in enumerate(radii):
        cid = f"gripper-radius-{c}"
        os.makedirs(folder / cid)
        files = []
        for v in scalings:
            scene = copy.deepcopy(paper_scene)
            scene["tgraph"]["gripper_radius"] = radius
            scene["limits"]["velocity_scaling"] = scene["limits"]["acceleration_scaling"] = v
            with open(folder / cid / f"scene-v{v:g}.json", "w") as f:
                json.dump(scene, f)
            for n in objects:
                inst, res = f"{cid}/instances-n{n}-v{v:g}.json", f"{cid}/results-n{n}-v{v:g}.jsonl"
                _duet("generate", "--scene", folder / cid / f"scene-v{v:g}.json", "--objects", n, "--count", count,
                      "--seed", 5, "--out", folder / inst)
                _duet("run", "--instances", folder / inst, "--motion", motion, "--workers", 1, "--no-progress",
                      "--out", folder / res)
                draws = {"total": 2 * count, "accepted": count, "infeasible": count // 2, "trivial": count // 2,
                         "no_target": count - 2 * (count // 2)}
                _edit_json(folder / inst, lambda d: d["generator"].update(draws=draws) if c == 0
                           else d["generator"].pop("draws", None))
                files.append({"objects": n, "velocity_scaling": v, "instances": inst, "results": res})
        cells.append({"id": cid, "files": files})
    study = {"format": "duet.study/1", "plan": {"axes": {"tgraph.gripper_radius": radii}}, "objects": objects,
             "velocity_scalings": scalings, "methods": list(METHODS), "motion": motion,
             "axes": [{"name": "gripper radius", "key": "tgraph.gripper_radius",
                       "values": [{"label": f"{r:.2f}", "x": r, "cell": f"gripper-radius-{c}"}
                                  for c, r in enumerate(radii)]}],
             "cells": cells}
    with open(folder / "study.json", "w") as f:
        json.dump(study, f, indent=1)
    return folder


def _raw_runs(path):
    with open(path) as f:
        return [json.loads(line) for line in f][1:]


def _pairs(runs, other, key):
    by = {(r["instance"], r["method"]): r for r in runs}
    out = []
    for (iid, m), s in sorted(by.items()):
        o = by.get((iid, other))
        if m != "search" or o is None or not (s["success"] and o["success"]):
            continue
        if s.get(key) is None or o.get(key) is None:
            continue
        out.append((s[key], o[key]))
    return np.array(out, dtype=float).reshape(-1, 2)


@pytest.fixture(scope="module")
def real_task(tmp_path_factory):
    if DUET is None:
        pytest.skip("the duet binary is not built")
    folder = _real_study(tmp_path_factory.mktemp("real") / "task", "none", [12, 16], [1.0], 20, [0.03, 0.06])
    assert regimes.main(["--study", str(folder)]) == 0
    return folder, _files(str(folder / "report"))


@needs_duet
def test_real_task_study_numbers_match_the_files(real_task):
    folder, files = real_task
    doc = json.loads(files["regimes.json"])
    assert sorted(files) == ["claims.md", "gripper-radius.png", "gripper-radius.svg", "regimes.json", "regimes.md"]
    assert len(doc["cells"]) == 4
    for cell in doc["cells"]:
        runs = _raw_runs(folder / cell["results_file"])
        search_ok = [r for r in runs if r["method"] == "search" and r["success"]]
        assert cell["methods"]["search"]["relocated"]["mean"] == pytest.approx(
            np.mean([r["relocated"] for r in search_ok]), rel=1e-10)
        sw = {p["method"]: p for p in cell["switching_rate"]}
        for other in ("distance", "random"):
            pairs = _pairs(runs, other, "switching_rate") * 100.0
            assert sw[other]["n_pairs"] == len(pairs)
            assert sw[other]["mean_difference"] == pytest.approx(np.mean(pairs[:, 0] - pairs[:, 1]), abs=1e-9)
            assert sw[other]["ci95"] == pytest.approx(list(_percentile_ci(pairs[:, 0] - pairs[:, 1])), abs=1e-9)
        if cell["cell"] == "gripper-radius-0":
            assert cell["infeasible_fraction"] == pytest.approx(0.25)
        else:
            assert cell["draws"] is None
    md = files["regimes.md"].decode()
    assert "| 0.06 | 16 | " in md and " | – | " in md
    assert _claim(doc, "C4")["line"].endswith("not checked: the study is task-level (motion none): no makespan")
    assert _claim(doc, "C1")["line"].startswith("C1 SEARCH switches more than DISTANCE and RANDOM: holds in ")


@needs_duet
def test_real_task_study_report_is_byte_identical_when_rerun(real_task, tmp_path):
    folder, files = real_task
    assert regimes.main(["--study", str(folder), "--out", str(tmp_path / "again")]) == 0
    assert _files(str(tmp_path / "again")) == files


@needs_duet
def test_real_motion_study_reductions(tmp_path):
    folder = _real_study(tmp_path / "motion", "rrtconnect", [12], [1.0, 0.5], 4, [0.06])
    assert regimes.main(["--study", str(folder)]) == 0
    files = _files(str(folder / "report"))
    assert sorted(n for n in files if n.endswith(".png")) == ["gripper-radius-v0.5.png", "gripper-radius-v1.png"]
    doc = json.loads(files["regimes.json"])
    for cell in doc["cells"]:
        runs = _raw_runs(folder / cell["results_file"])
        red = {p["method"]: p for p in cell["makespan_reduction"]}
        for other in ("distance", "random"):
            pairs = _pairs(runs, other, "makespan_s")
            assert red[other]["n_pairs"] == len(pairs)
            if len(pairs):
                s, o = pairs[:, 0], pairs[:, 1]
                assert red[other]["reduction"] == pytest.approx((o.mean() - s.mean()) / o.mean(), rel=1e-9)
        assert set(cell["claims"]) == {"C1", "C2", "C3", "C4", "C5"}
    assert _claim(doc, "C4")["checked"] and _claim(doc, "C5")["checked"]
    assert "reduction vs DISTANCE [95 % CI]" in files["regimes.md"].decode()

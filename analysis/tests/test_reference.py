"""--reference: one's own method against the paper's four (five-n20.jsonl: MINE is a copy of GREEDY's runs)."""

import json
import os

import numpy as np
import pytest

from conftest import FIVE, METHODS, MOTION, PAPER_DIR, cli, header, read_records, run, write_jsonl
from duet_analysis.report import build
from duet_analysis.results import load_paper_tables, load_results
from duet_analysis.stats import claim_check, holm

OTHERS = ["search", "greedy", "distance", "random"]


@pytest.fixture(scope="module")
def mine():
    return build([FIVE], PAPER_DIR, "mine")


def test_the_fixture_has_five_methods_and_a_consistent_header():
    data = load_results([FIVE])
    assert [(m.name, m.label) for m in data.methods_present()] == [
        ("search", "SEARCH"), ("greedy", "GREEDY"), ("distance", "DISTANCE"), ("random", "RANDOM"), ("mine", "MINE")]


def test_mine_is_compared_with_every_other_method(mine):
    doc = json.loads(mine["statistics.json"])
    assert doc["definitions"]["difference"] == "MINE - other, paired by instance"
    for key in ("switching_rate", "makespan"):
        rows = doc["comparisons"][key]
        assert [c["method"] for c in rows] == OTHERS
        assert all("mean_mine" in c and "mean_search" not in c for c in rows)
        # Holm over the four comparisons of this measure
        assert [c["p_holm"] for c in rows] == pytest.approx(holm([c["p"] for c in rows]))
    greedy = doc["comparisons"]["makespan"][1]  # MINE is GREEDY's runs: no difference at all
    assert greedy["mean_difference"] == 0 and greedy["n_nonzero"] == 0 and greedy["p"] == 1


def test_a_difference_matches_a_direct_computation(mine):
    recs = read_records(FIVE)[1:]
    by = {(r["method"], r["instance"]): r for r in recs}
    d = [by[("mine", i)]["makespan_s"] - by[("search", i)]["makespan_s"]
         for (m, i), r in sorted(by.items()) if m == "search" and r["success"] and by[("mine", i)]["success"]]
    c = json.loads(mine["statistics.json"])["comparisons"]["makespan"][0]
    assert c["method"] == "search" and c["n_pairs"] == len(d) >= 2
    assert c["mean_difference"] == pytest.approx(float(np.mean(d)), rel=1e-10)
    lo, hi = c["ci95"]
    assert lo <= c["mean_difference"] <= hi


def test_headings_and_columns_name_the_reference(mine):
    for name in ("statistics.md", "report.md"):
        text = mine[name].decode()
        assert "Paired comparisons: MINE against each other method" in text
        assert "| N | MINE vs | pairs | non-zero | MINE mean | other mean |" in text
        assert "Difference = MINE − other" in text and "+1 means MINE is larger" in text
        assert "SEARCH vs | pairs | non-zero" not in text
        assert "| 20 | SEARCH | " in text  # SEARCH is one of the others now


def test_tables_show_mine_with_no_paper_value(mine):
    t2 = mine["table2.md"].decode().splitlines()
    assert "| Measure | | SEARCH | GREEDY | DISTANCE | RANDOM | MINE |" in t2
    paper_rows = [line for line in t2 if line.startswith("| | paper |")]
    assert paper_rows and all(line.endswith("| – |") for line in paper_rows)
    assert "MINE" in mine["table1.md"].decode() and "MINE" in mine["table1.tex"].decode()
    assert " & -- \\\\" in mine["table2.tex"].decode()


def test_figures_are_written_with_a_colour_per_method(mine):
    from duet_analysis.figures import _color
    for name in ("fig7.png", "fig8.png"):
        assert mine[name].startswith(b"\x89PNG")
    for name in ("fig7.svg", "fig8.svg"):
        assert mine[name].startswith(b"<?xml")
    colours = [_color(i) for i in range(40)]
    # matplotlib's tab10 order first (the paper's four methods, then MINE's #9467bd below); all 40
    # distinct, valid hex colours.
    assert colours[:5] == ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"]
    assert len(set(colours)) == 40 and all(len(c) == 7 and int(c[1:], 16) >= 0 for c in colours)
    assert "#9467bd" in mine["fig8.svg"].decode()  # the fifth colour: MINE's bars


def test_the_claim_stays_search_against_the_papers_methods(mine):
    claim = claim_check(load_results([FIVE]), load_paper_tables(PAPER_DIR)[1])
    assert claim.status == "ok" and [r.method for r in claim.rows] == ["greedy", "distance", "random"]
    assert "MINE" not in mine["claim.md"].decode()


def test_the_claim_says_which_methods_it_needs(tmp_path):
    methods = METHODS[:1] + [{"label": "MINE", "name": "mine", "offline": False}]
    p = write_jsonl(tmp_path / "r.jsonl", [header(methods=methods), run("a"), run("a", "mine")])
    out = build([p], PAPER_DIR, "mine")
    text = out["claim.md"].decode()
    assert "**Not checked.**" in text and "DISTANCE, RANDOM or GREEDY" in text
    assert json.loads(out["statistics.json"])["claim"]["status"] == "no_others"


def test_reference_by_label_and_the_default_is_search(tmp_path):
    assert build([FIVE], PAPER_DIR, "MINE") == build([FIVE], PAPER_DIR, "mine")
    assert build(MOTION, PAPER_DIR, "search") == build(MOTION, PAPER_DIR)


def test_cli_reference_mine(tmp_path):
    out = tmp_path / "out"
    proc = cli(["--reference", "mine", "--paper-dir", PAPER_DIR, "--out", str(out), FIVE])
    assert proc.returncode == 0, proc.stderr
    assert "| 20 | RANDOM |" in (out / "statistics.md").read_text()


def test_an_unknown_reference_is_bad_input_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    proc = cli(["--reference", "nearest", "--paper-dir", PAPER_DIR, "--out", str(out), FIVE])
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.splitlines() == ["duet-analysis: --reference nearest: not among the methods in the results "
                                        "(search, greedy, distance, random, mine)"]
    assert not out.exists() and os.listdir(tmp_path) == []
    # a method in the header without runs is not among the methods in the results either
    p = write_jsonl(tmp_path / "r.jsonl", [header(), run("a")])
    proc = cli(["--reference", "greedy", "--paper-dir", PAPER_DIR, "--out", str(out), p])
    assert proc.returncode == 2 and "not among the methods in the results (search)" in proc.stderr
    assert not out.exists()

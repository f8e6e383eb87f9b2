"""Table cells against a direct numpy computation from the raw records, and the rendered tables."""

import re

import numpy as np
import pytest

from conftest import CLAIM, MOTION, TASK, read_records
from duet_analysis.results import load_results
from duet_analysis.tables import (DASH, TABLE1_MEASURES, compute_cells, fmt_sig, latex_escape,
                                  latex_value, render_latex, render_markdown, table1, table2)

# Independent of the loader: the contract, straight from the JSON records.
FIELD = {"switches": ("switches", True, 1), "switching_rate": ("switching_rate", True, 100),
         "relocated": ("relocated", True, 1), "success_rate": ("success", False, 100),
         "replans": ("replans", False, 1), "tamp_time": ("tamp_time_s", False, 1),
         "tamp_time_per_task": ("tamp_time_per_task_s", False, 1), "makespan": ("makespan_s", True, 1)}


def direct(records, objects, method, key):
    field, successful_only, scale = FIELD[key]
    rows = [r for r in records if r["objects"] == objects and r["method"] == method]
    if successful_only:
        rows = [r for r in rows if r["success"]]
    values = [float(r[field]) for r in rows if r.get(field) is not None]
    return np.asarray(values) * scale


@pytest.mark.parametrize("paths", [MOTION, TASK, [CLAIM]])
def test_cells_match_numpy_over_the_runs_the_definition_names(paths):
    records = [r for p in paths for r in read_records(p)[1:]]
    data = load_results(paths)
    keys = TABLE1_MEASURES + ["makespan"]
    cells = compute_cells(data, keys)
    checked = 0
    for (n, method, key), c in cells.items():
        v = direct(records, n, method, key)
        assert c.n == v.size
        if v.size == 0:
            assert c.mean is None
            continue
        assert c.mean == pytest.approx(float(np.mean(v)), rel=1e-12, abs=1e-15)
        if v.size >= 2:
            assert c.sd == pytest.approx(float(np.std(v, ddof=1)), rel=1e-12, abs=1e-15)
        else:
            assert c.sd is None
        checked += 1
    assert checked > 0


def test_failed_runs_are_left_out_where_the_definition_says():
    # motion-n20 has unsuccessful runs: relocated differs from the all-runs mean.
    records = [r for r in read_records(MOTION[2])[1:] if r["method"] == "search"]
    assert any(not r["success"] for r in records)
    data = load_results([MOTION[2]])
    c = compute_cells(data, ["relocated", "success_rate", "tamp_time"])
    ok = [r for r in records if r["success"]]
    assert c[(20, "search", "relocated")].mean == pytest.approx(np.mean([r["relocated"] for r in ok]))
    assert c[(20, "search", "relocated")].mean != pytest.approx(np.mean([r["relocated"] for r in records]))
    assert c[(20, "search", "success_rate")].mean == pytest.approx(100.0 * len(ok) / len(records))
    assert c[(20, "search", "tamp_time")].n == len(records)


def test_null_switching_rates_are_skipped(tmp_path):
    data = load_results([CLAIM])  # hand-3 SEARCH failed; every successful run has k >= 2
    c = compute_cells(data, ["switching_rate"])[(20, "search", "switching_rate")]
    assert c.mean == pytest.approx(100 * np.mean([1.0, 1.0, 1.0]))


def _rows(md):
    return [line for line in md.splitlines() if line.startswith("|")]


def test_table1_markdown_puts_the_paper_beside_ours(paper):
    data = load_results(MOTION)
    md = render_markdown(table1(data, paper[0]))
    for n in (12, 16, 20):
        assert f"## N = {n}" in md
    # the paper's N = 12 switching rates, as transcribed
    assert "| | paper | 82.2 (33) | 76.7 (43) | 6.67 (21.7) | 41.1 (45.9) |" in md
    cells = compute_cells(data, ["switching_rate"])
    ours = " | ".join(f"{fmt_sig(cells[(12, m, 'switching_rate')].mean)} ({fmt_sig(cells[(12, m, 'switching_rate')].sd)})"
                      for m in ("search", "greedy", "distance", "random"))
    assert f"| Switching rate (%) | Duet | {ours} |" in md
    # every row has the same number of columns as the header (renders on GitHub)
    widths = {line.count("|") for line in _rows(md)}
    assert widths == {7}


def test_table2_is_n20_with_makespan_and_the_kinematic_footnote(paper):
    data = load_results(MOTION)
    md = render_markdown(table2(data, paper[1]))
    assert "N = 12" not in md and "N = 16" not in md
    assert "| | paper | 72.4 (24.3) | 90.6 (46.4) | 99.6 (47.3) | 93.9 (45.7) |" in md
    assert "kinematic estimate" in md and "Unity" in md
    line = next(l for l in _rows(md) if l.startswith("| Total execution time"))
    assert DASH not in line


def test_task_level_tables_show_a_dash_for_makespan(paper):
    data = load_results(TASK)
    md = render_markdown(table2(data, paper[1]))
    line = next(l for l in _rows(md) if l.startswith("| Total execution time"))
    assert line == f"| Total execution time / makespan (s) | Duet | {DASH} | {DASH} | {DASH} | {DASH} |"
    assert "needs motion results" in md
    tex = render_latex(table2(data, paper[1]))
    assert "Total execution time / makespan (s) & Duet & -- & -- & -- & --" in tex


def test_table2_without_n20_still_renders(paper):
    data = load_results(MOTION[:1])
    md = render_markdown(table2(data, paper[1]))
    assert "no runs with N = 20" in md
    assert "| #runs | Duet | – | – | – | – |" in md


def test_latex_is_escaped_and_balanced(paper):
    data = load_results(MOTION)
    tex = render_latex(table1(data, paper[0]))
    assert "\\#switching & Duet" in tex and "Switching rate (\\%)" in tex
    body = [l for l in tex.splitlines() if not l.startswith("%")]
    for line in body:
        assert re.search(r"(?<!\\)[%#_&]", line.replace("&", "")) is None, line
    assert tex.count("\\begin{tabular}") == tex.count("\\end{tabular}") == 1
    text = "\n".join(body)
    assert text.count("{") == text.count("}")
    # 2 + 4 × 3 columns in every data row
    for line in body:
        if line.endswith("\\\\") and "multicolumn" not in line:
            assert line.count("&") == 13, line
    assert "\\toprule" in tex and "\\midrule" in tex and "\\bottomrule" in tex and "\\cmidrule(lr){3-6}" in tex


def test_number_formats():
    assert fmt_sig(0.06667) == "0.0667"
    assert fmt_sig(82.2222) == "82.2"
    assert fmt_sig(100.0) == "100"
    assert fmt_sig(1234.5) == "1234"
    assert fmt_sig(0.99996) == "1.00"
    assert fmt_sig(5.681e-05) == "5.68e-5"
    assert fmt_sig(0.0) == "0"
    assert fmt_sig(None) == DASH
    assert latex_value("5.68e-5 (1.2e-6)") == "$5.68\\times10^{-5}$ ($1.2\\times10^{-6}$)"
    assert latex_escape("50% of #1 & a_b {x} ~ ^") == r"50\% of \#1 \& a\_b \{x\} \textasciitilde{} \textasciicircum{}"

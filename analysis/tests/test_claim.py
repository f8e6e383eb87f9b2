"""The headline claim check (Section V-B): relative reduction of mean makespan at N = 20."""

import pytest

from conftest import CLAIM, MOTION, TASK, header, run, write_jsonl
from duet_analysis.report import render_claim
from duet_analysis.results import load_results
from duet_analysis.stats import claim_check, verdict


def test_reduction_is_exactly_a_minus_b_over_a_on_paired_successful_instances(paper):
    claim = claim_check(load_results([CLAIM]), paper[1])
    assert claim.status == "ok"
    rows = {r.method: r for r in claim.rows}
    assert [r.label for r in claim.rows] == ["GREEDY", "DISTANCE", "RANDOM"]
    # DISTANCE failed on hand-1 and SEARCH on hand-3: pairs hand-0 (60, 90) and hand-2 (80, 110)
    d = rows["distance"]
    assert d.n_pairs == 2
    assert (d.mean_search_s, d.mean_other_s) == (70.0, 100.0)
    assert d.reduction == (100.0 - 70.0) / 100.0
    r = rows["random"]  # hand-0..2: SEARCH 60, 70, 80; RANDOM 80, 90, 100
    assert r.reduction == (90.0 - 70.0) / 90.0
    g = rows["greedy"]
    assert g.reduction == ((65.0 + 72.0 + 78.0) / 3 - 70.0) / ((65.0 + 72.0 + 78.0) / 3)
    for row in claim.rows:
        assert row.ci95[0] <= row.reduction <= row.ci95[1]


def test_paper_values_come_from_table2_means(paper):
    rows = {r.method: r for r in claim_check(load_results([CLAIM]), paper[1]).rows}
    assert rows["distance"].paper_reduction == pytest.approx((99.6 - 72.4) / 99.6)
    assert round(rows["distance"].paper_reduction * 100, 1) == 27.3
    assert round(rows["random"].paper_reduction * 100, 1) == 22.9
    assert rows["greedy"].paper_reduction == pytest.approx((90.6 - 72.4) / 90.6)  # 20.1 %
    # The text's "up to 9%" is GREEDY's reduction against DISTANCE, not SEARCH's against GREEDY.
    assert rows["greedy"].paper_text == "–"


def test_verdicts_in_plain_words(paper):
    claim = claim_check(load_results([CLAIM]), paper[1])
    rows = {r.method: r for r in claim.rows}
    assert rows["distance"].supports and rows["random"].supports
    assert rows["greedy"].supports is False and "contains 0" in rows["greedy"].verdict
    assert claim.headline.startswith("supported in direction")
    md = render_claim(claim, paper[1])
    assert "| DISTANCE | 2 | 70.00 | 100.00 | 30.0 % [" in md
    assert "27.3 %" in md and "22.9 %" in md and "20.1 %" in md


def test_verdict_rules():
    assert verdict(5, (-0.2, -0.05), 0.27)[1] is False
    assert "longer" in verdict(5, (-0.2, -0.05), 0.27)[0]
    text, ok = verdict(5, (0.05, 0.1), 0.27)
    assert ok and "smaller than the paper's 27.0 %" in text
    text, ok = verdict(5, (0.2, 0.3), 0.27)
    assert ok and "contains the paper's" in text
    text, ok = verdict(5, (0.3, 0.4), 0.27)
    assert ok and "larger" in text
    assert verdict(1, (0.3, 0.3), 0.27)[1] is None


def test_claim_on_motion_fixtures_runs_and_is_judged(paper):
    claim = claim_check(load_results(MOTION), paper[1])
    assert claim.status == "ok" and len(claim.rows) == 3
    assert all(r.verdict for r in claim.rows)


def test_task_level_says_motion_is_needed(paper):
    claim = claim_check(load_results(TASK), paper[1])
    assert claim.status == "no_makespan" and claim.rows == []
    assert "needs motion results" in claim.message and "task-level" in claim.message
    assert "**Not checked.**" in render_claim(claim, paper[1])


def test_without_n20(paper, tmp_path):
    p = write_jsonl(tmp_path / "r.jsonl", [header(objects=12), run(objects=12)])
    claim = claim_check(load_results([p]), paper[1])
    assert claim.status == "no_n20"


def test_search_alone(paper, tmp_path):
    from conftest import METHODS
    p = write_jsonl(tmp_path / "r.jsonl", [header(methods=METHODS[:1]), run("a"), run("b")])
    claim = claim_check(load_results([p]), paper[1])
    assert claim.status == "no_others" and "**Not checked.**" in render_claim(claim, paper[1])

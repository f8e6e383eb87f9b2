"""The command line: outputs, determinism, and bad input (exit 2, one line, nothing written)."""

import json
import os

import pytest

from conftest import CLAIM, FIXTURES, MOTION, PAPER_DIR, TASK, cli, header, run, write_jsonl
from duet_analysis.report import OUTPUTS, build, write_outputs

EXPECTED = ["table1.md", "table1.tex", "table2.md", "table2.tex", "statistics.md", "statistics.json",
            "claim.md", "replans.md", "fig7.png", "fig7.svg", "fig8.png", "fig8.svg", "report.md"]


def _files(folder):
    return {name: open(os.path.join(folder, name), "rb").read() for name in sorted(os.listdir(folder))}


@pytest.fixture(scope="module")
def motion_outputs(tmp_path_factory):
    """Two runs of the command line in separate processes with different hash seeds."""
    outs = []
    for seed in ("1", "2"):
        out = str(tmp_path_factory.mktemp(f"out{seed}") / "report")
        os.environ["PYTHONHASHSEED"] = seed
        try:
            proc = cli(["--paper-dir", PAPER_DIR, "--out", out] + MOTION)
        finally:
            del os.environ["PYTHONHASHSEED"]
        assert proc.returncode == 0, proc.stderr
        outs.append((out, proc))
    return outs


def test_writes_every_file_and_says_so(motion_outputs):
    out, proc = motion_outputs[0]
    assert OUTPUTS == EXPECTED
    assert sorted(os.listdir(out)) == sorted(EXPECTED)
    assert proc.stdout.splitlines() == [os.path.join(out, name) for name in EXPECTED]
    assert proc.stderr == ""
    assert not [n for n in os.listdir(os.path.dirname(out)) if n.startswith(".duet-analysis-")]


def test_outputs_are_byte_identical_across_runs(motion_outputs):
    (a, _), (b, _) = motion_outputs
    fa, fb = _files(a), _files(b)
    assert fa.keys() == fb.keys()
    for name in fa:
        assert fa[name] == fb[name], name


def test_figures_carry_no_dates_or_software_tags(motion_outputs):
    files = _files(motion_outputs[0][0])
    assert files["fig7.png"].startswith(b"\x89PNG") and files["fig8.png"].startswith(b"\x89PNG")
    for name in ("fig7.svg", "fig8.svg"):
        assert b"<dc:date>" not in files[name]
    for name in ("fig7.png", "fig8.png"):
        assert b"Software" not in files[name] and b"matplotlib" not in files[name].lower()


def test_report_md_holds_everything(motion_outputs):
    files = _files(motion_outputs[0][0])
    report = files["report.md"].decode()
    header = json.loads(open(MOTION[0]).readline())["header"]
    for text in ("## Table I", "## Table II", "## Paired comparisons", "## Headline claim", "![Fig. 7](fig7.png)",
                 "![Fig. 8](fig8.png)", "fig7.svg", header["commit"], header["host"], header["date"],
                 "| motion-n12.jsonl | 16 | 12 | rrtconnect |"):
        assert text in report, text
    stats = json.loads(files["statistics.json"])
    assert stats["definitions"]["wilcoxon"]["zero_method"] == "wilcox"
    assert len(stats["comparisons"]["switching_rate"]) == 9 and len(stats["comparisons"]["makespan"]) == 9
    assert files["statistics.json"] == (json.dumps(stats, indent=1, sort_keys=True, ensure_ascii=False)
                                        + "\n").encode()


def test_task_level_from_another_directory_with_the_default_paper_dir(tmp_path):
    out = tmp_path / "out"
    proc = cli(["--out", "out"] + TASK, cwd=str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    files = _files(str(out))
    assert "needs motion results" in files["claim.md"].decode()
    t2 = files["table2.md"].decode()
    assert "| Total execution time / makespan (s) | Duet | – | – | – | – |" in t2
    assert "Needs motion results" in files["statistics.md"].decode()
    assert "| task-n12.jsonl | 16 | 12 | none |" in files["report.md"].decode()


def test_breakdown_gives_a_different_fig7(tmp_path):
    plain = [header()] + [run(f"i{i}", m) for i in range(2) for m in ("search", "greedy")]
    staged = [header()] + [run(f"i{i}", m, task_planning_time_s=0.1, motion_planning_time_s=0.3,
                               timing_time_s=0.05) for i in range(2) for m in ("search", "greedy")]
    a = build([write_jsonl(tmp_path / "a.jsonl", plain)], PAPER_DIR)
    b = build([write_jsonl(tmp_path / "b.jsonl", staged)], PAPER_DIR)
    assert a["fig7.svg"] != b["fig7.svg"]
    assert a["table1.md"] == b["table1.md"]


def _bad_cases(tmp):
    good = [header(), run()]
    cases = {}
    cases["missing file"] = (str(tmp / "nope.jsonl"), "(document)", [])
    p = write_jsonl(tmp / "notjson.jsonl", [header(), run(), "{oops"])
    cases["not JSON"] = (p, ":3: (document): not valid JSON", [])
    h = header()
    h["format"] = "duet.results/0"
    cases["wrong format"] = (write_jsonl(tmp / "format.jsonl", [h, run()]), ":1: /format:", [])
    r = run()
    del r["relocated"]
    cases["missing field"] = (write_jsonl(tmp / "missing.jsonl", [header(), r]), ':2: (document): missing key "relocated"', [])
    r = run()
    r["relocated"] = "three"
    cases["ill-typed"] = (write_jsonl(tmp / "typed.jsonl", [header(), r]), ":2: /relocated: expected an integer", [])
    cases["duplicate"] = (write_jsonl(tmp / "dup.jsonl", [header(), run(), run()]), ":3: /instance: duplicate run", [])
    cases["no runs"] = (write_jsonl(tmp / "empty.jsonl", [header()]), ":1: (document): no run records", [])
    first = write_jsonl(tmp / "good.jsonl", good)
    cases["duplicate across files"] = (write_jsonl(tmp / "dup2.jsonl", good), ":2: /instance: duplicate run", [first])
    r = run(success=False, failure="internal error: vector::_M_range_check")
    cases["internal error"] = (write_jsonl(tmp / "internal.jsonl", [header(), r]),
                               ":2: /failure: is an internal error of duet; rerun the sweep with --resume", [])
    return cases


@pytest.mark.parametrize("case", ["missing file", "not JSON", "wrong format", "missing field", "ill-typed",
                                  "duplicate", "no runs", "duplicate across files", "internal error"])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, case):
    bad, where, before = _bad_cases(tmp_path)[case]
    out = tmp_path / "out"
    out.mkdir()
    proc = cli(["--paper-dir", PAPER_DIR, "--out", str(out)] + before + [bad, CLAIM])
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"duet-analysis: {bad}")
    assert where in lines[0]
    assert os.listdir(out) == []
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".duet-analysis-")]


def test_a_bad_paper_dir_and_a_file_as_out_are_bad_input(tmp_path):
    proc = cli(["--paper-dir", str(tmp_path), "--out", str(tmp_path / "o"), CLAIM])
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1
    assert "paper_table1.json: (document): cannot open the file" in proc.stderr
    assert not (tmp_path / "o").exists()
    target = tmp_path / "file"
    target.write_text("x")
    proc = cli(["--paper-dir", PAPER_DIR, "--out", str(target), CLAIM])
    assert proc.returncode == 2 and "is not a folder" in proc.stderr
    proc = cli(["--out", str(tmp_path / "o")])
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1 and "Traceback" not in proc.stderr


def test_fixtures_stay_small():
    # results files under 200 KB; the two gzipped trajectories of the replay tests (about 230 KB) on top
    sizes = {n: os.path.getsize(os.path.join(FIXTURES, n)) for n in os.listdir(FIXTURES)}
    assert sum(v for n, v in sizes.items() if not n.endswith(".json.gz")) < 200_000
    assert sum(sizes.values()) < 450_000


# --- the footnote on tests that disagree ------------------------------------------------------


def _shift_with_an_outlier(tmp_path):
    """SEARCH slightly longer than GREEDY on 19 instances and 40 s shorter on one."""
    recs = [header(objects=20)]
    for i in range(20):
        recs.append(run(f"i{i:02d}", "search", makespan=20.0))
        recs.append(run(f"i{i:02d}", "greedy", makespan=19.5 + i * 0.01 if i else 60.0))
    return write_jsonl(tmp_path / "r.jsonl", recs)


def test_a_significant_shift_with_a_ci_containing_0_is_footnoted(tmp_path):
    out = build([_shift_with_an_outlier(tmp_path)], PAPER_DIR)
    stats = out["statistics.md"].decode()
    row = [line for line in stats.splitlines() if line.startswith("| 20 | GREEDY |")][1]  # the makespan row
    assert "-1.62 [" in row and " † |" in row
    assert stats.count("†") == 2  # the marker and its note
    note = [line for line in stats.splitlines() if line.startswith("† ")]
    assert len(note) == 1 and "the two tests disagree" in note[0].lower()
    assert "consistent shift in most pairs" in note[0] and "a few large differences" in note[0]
    assert note[0] in out["report.md"].decode()
    assert " † |" in out["report.md"].decode()
    rows = json.loads(out["statistics.json"])["comparisons"]
    assert [c["significant_but_ci_contains_0"] for c in rows["makespan"]] == [True]
    assert [c["significant_but_ci_contains_0"] for c in rows["switching_rate"]] == [False]


def test_no_footnote_when_the_tests_agree(motion_outputs):
    files = _files(motion_outputs[0][0])
    assert "†" not in files["statistics.md"].decode() and "†" not in files["report.md"].decode()


# --- writing: all outputs appear together -----------------------------------------------------


@pytest.fixture
def outputs():
    return {name: f"new {name}\n".encode() for name in OUTPUTS}


@pytest.fixture
def moves(monkeypatch):
    """Records os.rename and os.replace calls (source, destination); fail_at=k makes the k-th raise."""
    calls = {"rename": [], "replace": [], "fail_at": None}
    real_rename, real_replace = os.rename, os.replace

    def rename(src, dst):
        calls["rename"].append((src, dst))
        return real_rename(src, dst)

    def replace(src, dst):
        calls["replace"].append((src, dst))
        if calls["fail_at"] == len(calls["replace"]):
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    monkeypatch.setattr(os, "rename", rename)
    monkeypatch.setattr(os, "replace", replace)
    return calls


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _no_temporaries(*folders):
    return not [n for f in folders for n in os.listdir(f) if n.startswith(".duet-analysis-")]


def test_a_new_folder_appears_in_one_rename(tmp_path, outputs, moves):
    target = tmp_path / "a" / "report"
    written = write_outputs(str(target), outputs)
    assert written == [os.path.join(str(target), n) for n in OUTPUTS]
    assert len(moves["rename"]) == 1 and moves["replace"] == []
    src, dst = moves["rename"][0]
    assert dst == str(target) and os.path.basename(src).startswith(".duet-analysis-")
    assert _files(str(target)) == outputs
    assert _no_temporaries(str(tmp_path / "a"))
    assert (os.stat(target).st_mode & 0o777) == 0o777 & ~_umask()  # not mkdtemp's 0700
    assert (os.stat(target / "report.md").st_mode & 0o777) == 0o666 & ~_umask()


def test_an_existing_folder_gets_report_md_last_and_keeps_other_files(tmp_path, outputs, moves):
    target = tmp_path / "reproduction"
    target.mkdir()
    (target / "results-n20.jsonl").write_bytes(b"results\n")
    (target / "run-info.json").write_bytes(b"{}\n")
    (target / "report.md").write_bytes(b"old report\n")
    (target / "table1.md").write_bytes(b"old table\n")
    write_outputs(str(target), outputs)
    assert moves["rename"] == []
    assert [os.path.basename(d) for _, d in moves["replace"]] == [n for n in OUTPUTS if n != "report.md"] + ["report.md"]
    assert all(os.path.dirname(s) == str(target) for s, _ in moves["replace"])  # staged inside the folder
    files = _files(str(target))
    assert files.pop("results-n20.jsonl") == b"results\n" and files.pop("run-info.json") == b"{}\n"
    assert files == outputs
    assert _no_temporaries(str(target), str(tmp_path))


def test_an_interrupted_replace_leaves_the_old_report_md(tmp_path, outputs, moves):
    target = tmp_path / "out"
    target.mkdir()
    old = {n: f"old {n}\n".encode() for n in OUTPUTS}
    for n, content in old.items():
        (target / n).write_bytes(content)
    (target / "results-n12.jsonl").write_bytes(b"results\n")
    moves["fail_at"] = 3
    with pytest.raises(OSError):
        write_outputs(str(target), outputs)
    files = _files(str(target))
    assert files["report.md"] == old["report.md"]  # the analysis is not marked complete
    assert files["results-n12.jsonl"] == b"results\n"
    assert [n for n in OUTPUTS if files[n] == outputs[n]] == OUTPUTS[:2]
    assert sorted(files) == sorted(OUTPUTS + ["results-n12.jsonl"])
    assert _no_temporaries(str(target))


def test_a_failure_while_staging_changes_nothing(tmp_path, outputs, monkeypatch):
    import duet_analysis.report as report_module
    target = tmp_path / "out"
    target.mkdir()
    (target / "report.md").write_bytes(b"old report\n")
    real, count = report_module._write_file, []

    def write_file(path, content):
        count.append(path)
        if len(count) == 5:
            raise OSError(28, "No space left on device")
        return real(path, content)

    monkeypatch.setattr(report_module, "_write_file", write_file)
    with pytest.raises(OSError):
        write_outputs(str(target), outputs)
    assert _files(str(target)) == {"report.md": b"old report\n"}
    count.clear()
    with pytest.raises(OSError):
        write_outputs(str(tmp_path / "fresh"), outputs)
    assert not (tmp_path / "fresh").exists()
    assert _no_temporaries(str(tmp_path))


def test_report_md_links_the_view_pages_in_views(tmp_path):
    """duet reproduce writes views/<instance>__<method>.html; report.md links them, per instance, the
    methods in the results' order; without views/ there is no such section."""
    out = tmp_path / "out"
    (out / "views").mkdir(parents=True)
    for name in ("n12-a__distance.html", "n12-a__search.html", "n16-b__search.html", "notes.txt"):
        (out / "views" / name).write_text("<html></html>")
    proc = cli(["--out", str(out)] + TASK)
    assert proc.returncode == 0, proc.stderr
    report = (out / "report.md").read_text()
    assert "## Watch the runs" in report
    assert "| n12-a | [SEARCH](views/n12-a__search.html), [DISTANCE](views/n12-a__distance.html) |" in report
    assert "| n16-b | [SEARCH](views/n16-b__search.html) |" in report
    assert "notes" not in report
    bare = tmp_path / "bare"
    assert cli(["--out", str(bare)] + TASK).returncode == 0
    assert "Watch the runs" not in (bare / "report.md").read_text()

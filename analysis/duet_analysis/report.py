"""Orchestration: results files → every output file, computed in memory, then moved into place.

Nothing is written until everything has been computed, so bad input leaves no partial output
(docs/design.md §12); then the outputs are moved into place together (write_outputs: one rename of a
whole new folder, or, into an existing folder, temporary files replaced with report.md last).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import secrets
import shutil
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .replans import render_replans
from .results import Dataset, InputError, PaperTable, load_paper_tables, load_results
from .stats import (ALPHA, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, EXACT_MAX_N, PAIRED_MEASURES, REFERENCE, Claim,
                    Comparison, claim_check, paper_reduction, comparisons, measure_available)
from .tables import DASH, MEASURES, TABLE2_OBJECTS, render_latex, render_markdown, table1, table2

OUTPUTS = ["table1.md", "table1.tex", "table2.md", "table2.tex", "statistics.md", "statistics.json",
           "claim.md", "replans.md", "fig7.png", "fig7.svg", "fig8.png", "fig8.svg", "report.md"]

PAIRING_NOTE = {
    "switching_rate": "pairs where both runs succeeded and both rates are defined (two or more tasks)",
    "makespan": "pairs where both runs succeeded (Duet's makespan: kinematic estimate)",
}


# --- formatting -------------------------------------------------------------------------------


def _fixed(x: Optional[float], decimals: int, sign: bool = False) -> str:
    if x is None:
        return DASH
    if x == 0:
        x = 0.0  # no "-0.0"
    return f"{x:+.{decimals}f}" if sign else f"{x:.{decimals}f}"


def _p(p: Optional[float]) -> str:
    if p is None:
        return "n/a"
    return f"{p:.3f}" if p >= 0.001 else f"{p:.1e}"


def _thousands(n: int) -> str:
    return f"{n:,}".replace(",", " ")


def _decimals(unit: str) -> int:
    return 1 if unit == "%" else 2


def _rounded(value: Any) -> Any:
    """Floats to 12 significant digits in JSON: stable bytes, more precision than any input has.
    numpy scalars become Python numbers (replay's summaries hold them)."""
    if isinstance(value, np.floating):
        value = float(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, float):
        return float(f"{value:.12g}") if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_rounded(v) for v in value]
    return value


# --- statistics.md ----------------------------------------------------------------------------


def statistics_definitions(ref: str = "SEARCH") -> str:
    """ref: the reference method's label."""
    return (f"Runs pair by instance: every method ran the same instances (Section V-A). Difference = "
            f"{ref} − other. 95 % CI: percentile bootstrap of the mean difference over pairs "
            f"({_thousands(BOOTSTRAP_RESAMPLES)} resamples, numpy `default_rng({BOOTSTRAP_SEED})`). p: two-sided "
            f"Wilcoxon signed-rank test with zero differences dropped (`zero_method=\"wilcox\"`). Test "
            f"\"exact\" (up to {EXACT_MAX_N} non-zero differences): the exact null distribution given the "
            f"observed ranks, ties included: the ranks of the non-zero |differences| (ties averaged) stay, "
            f"every one of the 2ⁿ sign patterns is equally likely, and p = P(|W+ − E| ≥ |w − E|) (W+: the "
            f"rank sum of the positive differences, w its observed value, E = n(n + 1)/4). Test "
            f"\"normal\" (more than {EXACT_MAX_N}): the normal approximation with tie and continuity correction. "
            f"p is n/a when there are no pairs, 1 when every difference is zero. p (Holm): Holm's "
            f"step-down adjustment over all comparisons of that measure in this report (every other "
            f"method × every N). r: matched-pairs rank-biserial correlation (R+ − R−)/(R+ + R−) over the "
            f"non-zero differences; +1 means {ref} is larger in every pair that differs.")


DISAGREE_MARK = "†"


def disagreement_note() -> str:
    return (f"{DISAGREE_MARK} The two tests disagree: p (Holm) is below {ALPHA:g}, but the 95 % CI of the mean "
            f"difference contains 0. The rank test sees a consistent shift in most pairs (it tests "
            f"a shift of the median); the mean is pulled by a few large differences, which widen its interval.")


def render_statistics(data: Dataset, results: Dict[str, List[Comparison]], heading: str = "#",
                      reference: str = REFERENCE) -> str:
    ref = data.label(reference)
    lines = [f"{heading} Paired comparisons: {ref} against each other method", "", statistics_definitions(ref), ""]
    for key in PAIRED_MEASURES:
        m = MEASURES[key]
        title = "Switching rate (%)" if key == "switching_rate" else "Makespan (s)"
        lines += [f"{heading}# {title}", "", f"Over {PAIRING_NOTE[key]}.", ""]
        if not measure_available(data, key):
            lines += ["Needs motion results: these results carry no makespan (task-level, `--motion none`).", ""]
            continue
        rows = results[key]
        if not rows:
            lines += [f"No comparison: {ref} and another method never ran at the same N.", ""]
            continue
        dec = _decimals(m.unit)
        lines.append(f"| N | {ref} vs | pairs | non-zero | {ref} mean | other mean | difference [95 % CI] "
                     "| test | p | p (Holm) | r |")
        lines.append("|---:|---|---:|---:|---:|---:|---|---|---:|---:|---:|")
        for c in rows:
            ci = f" [{_fixed(c.ci95[0], dec, True)}, {_fixed(c.ci95[1], dec, True)}]" if c.ci95 else ""
            diff = _fixed(c.mean_difference, dec, True) + ci
            mark = f" {DISAGREE_MARK}" if c.significant_but_ci_contains_0 else ""
            lines.append(f"| {c.objects} | {c.label} | {c.n_pairs} | {c.n_nonzero} | {_fixed(c.mean_reference, dec)} "
                         f"| {_fixed(c.mean_other, dec)} | {diff} | {c.wilcoxon_method} | {_p(c.p)} "
                         f"| {_p(c.p_holm)}{mark} | {_fixed(c.rank_biserial, 2, True)} |")
        lines.append("")
        if any(c.significant_but_ci_contains_0 for c in rows):
            lines += [disagreement_note(), ""]
    return "\n".join(lines)


# --- claim.md ---------------------------------------------------------------------------------


def _pct(x: Optional[float]) -> str:
    return DASH if x is None else f"{x * 100:.1f} %"


def render_claim(claim: Claim, paper: PaperTable, heading: str = "#") -> str:
    def mean(label: str) -> str:
        v = paper.cell(TABLE2_OBJECTS, "makespan", label)
        return DASH if v is None else f"{v[0]:g}"

    lines = [f"{heading} Headline claim: SEARCH's execution time at N = {TABLE2_OBJECTS}", "",
             "The paper (Section V-B, Table II): \"The reduction in execution time is at most 27.3% and at least "
             "22.9% compared to DISTANCE and RANDOM, respectively\", i.e. "
             f"({mean('DISTANCE')} − {mean('SEARCH')})/{mean('DISTANCE')} and "
             f"({mean('RANDOM')} − {mean('SEARCH')})/{mean('RANDOM')} from Table II's means. The text gives no "
             "number for SEARCH against GREEDY (its \"up to 9%\" is GREEDY's own reduction against DISTANCE, "
             f"({mean('DISTANCE')} − {mean('GREEDY')})/{mean('DISTANCE')}); Table II's means give "
             f"({mean('GREEDY')} − {mean('SEARCH')})/{mean('GREEDY')} = "
             f"{_pct(paper_reduction(paper, 'GREEDY'))}.", ""]
    if claim.status != "ok":
        lines += [f"**Not checked.** {claim.message}", ""]
        return "\n".join(lines)
    lines += ["Duet: the relative reduction of the mean makespan, (mean_other − mean_SEARCH)/mean_other, over "
              f"the N = {TABLE2_OBJECTS} instances where both runs succeeded; 95 % CI by the paired percentile "
              f"bootstrap ({_thousands(BOOTSTRAP_RESAMPLES)} resamples of the pairs, numpy `default_rng({BOOTSTRAP_SEED})`). "
              "Duet's makespan is a kinematic estimate and the paper's a Unity dynamic simulation, so relative "
              "reductions are compared, not seconds.", "",
              "| SEARCH vs | pairs | SEARCH mean (s) | other mean (s) | reduction, Duet [95 % CI] "
              "| paper, Table II means | paper, text | verdict |",
              "|---|---:|---:|---:|---|---:|---:|---|"]
    for r in claim.rows:
        ci = f" [{_pct(r.ci95[0])}, {_pct(r.ci95[1])}]" if r.ci95 else ""
        lines.append(f"| {r.label} | {r.n_pairs} | {_fixed(r.mean_search_s, 2)} | {_fixed(r.mean_other_s, 2)} "
                     f"| {_pct(r.reduction)}{ci} | {_pct(r.paper_reduction)} | {r.paper_text or DASH} "
                     f"| {r.verdict} |")
    lines += ["", f"**Headline (SEARCH vs DISTANCE and RANDOM): {claim.headline}.**", ""]
    return "\n".join(lines)


# --- statistics.json --------------------------------------------------------------------------


def statistics_json(data: Dataset, results: Dict[str, List[Comparison]], claim: Claim,
                    reference: str = REFERENCE) -> bytes:
    doc = {
        "format": "duet.statistics/1",
        "definitions": {
            "difference": f"{data.label(reference)} - other, paired by instance",
            "bootstrap": {"kind": "percentile", "confidence": 0.95, "resamples": BOOTSTRAP_RESAMPLES,
                          "rng": f"numpy.random.default_rng({BOOTSTRAP_SEED})"},
            "wilcoxon": {"zero_method": "wilcox", "alternative": "two-sided",
                         "method": "exact: sign-flip distribution of the signed-rank statistic conditional on "
                                   "the midranks of the non-zero |d| (ties included), if there are at most "
                                   f"{EXACT_MAX_N} non-zero differences; else normal approximation with tie and "
                                   "continuity correction"},
            "holm_family": "all comparisons of one measure in this report (other methods x every N)",
            "effect_size": "matched-pairs rank-biserial correlation (R+ - R-)/(R+ + R-)",
            "units": {"switching_rate": "%", "makespan": "s"},
        },
        "comparisons": {key: [c.as_dict() for c in results[key]] for key in PAIRED_MEASURES},
        "makespan_available": measure_available(data, "makespan"),
        "claim": {"status": claim.status, "message": claim.message, "headline": claim.headline,
                  "objects": TABLE2_OBJECTS, "rows": [r.as_dict() for r in claim.rows]},
    }
    return (json.dumps(_rounded(doc), indent=1, sort_keys=True, ensure_ascii=False) + "\n").encode("utf-8")


# --- report.md --------------------------------------------------------------------------------


def _display_names(data: Dataset) -> List[str]:
    names = [os.path.basename(f.path) for f in data.files]
    return names if len(set(names)) == len(names) else [f.path for f in data.files]


def render_inputs(data: Dataset, heading: str = "##") -> str:
    lines = [f"{heading} Inputs", "",
             "| results file | runs | N | motion | commit | host | date | compiler |",
             "|---|---:|---|---|---|---|---|---|"]
    for name, f in zip(_display_names(data), data.files):
        sizes = ", ".join(str(n) for n in sorted({r.objects for r in f.runs}))
        lines.append(f"| {name} | {len(f.runs)} | {sizes} | {f.motion} | {f.header_text('commit')} "
                     f"| {f.header_text('host')} | {f.header_text('date')} | {f.header_text('compiler')} |")
    lines.append("")
    return "\n".join(lines)


def render_views(views: Sequence[str], methods: Sequence[str] = (), heading: str = "##") -> str:
    """Links to the 3-D pages of duet view in the output folder (views/<instance>__<method>.html), per
    instance, the methods in the results' order."""
    if not views:
        return ""
    by_instance: Dict[str, List[Tuple[str, str]]] = {}
    for page in sorted(views):
        instance, _, method = os.path.splitext(os.path.basename(page))[0].rpartition("__")
        by_instance.setdefault(instance, []).append((method, page))
    for pages in by_instance.values():
        pages.sort(key=lambda p: (list(methods).index(p[0]) if p[0] in methods else len(methods), p[0]))
    lines = [f"{heading} Watch the runs", "",
             "3-D pages of `duet view` (one self-contained HTML file each; open it in a browser, it needs no "
             "network): the shelf, the objects and both arms through every MMAS step, with a timeline.", "",
             "| instance | pages |", "|---|---|"]
    for instance, pages in by_instance.items():
        links = ", ".join(f"[{method.upper()}]({page})" for method, page in pages)
        lines.append(f"| {instance} | {links} |")
    lines.append("")
    return "\n".join(lines)


def render_report(data: Dataset, parts: Dict[str, str], views: Sequence[str] = ()) -> str:
    return "\n".join([
        "# Duet: Section V of Ahn, Kim, Nam (ICRA 2022) reproduced", "",
        "Tables, paired statistics, the headline claim and figures from Duet's results files, beside the "
        "paper's published numbers. Every file here is generated by `analysis/report.py`.", "",
        render_inputs(data),
        parts["table1"], parts["table2"], parts["statistics"], parts["claim"], parts["replans"],
        "## Figures", "",
        "Fig. 7 (switching rate and TAMP time per N; [SVG](fig7.svg)):", "", "![Fig. 7](fig7.png)", "",
        "Fig. 8 (N = 20: makespan, the paper's execution time, #switching and switching rate; "
        "[SVG](fig8.svg)):", "", "![Fig. 8](fig8.png)", ""] + ([render_views(views, [m.name for m in data.methods_present()])] if views else []))


# --- the whole run ----------------------------------------------------------------------------


class OptionError(InputError):
    """A bad command-line value: "--reference nearest: ..." rather than a file position."""

    def __str__(self) -> str:
        return f"{self.file}: {self.message}"


def resolve_reference(data: Dataset, reference: Optional[str]) -> str:
    """The method name of --reference (a name or a label among the methods with runs). None: SEARCH,
    unchecked, so that results without SEARCH still give tables and figures (and no comparisons)."""
    if reference is None:
        return REFERENCE
    present = data.methods_present()
    for m in present:
        if reference in (m.name, m.label):
            return m.name
    known = ", ".join(m.name for m in present)
    raise OptionError(f"--reference {reference}", f"not among the methods in the results ({known})")


def build(result_paths: Sequence[str], paper_dir: str, reference: Optional[str] = None,
          views: Sequence[str] = ()) -> Dict[str, bytes]:
    """Every output file's bytes; raises InputError for bad input before anything is written.
    reference: the method compared with every other in the statistics (default SEARCH); views: the
    duet view pages to link, relative to the output folder."""
    data = load_results(result_paths)
    reference = resolve_reference(data, reference)
    paper1, paper2 = load_paper_tables(paper_dir)
    t1, t2 = table1(data, paper1), table2(data, paper2)
    results = {key: comparisons(data, key, reference) for key in PAIRED_MEASURES}
    claim = claim_check(data, paper2)
    from . import figures  # matplotlib only once the inputs are known to be good

    fig7_png, fig7_svg = figures.fig7(data, paper1)
    fig8_png, fig8_svg = figures.fig8(data, paper2)
    out = {
        "table1.md": render_markdown(t1), "table1.tex": render_latex(t1),
        "table2.md": render_markdown(t2), "table2.tex": render_latex(t2),
        "statistics.md": render_statistics(data, results, reference=reference),
        "claim.md": render_claim(claim, paper2),
        "replans.md": render_replans(data),
    }
    parts = {"table1": render_markdown(t1, "##"), "table2": render_markdown(t2, "##"),
             "statistics": render_statistics(data, results, "##", reference),
             "claim": render_claim(claim, paper2, "##"), "replans": render_replans(data, "##")}
    out["report.md"] = render_report(data, parts, views)
    encoded = {k: v.encode("utf-8") for k, v in out.items()}
    encoded.update({"statistics.json": statistics_json(data, results, claim, reference), "fig7.png": fig7_png,
                    "fig7.svg": fig7_svg, "fig8.png": fig8_png, "fig8.svg": fig8_svg})
    return {name: encoded[name] for name in OUTPUTS}


TEMP_PREFIX = ".duet-analysis-"
LAST = "report.md"  # replaced last: its presence (or new content) marks a complete analysis


def _exclusive(parent: str, make) -> str:
    """A new hidden name in parent, created by make(path) (O_EXCL semantics: never someone else's).
    Unlike tempfile's, the modes are the usual ones under the umask (0666 files, 0777 folders)."""
    for _ in range(100):
        path = os.path.join(parent, f"{TEMP_PREFIX}{os.getpid()}-{secrets.token_hex(4)}")
        try:
            make(path)
            return path
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name in {parent}")


def _write_file(path: str, content: bytes) -> None:
    """path must not exist; the bytes reach the disk before the file is renamed into place."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # FileExistsError: not ours
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(content)
            f.flush()
            os.fsync(f.fileno())
    except BaseException:
        os.unlink(path)
        raise


def write_file_atomic(path: str, content: bytes) -> None:
    """One file, atomically: a new exclusive temporary name beside it (never followed through a
    symlink), then rename.  InputError if it cannot be written."""
    target = os.path.abspath(path)
    try:
        tmp = _exclusive(os.path.dirname(target), lambda p: _write_file(p, content))
    except OSError as e:
        raise InputError(path, f"cannot be written ({e.strerror or e})") from None
    try:
        os.replace(tmp, target)
    except OSError as e:
        os.unlink(tmp)
        raise InputError(path, f"cannot be written ({e.strerror or e})") from None


def _sync_dir(path: str) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # not every file system syncs folders
    finally:
        os.close(fd)


def _ordered(files: Dict[str, bytes], last: str = LAST) -> List[str]:
    return [n for n in files if n != last] + [n for n in files if n == last]


def write_outputs(out_dir: str, files: Dict[str, bytes], last: str = LAST) -> List[str]:
    """Moves every output into out_dir as nearly at once as the file system allows.

    out_dir missing: everything is written into a temporary folder beside it, which is then
    renamed to out_dir in one os.rename, so the folder appears complete or not at all.
    out_dir existing (`duet reproduce` writes into the folder that holds the results files): each
    file is written to a temporary file in out_dir, and only when all are written are they
    os.replace'd over the old ones, report.md last. A report.md that is there (and no older than the
    other outputs) therefore marks a complete analysis; an interrupted replace leaves the old
    report.md. Files in out_dir that the analysis does not write are never touched. `last` names the
    file replaced last (report.md; regimes.md for the regime report)."""
    target = os.path.abspath(out_dir)
    parent = os.path.dirname(target)
    os.makedirs(parent, exist_ok=True)
    names = _ordered(files, last)
    if not os.path.isdir(target):
        tmp = _exclusive(parent, os.mkdir)
        try:
            for name in names:
                _write_file(os.path.join(tmp, name), files[name])
            _sync_dir(tmp)
            try:
                os.rename(tmp, target)  # fails if out_dir has appeared meanwhile and is not empty
                tmp = None
            except OSError:
                if not os.path.isdir(target):
                    raise
                _replace_into(target, {n: os.path.join(tmp, n) for n in names}, names)
        finally:
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
        _sync_dir(parent)
    else:
        staged: Dict[str, str] = {}
        try:
            for name in names:
                staged[name] = _exclusive(target, lambda path, n=name: _write_file(path, files[n]))
            _replace_into(target, staged, names)
        finally:
            for path in staged.values():  # only what is still staged: our own temporary files
                if os.path.lexists(path):
                    try:
                        os.unlink(path)
                    except OSError:
                        pass
    return [os.path.join(out_dir, name) for name in files]


def _replace_into(target: str, staged: Dict[str, str], names: Sequence[str]) -> None:
    """os.replace each staged file onto its name in target, in the given order (report.md last)."""
    for name in names:
        os.replace(staged[name], os.path.join(target, name))
    _sync_dir(target)


class _Parser(argparse.ArgumentParser):
    prefix = "duet-analysis"  # what every line on stderr begins with

    def error(self, message: str) -> None:  # one line, exit 2, like every other bad input
        sys.stderr.write(f"{self.prefix}: {message} (see --help)\n")
        sys.exit(2)


def main(argv: Optional[Sequence[str]] = None, default_paper_dir: Optional[str] = None) -> int:
    parser = _Parser(prog="report.py", description="Duet results files -> Table I and II (Markdown, LaTeX), "
                     "paired statistics, the headline claim check and Fig. 7 and 8.")
    parser.add_argument("results", nargs="+", help="duet.results/1 files (JSON Lines), any N")
    parser.add_argument("--out", required=True, help="output folder (created if needed)")
    parser.add_argument("--paper-dir", default=default_paper_dir,
                        help="folder with paper_table1.json and paper_table2.json (default: %(default)s)")
    parser.add_argument("--reference", metavar="NAME",
                        help="the method compared with every other in the paired statistics: a method name "
                             "(or label) in the results, e.g. your own (default: search)")
    args = parser.parse_args(argv)
    if args.paper_dir is None:
        parser.error("--paper-dir is needed")
    # The pages duet reproduce writes beside the tables (views/), linked from report.md.
    views = sorted("views/" + f for f in os.listdir(os.path.join(args.out, "views"))
                   if f.endswith(".html")) if os.path.isdir(os.path.join(args.out, "views")) else []
    return build_and_write(args.out, lambda: build(args.results, args.paper_dir, args.reference, views))


def build_and_write(out_dir: str, make: Callable[[], Dict[str, bytes]], prefix: str = _Parser.prefix,
                    last: str = LAST) -> int:
    """The command lines' end: every output computed in memory by make(), then written into out_dir together
    (write_outputs, `last` replaced last) and their paths printed; exit status 0. Bad input, or an out_dir
    that is a file or cannot be written: one line on stderr starting with prefix, exit status 2, nothing
    written."""
    try:
        if os.path.exists(out_dir) and not os.path.isdir(out_dir):
            raise InputError(out_dir, "exists and is not a folder (--out)")
        files = make()
        try:
            written = write_outputs(out_dir, files, last)
        except OSError as e:
            raise InputError(out_dir, f"cannot be written ({e.strerror or e})") from None
    except InputError as e:
        sys.stderr.write(f"{prefix}: {e}\n")
        return 2
    for path in written:
        print(path)
    return 0

"""The report of paper_results/beyond (docs/beyond.md): allocation on the makespan itself
(SEARCH-L, MAKESPAN) against the paper's four methods, where it wins, and what a third arm changes.

Inputs, each optional (scripts/beyond.sh makes them):
- `--model FILE` and `--check FILE`: `duet durations` outputs (the fit, and the model checked on the
  protocol's timed steps); `--model-three FILE`: the fit on the three-arm scene;
- `--k300 DIR`: results-n12/16/20.jsonl of the K = 300 protocol with the six methods;
- `--regimes DIR`: a `duet study` folder with the six methods (node separation x velocity scaling);
- `--three DIR`: task-{three,two}-nN.jsonl and motion-{three,two}-nN.jsonl (scripts/beyond.sh, stage three).

Outputs (into --out): beyond.md, beyond.json and the figures. Every makespan comparison pairs runs by
instance over the instances where both runs succeeded; the reduction of A against B is
(mean_B − mean_A)/mean_B with a 95 % percentile-bootstrap interval (10 000 resamples of the pairs,
numpy default_rng(2022)); p is the two-sided Wilcoxon signed-rank test of A − B, Holm-adjusted over
every comparison of the same table. A method's makespan is called shorter (longer) where the CI lies above
(below) 0 and the Holm-adjusted p is below 0.05. Bad input: one line, exit status 2, nothing written.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
from matplotlib.figure import Figure  # noqa: E402

import numpy as np  # noqa: E402

from .figures import RC, _color, _save  # noqa: E402
from .regimes import load_cells, load_study, scaling_text  # noqa: E402
from .report import _Parser, build_and_write  # noqa: E402
from .results import Dataset, load_results, read_json  # noqa: E402
from .stats import bootstrap_reduction_ci, holm, paired_values, relative_reduction, wilcoxon  # noqa: E402
from .tables import DASH, MEASURES, cell  # noqa: E402

NEW = ("makespan", "search-l")  # the methods beyond the paper, compared with every other
SIZES = (12, 16, 20)
REPORT_MD = "beyond.md"
REPORT_JSON = "beyond.json"


# --- numbers ------------------------------------------------------------------------------------


def reduction(data: Dataset, n: int, ref: str, other: str) -> Dict[str, Any]:
    """ref's makespan reduction against other over the pairs where both succeeded."""
    pairs = paired_values(data, n, other, MEASURES["makespan"], reference=ref)
    k = len(pairs.instances)
    out: Dict[str, Any] = {"objects": n, "method": ref, "other": other, "pairs": k}
    if k == 0:
        return {**out, "mean": None, "other_mean": None, "reduction": None, "ci95": None, "p": None}
    ci = bootstrap_reduction_ci(pairs.reference, pairs.other)
    return {**out, "mean": float(np.mean(pairs.reference)), "other_mean": float(np.mean(pairs.other)),
            "reduction": relative_reduction(pairs.reference, pairs.other),
            "ci95": list(ci) if ci is not None else None, "p": wilcoxon(pairs.reference - pairs.other).p}


def with_holm(rows: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    adjusted = holm([r["p"] for r in rows])
    return [{**r, "p_holm": a} for r, a in zip(rows, adjusted)]


def summary(data: Dataset, n: int, method: str) -> Dict[str, Any]:
    runs = data.group(n, method)
    out: Dict[str, Any] = {"objects": n, "method": method, "runs": len(runs)}
    for key in ("success_rate", "relocated", "switching_rate", "makespan", "tamp_time"):
        c = cell(runs, MEASURES[key])
        out[key] = c.mean
    return out


def methods_of(data: Dataset) -> List[str]:
    return [m.name for m in data.methods_present()]


def comparisons(data: Dataset, sizes: Sequence[int]) -> List[Dict[str, Any]]:
    names = methods_of(data)
    rows = [reduction(data, n, ref, other) for ref in NEW if ref in names for n in sizes
            for other in names if other != ref]
    return with_holm(rows)


# --- text ---------------------------------------------------------------------------------------


def pct(x: Optional[float], signed: bool = True) -> str:
    if x is None:
        return DASH
    return f"{x * 100:+.1f} %" if signed else f"{x * 100:.1f} %"


def ci_text(ci: Optional[Sequence[float]]) -> str:
    return DASH if ci is None else f"[{ci[0] * 100:+.1f}, {ci[1] * 100:+.1f}]"


def num(x: Optional[float], fmt: str) -> str:
    return DASH if x is None else format(x, fmt)


def pval(p: Optional[float]) -> str:
    return DASH if p is None else f"{p:.1e}"


ALPHA = 0.05


def verdict(r: Dict[str, Any]) -> str:
    """"shorter" / "longer": the CI of the reduction lies above / below 0 and the test agrees (p, Holm-adjusted
    where the row has it, below ALPHA); otherwise "no clear difference"."""
    ci = r["ci95"]
    if ci is None or r["pairs"] < 2:
        return "too few pairs"
    p = r.get("p_holm", r["p"])
    significant = p is not None and p < ALPHA
    if ci[0] > 0 and significant:
        return "shorter"
    if ci[1] < 0 and significant:
        return "longer"
    return "no clear difference"


def summary_table(rows: List[Dict[str, Any]], labels: Dict[str, str]) -> List[str]:
    lines = ["| N | method | runs | success | relocated | switching rate | makespan (s) | TAMP time (s) |",
             "|---:|---|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['objects']} | {labels.get(r['method'], r['method'])} | {r['runs']} | "
                     f"{num(r['success_rate'], '.1f')} % | {num(r['relocated'], '.2f')} | "
                     f"{num(r['switching_rate'], '.1f')} % | {num(r['makespan'], '.2f')} | "
                     f"{num(r['tamp_time'], '.3f')} |")
    return lines


def reduction_table(rows: List[Dict[str, Any]], labels: Dict[str, str]) -> List[str]:
    lines = ["| N | method | vs | pairs | mean (s) | other (s) | reduction [95 % CI] | p | p (Holm) | makespan |",
             "|---:|---|---|---:|---:|---:|---|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r['objects']} | {labels.get(r['method'], r['method'])} | "
                     f"{labels.get(r['other'], r['other'])} | {r['pairs']} | {num(r['mean'], '.2f')} | "
                     f"{num(r['other_mean'], '.2f')} | {pct(r['reduction'])} {ci_text(r['ci95'])} | "
                     f"{pval(r['p'])} | {pval(r['p_holm'])} | {verdict(r)} |")
    return lines


# --- figures ------------------------------------------------------------------------------------


def _percent_bars(rows: List[Dict[str, Any]]):
    """The reductions in % and their CI as errorbar's (y, yerr)."""
    ys = [r["reduction"] * 100 for r in rows]
    lo = [(r["reduction"] - r["ci95"][0]) * 100 if r["ci95"] else 0 for r in rows]
    hi = [(r["ci95"][1] - r["reduction"]) * 100 if r["ci95"] else 0 for r in rows]
    return ys, [lo, hi]


def k300_figure(rows: List[Dict[str, Any]], labels: Dict[str, str]) -> Tuple[bytes, bytes]:
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(8.0, 3.2))
        axes = fig.subplots(1, len(NEW), sharey=True)
        for ax, ref in zip(axes, NEW):
            mine = [r for r in rows if r["method"] == ref]
            others = list(dict.fromkeys(r["other"] for r in mine))
            for k, other in enumerate(others):
                pts = [r for r in mine if r["other"] == other and r["reduction"] is not None]
                xs = [SIZES.index(r["objects"]) + (k - (len(others) - 1) / 2) * 0.12 for r in pts]
                ys, yerr = _percent_bars(pts)
                ax.errorbar(xs, ys, yerr=yerr, fmt="o", ms=4, capsize=2, color=_color(k),
                            label=labels.get(other, other))
            ax.axhline(0, color="#444444", lw=0.8)
            ax.set_xticks(range(len(SIZES)), [f"N = {n}" for n in SIZES])
            ax.set_title(f"{labels.get(ref, ref)}'s makespan reduction against")
            ax.grid(axis="y", alpha=0.3)
        axes[0].set_ylabel("reduction (%), 95 % CI")
        axes[-1].legend(loc="best")
        fig.tight_layout()
        return _save(fig)


def regimes_figure(points: List[Dict[str, Any]], scaling: float, labels: Dict[str, str],
                   pairs: Sequence[Tuple[str, str]]) -> Tuple[bytes, bytes]:
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(9.0, 3.0))
        axes = fig.subplots(1, len(SIZES), sharey=True)
        for ax, n in zip(axes, SIZES):
            for k, (ref, other) in enumerate(pairs):
                pts = sorted((p for p in points if p["objects"] == n and p["scaling"] == scaling
                              and p["method"] == ref and p["other"] == other and p["reduction"] is not None),
                             key=lambda p: p["x"])
                xs = [p["x"] + (k - (len(pairs) - 1) / 2) * 0.008 for p in pts]
                ys, yerr = _percent_bars(pts)
                ax.errorbar(xs, ys, yerr=yerr, fmt="o-", ms=3, lw=0.8, capsize=2, color=_color(k),
                            label=f"{labels.get(ref, ref)} vs {labels.get(other, other)}")
            ax.axhline(0, color="#444444", lw=0.8)
            ax.set_title(f"N = {n}, velocity scaling {scaling_text(scaling)}")
            ax.set_xlabel("robot node separation (m)")
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("makespan reduction (%), 95 % CI")
        axes[-1].legend(loc="best", fontsize=7)
        fig.tight_layout()
        return _save(fig)


def three_figure(rows: List[Dict[str, Any]], labels: Dict[str, str]) -> Tuple[bytes, bytes]:
    keys = [("switching_rate", "switching rate (%)", "task"), ("relocated", "objects relocated", "task"),
            ("success_rate", "success with motion (%)", "motion"), ("makespan", "makespan (s)", "motion")]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    with matplotlib.rc_context(RC):
        fig = Figure(figsize=(10.0, 3.2))
        axes = fig.subplots(1, len(keys))
        for ax, (key, title, level) in zip(axes, keys):
            for k, m in enumerate(methods):
                for arms, style in (("three", "-"), ("two", ":")):
                    pts = [r for r in rows if r["method"] == m and r["arms"] == arms and r["level"] == level
                           and r[key] is not None]
                    ax.plot([SIZES.index(r["objects"]) for r in pts], [r[key] for r in pts], style, marker="o",
                            ms=3, lw=1.0, color=_color(k),
                            label=f"{labels.get(m, m)}" if arms == "three" else None)
            ax.set_xticks(range(len(SIZES)), [str(n) for n in SIZES])
            ax.set_xlabel("N")
            ax.set_title(title)
            ax.grid(alpha=0.3)
        axes[0].legend(loc="best", fontsize=7, title="solid: 3 arms, dotted: 2", title_fontsize=7)
        fig.tight_layout()
        return _save(fig)


# --- the report ---------------------------------------------------------------------------------


def labels_of(data: Dataset) -> Dict[str, str]:
    return {m.name: m.label for m in data.methods}


def model_section(model: Dict[str, Any], check: Optional[Dict[str, Any]], title: str, source: str) -> List[str]:
    lines = [f"## {title}", "",
             f"Form: `{model['form']}`; `d` is the distance (m) from the standby tool point to the grasp point or "
             "place slot, `phi` the turn (rad) of that point about the base. Fitted by least squares per action "
             f"kind on {model['single_action_steps']} single-action steps of {model['runs']} runs ({source}); "
             "the overlap on the steps where several arms move; the exponent by least relative error.", "",
             "| action | constant (s) | s per m | s per rad |", "|---|---:|---:|---:|"]
    for kind, line in model["lines"].items():
        lines.append(f"| {kind} | {line['constant_s']:.3f} | {line['per_metre_s']:.3f} | {line['per_radian_s']:.3f} |")
    lines += ["", f"Overlap: {model['overlap_s']:.3f} s per arm beyond the first in a step; velocity exponent "
              f"{model['velocity_exponent']:g}. The coefficients are a fit, not physics: d and phi are correlated over "
              "the fit's geometry, so a slope may come out negative, and the model holds only for that geometry."]
    for title, doc in (("on the fit's own runs", model), ("on the K = 300 protocol's runs (not fitted on)", check)):
        if doc is None:
            continue
        lines += ["", f"Accuracy {title}: R², mean absolute error (MAE) and mean error (bias) of the estimate "
                  "against the timed durations.", "",
                  "| velocity scaling | what | n | mean (s) | R² | MAE (s) | bias (s) |",
                  "|---:|---|---:|---:|---:|---:|---:|"]
        for v, acc in doc["accuracy"].items():
            rows = [(k, a) for k, a in acc.get("single_action_steps", {}).items()]
            rows += [("every step (longest action + gripper)", acc["steps"])] if "steps" in acc else []
            rows += [("steps where several arms move", acc["steps_of_several_arms"])] if "steps_of_several_arms" in acc else []
            rows += [("makespan of a successful run", acc["makespan"])] if "makespan" in acc else []
            for what, a in rows:
                if not a.get("n"):
                    continue
                lines.append(f"| {v} | {what} | {a['n']} | {a['mean_s']:.2f} | "
                             f"{num(a.get('r2'), '.2f')} | {a['mean_absolute_error_s']:.2f} | "
                             f"{a['mean_error_s']:+.2f} |")
    return lines


def make(args) -> Dict[str, bytes]:
    files: Dict[str, bytes] = {}
    doc: Dict[str, Any] = {"format": "duet.beyond/1"}
    md: List[str] = ["# Beyond the paper: allocation on the makespan, and three arms", "",
                     "Made by `scripts/beyond.sh` (its stages and wall times are in the README, \"Beyond the "
                     "paper\"); every makespan is Duet's kinematic estimate (DESIGN §8). Comparisons pair runs by "
                     "instance where both succeeded; reduction of A vs B = (mean B − mean A)/mean B, 95 % "
                     "percentile bootstrap CI (10 000 resamples, `default_rng(2022)`); p: two-sided Wilcoxon "
                     "signed-rank test, Holm-adjusted over each table; \"shorter\" / \"longer\": the CI lies above / "
                     "below 0 and p (Holm) < 0.05.", ""]
    if args.model:
        model = read_json(args.model)
        check = read_json(args.check) if args.check else None
        md += model_section(model, check, "The duration model", "`fit-plan.json`: the calibrated preset, seed 303, "
                            "disjoint from the protocol's 2022, the calibration's 101 and the regime study's 7; node "
                            "separations 0.25, 0.5, 0.75 m; velocity scaling 1.0 and 0.1") + [""]
        doc["model"] = {"fit": model.get("accuracy"), "check": check.get("accuracy") if check else None}
    if args.model_three:
        three_model = read_json(args.model_three)
        md += model_section(three_model, None, "The duration model of the three-arm scene",
                            "the three-arm scene, seed 34, 30 instances per N, the paper's four methods") + [""]
        doc["model_three"] = three_model.get("accuracy")
    if args.k300:
        paths = [os.path.join(args.k300, f"results-n{n}.jsonl") for n in SIZES]
        data = load_results(paths)
        labels = labels_of(data)
        rows = [summary(data, n, m) for n in SIZES for m in methods_of(data)]
        comp = comparisons(data, SIZES)
        doc["k300"] = {"summary": rows, "reductions": comp}
        md += ["## The K = 300 protocol (seed 2022, the calibrated preset, with motion)", ""]
        md += summary_table(rows, labels) + [""]
        md += ["Makespan reduction of the methods beyond the paper against every other method:", ""]
        md += reduction_table(comp, labels) + [""]
        md += ["![K = 300 reductions](k300-reductions.png)", ""]
        files["k300-reductions.png"], files["k300-reductions.svg"] = k300_figure(comp, labels)
    if args.regimes:
        study = load_study(args.regimes)
        cells = load_cells(study)
        axis = study.axes[0]
        xs = {v.cell: v.x for v in axis.values}
        points: List[Dict[str, Any]] = []
        labels: Dict[str, str] = {}
        for (c, n, v), cd in cells.items():
            labels.update(labels_of(cd.data))
            names = methods_of(cd.data)
            for ref in NEW:
                for other in names:
                    if other != ref and ref in names:
                        points.append({**reduction(cd.data, n, ref, other), "cell": c, "x": xs[c], "scaling": v})
        points = with_holm(points)
        doc["regimes"] = {"axis": axis.name, "points": points}
        md += [f"## The regime study's makespan axis ({axis.name}, 100 instances per cell, seed 7)", ""]
        pairs = [("makespan", "distance"), ("makespan", "search"), ("makespan", "greedy"), ("search-l", "distance")]
        for v in study.scalings:
            name = f"regimes-v{scaling_text(v)}"
            files[name + ".png"], files[name + ".svg"] = regimes_figure(points, v, labels, pairs)
            md += [f"![velocity scaling {scaling_text(v)}]({name}.png)", ""]
        counts: Dict[str, Dict[str, int]] = {}
        for p in points:
            key = f"{labels.get(p['method'], p['method'])} vs {labels.get(p['other'], p['other'])}"
            c = counts.setdefault(key, {"above": 0, "shorter": 0, "below": 0, "longer": 0, "neither": 0})
            ci = p["ci95"] if p["pairs"] >= 2 else None
            if ci is not None and ci[0] > 0:
                c["above"] += 1
            elif ci is not None and ci[1] < 0:
                c["below"] += 1
            else:
                c["neither"] += 1
            v = verdict(p)
            if v in ("shorter", "longer"):
                c[v] += 1
        md += [f"Cells (node separation × N × velocity scaling, {len(cells)} in all) by the makespan reduction's 95 % CI, "
               "and of those the ones where the Wilcoxon test agrees after Holm's adjustment over every cell and "
               f"comparison (a strict bar: {len(points)} tests at 100 instances per cell):", "",
               "| comparison | CI above 0 (shorter) | of which Holm p < 0.05 | CI below 0 (longer) | of which Holm p < 0.05 "
               "| CI spans 0 |", "|---|---:|---:|---:|---:|---:|"]
        for key, c in counts.items():
            md.append(f"| {key} | {c['above']} | {c['shorter']} | {c['below']} | {c['longer']} | {c['neither']} |")
        md += ["", "Every cell:", "",
               "| method | vs | node separation (m) | scaling | N | pairs | reduction [95 % CI] | p (Holm) | makespan |",
               "|---|---|---:|---:|---:|---:|---|---:|---|"]
        for p in sorted(points, key=lambda p: (NEW.index(p["method"]), p["other"], p["scaling"], p["x"], p["objects"])):
            md.append(f"| {labels.get(p['method'], p['method'])} | {labels.get(p['other'], p['other'])} | {p['x']:g} | "
                      f"{scaling_text(p['scaling'])} | {p['objects']} | {p['pairs']} | {pct(p['reduction'])} "
                      f"{ci_text(p['ci95'])} | {pval(p['p_holm'])} | {verdict(p)} |")
        md.append("")
    if args.three:
        rows = []
        labels = {}
        for level in ("task", "motion"):
            for arms in ("three", "two"):
                paths = [os.path.join(args.three, f"{level}-{arms}-n{n}.jsonl") for n in SIZES]
                data = load_results(paths)
                labels.update(labels_of(data))
                for n in SIZES:
                    for m in methods_of(data):
                        rows.append({**summary(data, n, m), "arms": arms, "level": level})
        # Three arms against two, per method, on the same instances (motion).
        paired = []
        for n in SIZES:
            three = load_results([os.path.join(args.three, f"motion-three-n{n}.jsonl")])
            two = load_results([os.path.join(args.three, f"motion-two-n{n}.jsonl")])
            for m in methods_of(three):
                a = {r.instance: r for r in three.group(n, m)}
                b = {r.instance: r for r in two.group(n, m)}
                ids = sorted(i for i in a if i in b and a[i].success and b[i].success)
                x = np.asarray([a[i].makespan_s for i in ids], dtype=float)
                y = np.asarray([b[i].makespan_s for i in ids], dtype=float)
                ci = bootstrap_reduction_ci(x, y) if ids else None
                paired.append({"objects": n, "method": m, "other": m, "pairs": len(ids),
                               "mean": float(np.mean(x)) if ids else None, "other_mean": float(np.mean(y)) if ids else None,
                               "reduction": relative_reduction(x, y) if ids else None,
                               "ci95": list(ci) if ci is not None else None,
                               "p": wilcoxon(x - y).p if ids else None})
        paired = with_holm(paired)
        within = {arms: comparisons(load_results([os.path.join(args.three, f"motion-{arms}-n{n}.jsonl") for n in SIZES]),
                                    SIZES) for arms in ("three", "two")}
        doc["three"] = {"summary": rows, "three_vs_two": paired, "within": within}
        md += ["## Three arms against two on the same shelf", "",
               "The three-arm scene (`--scene three`: a 1.5 m shelf, Pandas 0.45 m apart, the middle one placing "
               "behind it) and its two-arm twin (`scripts/beyond-two-arms.py`: the same shelf, objects and "
               "targets, the middle arm removed), seed 33: task level on 1000 instances per N, with motion on "
               "the first 100. MAKESPAN uses the three-arm scene's duration model in both.", ""]
        for level, title in (("task", "Task level"), ("motion", "With motion")):
            md += [f"{title}:", "", "| arms " + summary_table([], labels)[0], "|---:" + summary_table([], labels)[1]]
            md += [f"| {3 if r['arms'] == 'three' else 2} " + summary_table([r], labels)[2]
                   for r in sorted(rows, key=lambda r: (r["objects"], r["method"], r["arms"] == "two")) if r["level"] == level]
            md.append("")
        md += ["Makespan with three arms against two, per method, on the instances where both succeeded "
               "(reduction: the third arm's):", ""]
        md += reduction_table(paired, labels) + [""]
        for arms, count in (("three", 3), ("two", 2)):
            md += [f"MAKESPAN's and SEARCH-L's makespan reduction against the other methods with {count} arms:", ""]
            md += reduction_table(within[arms], labels) + [""]
        md += ["![three arms](three-arms.png)", ""]
        files["three-arms.png"], files["three-arms.svg"] = three_figure(rows, labels)
    files[REPORT_JSON] = (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode()
    files[REPORT_MD] = ("\n".join(md).rstrip() + "\n").encode()
    return files


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = _Parser(prog="beyond.py", description="paper_results/beyond: SEARCH-L and MAKESPAN against the "
                     "paper's methods, the duration model's accuracy, and three arms against two.")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--model", help="duet durations output: the fit")
    parser.add_argument("--check", help="duet durations --model output: the model on other runs")
    parser.add_argument("--model-three", help="duet durations output: the fit on the three-arm scene")
    parser.add_argument("--k300", metavar="DIR", help="folder with results-n12/16/20.jsonl")
    parser.add_argument("--regimes", metavar="DIR", help="a duet study folder")
    parser.add_argument("--three", metavar="DIR", help="folder with task-/motion-{three,two}-nN.jsonl")
    args = parser.parse_args(argv)
    if not (args.model or args.model_three or args.k300 or args.regimes or args.three):
        parser.error("nothing to report: give --model, --model-three, --k300, --regimes or --three")
    return build_and_write(args.out, lambda: make(args), last=REPORT_MD)

#!/usr/bin/python3
"""Amendment 3 of the default preset's calibration (paper_results/calibration/README.md).

    build/experiments/duet study --plan paper_results/calibration/amendment3/levers/NAME-plan.json --out LEVERS-NAME
    scripts/calibrate-amendment3.py summary --study LEVERS-NAME [...] --out paper_results/calibration/amendment3/levers.json
    build/experiments/duet study --plan paper_results/calibration/amendment3/plan.json --out STUDY
    build/experiments/duet study --plan paper_results/calibration/amendment3/task-plan.json --out TASK
    scripts/calibrate-amendment3.py choice --study STUDY --task TASK --out paper_results/calibration/amendment3

The criterion is the README's, fixed before the sweep; this script only applies it.
"""

import argparse
import glob
import importlib.util
import json
import os
import sys

# The targets and the infeasible bound of the earlier stages, from their script.
_spec = importlib.util.spec_from_file_location("calibrate_preset", os.path.join(os.path.dirname(__file__), "calibrate-preset.py"))
_preset = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_preset)
PAPER_RELOCATED, PAPER_RANDOM_SWITCHING = _preset.PAPER_RELOCATED, _preset.PAPER_RANDOM_SWITCHING
MAX_INFEASIBLE, TIE = _preset.MAX_INFEASIBLE, _preset.TIE
SUCCESS = 93.0      # the paper's least success rate (Table I)
TIE_POINTS = 3.0    # about one standard error of a 300-run success rate
SIZES = (12, 16, 20)


def records(path):
    with open(path) as f:
        lines = [json.loads(line) for line in f if line.strip()]
    return lines[1:]


def cell_summary(folder, cell):
    """Per N and method: runs, success %, infeasible fraction of the draws, mean relocations and
    switching rate of the successful runs, mean planning time per run (ms)."""
    out = {}
    for n in SIZES:
        results = glob.glob(os.path.join(folder, cell["id"], f"results-n{n}-*.jsonl"))
        instances = glob.glob(os.path.join(folder, cell["id"], f"instances-n{n}-*.json"))
        if not results or not instances:
            continue
        with open(instances[0]) as f:
            draws = json.load(f)["generator"]["draws"]
        rs = records(results[0])
        for method in sorted({r["method"] for r in rs}):
            runs = [r for r in rs if r["method"] == method]
            ok = [r for r in runs if r["success"]]
            out.setdefault(str(n), {})[method] = {
                "runs": len(runs),
                "success_pct": round(100.0 * len(ok) / len(runs), 2),
                "infeasible": round(draws["infeasible_fraction"], 4),
                "relocated": round(sum(r["relocated"] for r in ok) / max(1, len(ok)), 3),
                "switching_pct": round(100.0 * sum(r["switching_rate"] for r in ok) / max(1, len(ok)), 2),
                "ms_per_run": round(1000.0 * sum(r["tamp_time_s"] for r in runs) / len(runs), 1),
                "collision_replans": sum(r.get("replan_causes", {}).get("collision", 0) for r in runs),
            }
    return out


def study_cells(folder):
    with open(os.path.join(folder, "study.json")) as f:
        study = json.load(f)
    labels = {v["cell"]: v["label"] for axis in study["axes"] for v in axis["values"]}
    return study, [{"id": c["id"], "label": labels.get(c["id"], c["id"]), "set": c["set"]} for c in study["cells"]]


def summary(args):
    out = []
    for folder in args.study:
        study, cells = study_cells(folder)
        for cell in cells:
            out.append({"study": os.path.basename(os.path.normpath(folder)), "label": cell["label"], "set": cell["set"],
                        "by_n": cell_summary(folder, cell)})
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    with open(os.path.splitext(args.out)[0] + ".md", "w") as f:
        f.write("| study | lever | SEARCH success % 12 / 16 / 20 | infeasible % | relocations (successful runs) | "
                "ms per run |\n|---|---|---|---|---|---|\n")
        for row in out:
            cells = [row["by_n"].get(str(n), {}).get("search") for n in SIZES]
            fmt = lambda key, scale=1.0, digits=1: " / ".join(f"{scale * c[key]:.{digits}f}" if c else "–" for c in cells)
            f.write(f"| {row['study']} | {row['label']} | {fmt('success_pct')} | {fmt('infeasible', 100.0)} | "
                    f"{fmt('relocated', 1.0, 2)} | {fmt('ms_per_run', 1.0, 0)} |\n")
    for row in out:
        line = [f"{row['label']:45s}"]
        for n in SIZES:
            s = row["by_n"].get(str(n), {}).get("search")
            line.append(f"N{n} {s['success_pct']:5.1f}% inf {100 * s['infeasible']:4.1f}% {s['ms_per_run']:5.0f} ms" if s else f"N{n} -")
        print(" | ".join(line))


def choice(args):
    _, cells = study_cells(args.study)
    _, task_cells = study_cells(args.task)
    task = {c["label"]: cell_summary(args.task, c) for c in task_cells}
    rows = []
    for cell in cells:
        by_n = cell_summary(args.study, cell)
        s = {n: by_n[str(n)]["search"] for n in SIZES}
        t = task.get(cell["label"], {})
        s_shelf = sum(((t[str(n)]["search"]["relocated"] - PAPER_RELOCATED[n]) / PAPER_RELOCATED[n]) ** 2 for n in SIZES)
        s_layout = sum(((t[str(n)]["random"]["switching_pct"] - PAPER_RANDOM_SWITCHING[n]) / PAPER_RANDOM_SWITCHING[n]) ** 2
                       for n in SIZES)
        rows.append({"label": cell["label"], "set": cell["set"],
                     "success_pct": [s[n]["success_pct"] for n in SIZES],
                     "least_success_pct": min(s[n]["success_pct"] for n in SIZES),
                     "infeasible": [s[n]["infeasible"] for n in SIZES],
                     "largest_infeasible": max(s[n]["infeasible"] for n in SIZES),
                     "relocated_motion": [s[n]["relocated"] for n in SIZES],
                     "ms_per_run": [s[n]["ms_per_run"] for n in SIZES],
                     "task_relocated": [t[str(n)]["search"]["relocated"] for n in SIZES],
                     "task_random_switching_pct": [t[str(n)]["random"]["switching_pct"] for n in SIZES],
                     "S_shelf": round(s_shelf, 4), "S_layout": round(s_layout, 4)})
    feasible = [r for r in rows if r["largest_infeasible"] <= MAX_INFEASIBLE]
    reaching = [r for r in feasible if r["least_success_pct"] >= SUCCESS]
    if reaching:
        pool, why = reaching, f"success >= {SUCCESS} % at every N"
    else:
        best = max(r["least_success_pct"] for r in feasible)
        pool = [r for r in feasible if r["least_success_pct"] >= best - TIE_POINTS]
        why = f"no candidate reaches {SUCCESS} %: the largest least success ({best} %) and those within {TIE_POINTS} points"
    least_shelf = min(r["S_shelf"] for r in pool)
    pool = [r for r in pool if r["S_shelf"] <= least_shelf + TIE]
    chosen = min(pool, key=lambda r: r["S_layout"])
    result = {"criterion": "paper_results/calibration/README.md, Amendment 3", "why": why, "chosen": chosen["label"],
              "candidates": rows}
    with open(os.path.join(args.out, "choice.json"), "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write("| candidate | SEARCH success % 12 / 16 / 20 | infeasible % 12 / 16 / 20 | task-level relocations | "
                "RANDOM switching % | S_shelf | S_layout | ms per run |\n|---|---|---|---|---|---:|---:|---|\n")
        for r in rows:
            mark = "**" if r["label"] == chosen["label"] else ""
            f.write(f"| {mark}{r['label']}{mark} | {' / '.join(f'{x:.1f}' for x in r['success_pct'])} | "
                    f"{' / '.join(f'{100 * x:.1f}' for x in r['infeasible'])} | "
                    f"{' / '.join(f'{x:.2f}' for x in r['task_relocated'])} | "
                    f"{' / '.join(f'{x:.1f}' for x in r['task_random_switching_pct'])} | {r['S_shelf']:.3f} | "
                    f"{r['S_layout']:.3f} | {' / '.join(f'{x:.0f}' for x in r['ms_per_run'])} |\n")
    frontier(rows, chosen["label"], os.path.join(args.out, "frontier.svg"))
    print(f"chosen: {chosen['label']} ({why})")


def frontier(rows, chosen, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "duet"
    plt.rcParams["svg.fonttype"] = "none"
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for r in rows:
        for ax, x in ((axes[0], 100 * r["largest_infeasible"]), (axes[1], sum(r["task_relocated"]) / 3)):
            ax.scatter([x], [r["least_success_pct"]], color="C3" if r["label"] == chosen else "C0")
            ax.annotate(r["label"], (x, r["least_success_pct"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    axes[0].axvline(100 * MAX_INFEASIBLE, color="grey", linestyle="--", linewidth=1)
    for ax in axes:
        ax.axhline(SUCCESS, color="grey", linestyle=":", linewidth=1)
        ax.set_ylabel("least SEARCH success over N (%)")
    axes[0].set_xlabel("largest infeasible fraction of the draws over N (%)")
    axes[1].set_xlabel("SEARCH's mean relocations, task level, mean over N")
    fig.suptitle("Amendment 3: success against feasibility and relocations (seed 101, K = 300)")
    fig.tight_layout()
    fig.savefig(path, metadata={"Date": None})


def main(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("summary")
    s.add_argument("--study", nargs="+", required=True)
    s.add_argument("--out", required=True)
    c = sub.add_parser("choice")
    c.add_argument("--study", required=True)
    c.add_argument("--task", required=True)
    c.add_argument("--out", required=True)
    args = p.parse_args(argv)
    {"summary": summary, "choice": choice}[args.command](args)


if __name__ == "__main__":
    main(sys.argv[1:])

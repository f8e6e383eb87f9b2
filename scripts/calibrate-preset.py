#!/usr/bin/python3
"""The default preset's calibration (paper_results/calibration/README.md, docs/design.md §14).

    scripts/calibrate-preset.py shelf-plan  --out paper_results/calibration/shelf-plan.json
    build/experiments/duet study --plan paper_results/calibration/shelf-plan.json --out STUDY1
    scripts/calibrate-preset.py shelf-choice --study STUDY1 --out paper_results/calibration
    scripts/calibrate-preset.py layout-plan --choice paper_results/calibration/shelf-choice.json \
        --out paper_results/calibration/layout-plan.json
    build/experiments/duet study --plan paper_results/calibration/layout-plan.json --out STUDY2
    scripts/calibrate-preset.py layout-choice --study STUDY2 --out paper_results/calibration

Amendment 1 (motion success as a constraint):

    scripts/calibrate-preset.py motion-plan --stage shelf --table paper_results/calibration/shelf-choice.json \
        --out paper_results/calibration/shelf-motion-plan.json
    build/experiments/duet study --plan paper_results/calibration/shelf-motion-plan.json --out STUDY3
    scripts/calibrate-preset.py motion-choice --stage shelf --table paper_results/calibration/shelf-choice.json \
        --study STUDY3 --out paper_results/calibration
    (then layout-plan --choice shelf-motion-choice.json, the layout study, layout-choice into a new folder,
    and the same two motion steps with --stage layout)

The criterion is the README's, fixed before the sweep; this script only applies it.
"""

import argparse
import json
import os
import sys

PAPER_RELOCATED = {12: 2.40, 16: 3.30, 20: 4.00}          # Table I, SEARCH
PAPER_RANDOM_SWITCHING = {12: 41.1, 16: 39.5, 20: 33.1}   # Table I, RANDOM (%)
MAX_INFEASIBLE = 0.10
TIE = 0.005
SEED = 101
COUNT = 1000
MOTION_COUNT = 200          # Amendment 1: the first 200 instances per N of the sweep's sets
MOTION_TOLERANCE = 3.0      # points below the first preset's success
REFERENCE = {"label": "paper-v1 (reference)",
             "set": {"tgraph": {"rule": "disc", "gripper_radius": 0.060, "margin": 0.005}}}

RADII = [(0.020, 0.030), (0.025, 0.035), (0.030, 0.035)]
TARGET_Y_MIN = [0.0, 0.25, 0.35, 0.40]
NODE_SEPARATIONS = [0.25, 0.30, 0.40, 0.50, 0.60]


def hand(h):
    return {"rule": "hand", "hand_half_width": h, "standoff": 0.05, "finger_thickness": 0.02,
            "finger_clearance": 0.005, "margin": 0.005}


def disc(r):
    return {"rule": "disc", "gripper_radius": r, "margin": 0.005}


RULES = [("disc 0.045", disc(0.045)), ("disc 0.060", disc(0.060)),
         ("hand 0.045", hand(0.045)), ("hand 0.055", hand(0.055)), ("hand 0.065", hand(0.065))]


def plan(axis_name, values, note):
    return {"format": "duet.study-plan/1", "note": note, "scene": "paper-v1", "objects": [12, 16, 20],
            "methods": ["search", "greedy", "distance", "random"], "count": COUNT, "seed": SEED, "motion": "none",
            "axes": [{"name": axis_name, "values": values}]}


def write_json(path, doc):
    with open(path, "w") as f:
        json.dump(doc, f, indent=1, sort_keys=False)
        f.write("\n")


def shelf_plan(args):
    values = []
    for label, rule in RULES:
        for lo, hi in RADII:
            for y in TARGET_Y_MIN:
                values.append({"label": "%s | r %.3f-%.3f | y>=%.2f" % (label, lo, hi, y),
                               "set": {"tgraph": rule, "objects.radius_min": lo,
                                       "objects.radius_max": hi, "target_region.y_min": y}})
    write_json(args.out, plan("shelf", values, "stage 1 of paper_results/calibration/README.md"))


def cells(study):
    with open(os.path.join(study, "report", "regimes.json")) as f:
        report = json.load(f)
    with open(os.path.join(study, "study.json")) as f:
        index = json.load(f)
    by_cell = {}
    for c in report["cells"]:
        by_cell.setdefault(c["cell"], {})[c["objects"]] = c
    values = index["axes"][0]["values"]
    return [(v, by_cell[v["cell"]]) for v in values]


def score(per_n, key, paper):
    return sum(((per_n[n][key] - p) / p) ** 2 for n, p in paper.items())


def summarise(study):
    rows = []
    for value, per_n in cells(study):
        row = {"label": value["label"], "set": value["set"], "cell": value["cell"], "per_n": {}}
        for n in sorted(per_n):
            c = per_n[n]
            row["per_n"][n] = {"search_relocated": c["methods"]["search"]["relocated"]["mean"],
                               "random_switching": c["methods"]["random"]["switching_rate"]["mean"],
                               "infeasible": c["infeasible_fraction"],
                               "search_switching": c["methods"]["search"]["switching_rate"]["mean"]}
        row["max_infeasible"] = max(r["infeasible"] for r in row["per_n"].values())
        row["feasible"] = row["max_infeasible"] <= MAX_INFEASIBLE
        row["score_shelf"] = score(row["per_n"], "search_relocated", PAPER_RELOCATED)
        row["score_layout"] = score(row["per_n"], "random_switching", PAPER_RANDOM_SWITCHING)
        rows.append(row)
    return rows


# Each stage's score and how ties within TIE of the best are broken.
STAGES = {"shelf": ("score_shelf", lambda r: (r["max_infeasible"], r["label"])),
          "layout": ("score_layout", lambda r: (-r["set"]["layout.node_separation"],))}


def ranked(rows, stage):
    """The feasible candidates in the order the stage's score ranks them (ties as the stage breaks them)."""
    key, tie = STAGES[stage]
    feasible = [r for r in rows if r["feasible"]]
    out = []
    while feasible:
        best = min(r[key] for r in feasible)
        nxt = min((r for r in feasible if r[key] <= best + TIE), key=tie)
        out.append(nxt)
        feasible.remove(nxt)
    return out


def choose(rows, stage):
    order = ranked(rows, stage)
    if not order:
        sys.exit("calibrate-preset: no candidate keeps infeasible draws at or below 10 % at every N")
    return order[0]


def table(rows, key, chosen):
    lines = ["| candidate | SEARCH relocated 12/16/20 | RANDOM switching % 12/16/20 | infeasible % 12/16/20 | score |",
             "|---|---|---|---|---:|"]
    for r in sorted(rows, key=lambda r: (not r["feasible"], r[key])):
        p = r["per_n"]
        mark = "**" if r is chosen else ""
        lines.append("| %s%s%s%s | %s | %s | %s | %.3f |" % (
            mark, r["label"].replace("|", "\\|"), mark, "" if r["feasible"] else " (infeasible > 10 %)",
            " / ".join("%.2f" % p[n]["search_relocated"] for n in sorted(p)),
            " / ".join("%.1f" % p[n]["random_switching"] for n in sorted(p)),
            " / ".join("%.1f" % (100 * p[n]["infeasible"]) for n in sorted(p)), r[key]))
    return "\n".join(lines) + "\n"


def write_choice(out, name, rows, key, chosen):
    write_json(os.path.join(out, name + "-choice.json"),
               {"format": "duet.calibration/2", "criterion": "paper_results/calibration/README.md", "score": key,
                "chosen": chosen, "candidates": rows})
    with open(os.path.join(out, name + "-table.md"), "w") as f:
        f.write(table(rows, key, chosen))
    print("chosen: %s (score %.4f)" % (chosen["label"], chosen[key]))


def shelf_choice(args):
    rows = summarise(args.study)
    chosen = choose(rows, "shelf")
    write_choice(args.out, "shelf", rows, "score_shelf", chosen)


def layout_plan(args):
    with open(args.choice) as f:
        shelf = json.load(f)["chosen"]["set"]
    values = [{"label": "%.2f" % s, "x": s, "set": dict(shelf, **{"layout.node_separation": s})}
              for s in NODE_SEPARATIONS]
    write_json(args.out, plan("node separation", values, "stage 2 of paper_results/calibration/README.md"))


def layout_choice(args):
    rows = summarise(args.study)
    chosen = choose(rows, "layout")
    write_choice(args.out, "layout", rows, "score_layout", chosen)


def ordered_candidates(table, stage):
    """The feasible candidates of a task-level stage's choice file, ranked."""
    with open(table) as f:
        return ranked(json.load(f)["candidates"], stage)


def motion_plan(args):
    values = [REFERENCE] + [{"label": r["label"], "set": r["set"]} for r in ordered_candidates(args.table, args.stage)]
    doc = plan(args.stage, values, "Amendment 1 of paper_results/calibration/README.md: the motion check of stage " +
               ("1" if args.stage == "shelf" else "2"))
    doc.update({"methods": ["search"], "count": MOTION_COUNT, "motion": "rrtconnect", "velocity_scalings": [1.0]})
    write_json(args.out, doc)


def motion_choice(args):
    ranked = ordered_candidates(args.table, args.stage)
    success = {}
    for value, per_n in cells(args.study):
        success[value["label"]] = {n: per_n[n]["methods"]["search"]["success_rate"]["mean"] for n in sorted(per_n)}
    ref = success[REFERENCE["label"]]
    key = STAGES[args.stage][0]
    rows, first_meeting = [], None
    for r in ranked:
        s = success[r["label"]]
        ok = all(s[n] >= ref[n] - MOTION_TOLERANCE for n in ref)
        rows.append(dict(r, motion_success=s, least_success=min(s.values()), meets_motion=ok))
        if ok and first_meeting is None:
            first_meeting = rows[-1]
    # Amendment 2: the largest least-over-N success; within MOTION_TOLERANCE of it
    # are ties, broken by the stage's score (then, for layouts, the larger separation).
    best = max(r["least_success"] for r in rows)
    ties = [r for r in rows if r["least_success"] >= best - MOTION_TOLERANCE]
    if args.stage == "shelf":
        chosen = min(ties, key=lambda r: (r[key], r["label"]))
    else:
        chosen = min(ties, key=lambda r: (r[key], -r["set"]["layout.node_separation"]))
    esc = lambda label: label.replace("|", "\\|")
    lines = ["| rank | candidate | score | SEARCH success % 12/16/20 | least | Amendment 1 |", "|---:|---|---:|---|---:|---|",
             "| – | %s | – | %s | %.1f | – |" % (REFERENCE["label"], " / ".join("%.1f" % ref[n] for n in sorted(ref)),
                                              min(ref.values()))]
    for i, r in enumerate(rows, 1):
        mark = "**" if r is chosen else ""
        lines.append("| %d | %s%s%s | %.3f | %s | %.1f | %s |" % (
            i, mark, esc(r["label"]), mark, r[key], " / ".join("%.1f" % r["motion_success"][n] for n in sorted(ref)),
            r["least_success"], "meets" if r["meets_motion"] else "no"))
    with open(os.path.join(args.out, args.stage + "-motion-table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    write_json(os.path.join(args.out, args.stage + "-motion-choice.json"),
               {"format": "duet.calibration/2", "criterion": "paper_results/calibration/README.md, Amendments 1 and 2",
                "score": key, "reference": {"label": REFERENCE["label"], "motion_success": ref},
                "tolerance_points": MOTION_TOLERANCE, "first_meeting_amendment_1": first_meeting,
                "chosen": chosen, "candidates": rows})
    if first_meeting is None:
        print("Amendment 1: no candidate meets the motion constraint")
    print("chosen (Amendment 2): %s (score %.4f, success %s)" % (chosen["label"], chosen[key], chosen["motion_success"]))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    for name, fn, opts in [("shelf-plan", shelf_plan, ["--out"]), ("shelf-choice", shelf_choice, ["--study", "--out"]),
                           ("layout-plan", layout_plan, ["--choice", "--out"]),
                           ("layout-choice", layout_choice, ["--study", "--out"]),
                           ("motion-plan", motion_plan, ["--stage", "--table", "--out"]),
                           ("motion-choice", motion_choice, ["--stage", "--table", "--study", "--out"])]:
        s = sub.add_parser(name)
        for o in opts:
            s.add_argument(o, required=True)
        s.set_defaults(fn=fn)
    args = p.parse_args()
    args.fn(args)


if __name__ == "__main__":
    main()

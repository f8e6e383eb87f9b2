#!/usr/bin/python3
"""Calibrate the gripper surrogate radius r_g (docs/design.md §5).

r_g is the one geometric parameter of the T-graph that the paper does not
publish.  We choose it so that SEARCH's mean number of objects relocated per N
is near the paper's Table I (2.40 / 3.30 / 4.00), from a task-level sweep on
instance seeds that are *not* the protocol's (2022), before any switching or
makespan comparison is looked at.

For every r_g of the grid this script writes a scene with that r_g (the rest
is the `paper` preset), draws `--count` instances per N with `--seed`, runs all
four methods at task level and records the mean (sd) relocated per method and
how often the first draw of an instance was redrawn.  It writes sweep.csv,
sweep.json and sweep.png/.svg into --out and prints the chosen value: the one
minimising the summed squared relative error of SEARCH's means against the
paper's, the smaller r_g on a tie.

Usage: scripts/calibrate-gripper-radius.py --duet build/experiments/duet \
           --out paper_results/paper-v1/calibration
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

PAPER_SEARCH_RELOCATED = {12: 2.40, 16: 3.30, 20: 4.00}
METHODS = ["search", "greedy", "distance", "random"]


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("calibrate-gripper-radius: %s failed: %s" % (" ".join(cmd), p.stderr.strip()))
    return p


def sweep_point(duet, base_scene, rg, margin, sizes, count, seed, tmp):
    scene = dict(base_scene)
    scene["tgraph"] = {"gripper_radius": rg, "margin": margin}
    scene_path = os.path.join(tmp, "scene.json")
    with open(scene_path, "w") as f:
        json.dump(scene, f)
    point = {"gripper_radius": rg, "margin": margin, "sizes": {}}
    for n in sizes:
        inst = os.path.join(tmp, "instances-n%d.json" % n)
        res = os.path.join(tmp, "results-n%d.jsonl" % n)
        if os.path.exists(res):
            os.remove(res)
        run([duet, "generate", "--scene", scene_path, "--objects", str(n), "--count", str(count),
             "--seed", str(seed), "--out", inst])
        run([duet, "run", "--instances", inst, "--methods", ",".join(METHODS), "--motion", "none",
             "--no-progress", "--out", res])
        with open(res) as f:
            records = [json.loads(line) for line in f][1:]
        cell = {}
        for m in METHODS:
            k = np.array([r["relocated"] for r in records if r["method"] == m and r["success"]], float)
            cell[m] = {"mean": float(k.mean()), "sd": float(k.std(ddof=1)), "runs": int(k.size)}
        point["sizes"][str(n)] = cell
    return point


def score(point):
    return sum(((point["sizes"][str(n)]["search"]["mean"] - target) / target) ** 2
               for n, target in PAPER_SEARCH_RELOCATED.items())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duet", required=True, help="the duet binary")
    ap.add_argument("--out", required=True, help="folder for sweep.csv/json/png/svg")
    ap.add_argument("--seed", type=int, default=101, help="instance seed (not the protocol's 2022)")
    ap.add_argument("--count", type=int, default=300, help="instances per N")
    ap.add_argument("--margin", type=float, default=0.005)
    ap.add_argument("--grid", default="0.020:0.0901:0.005", help="start:stop:step of r_g (m)")
    args = ap.parse_args()
    if args.seed == 2022:
        sys.exit("calibrate-gripper-radius: seed 2022 is the protocol's; calibrate on other seeds")
    start, stop, step = (float(v) for v in args.grid.split(":"))
    grid = [round(v, 4) for v in np.arange(start, stop, step)]
    sizes = sorted(PAPER_SEARCH_RELOCATED)

    with tempfile.TemporaryDirectory() as tmp:
        base_path = os.path.join(tmp, "base.json")
        run([args.duet, "generate", "--scene", "paper", "--objects", "2", "--count", "1",
             "--seed", "1", "--out", base_path])
        with open(base_path) as f:
            base_scene = json.load(f)["scene"]
        points = []
        for rg in grid:
            try:
                points.append(sweep_point(args.duet, base_scene, rg, args.margin, sizes, args.count,
                                          args.seed, tmp))
            except SystemExit as e:  # the sampler gives up: the shelf cannot hold such instances
                print("r_g = %.4f: %s" % (rg, e), file=sys.stderr)
                continue
            p = points[-1]
            print("r_g = %.4f  SEARCH relocated %s  score %.4f" % (
                rg, " / ".join("%.2f" % p["sizes"][str(n)]["search"]["mean"] for n in sizes), score(p)),
                flush=True)
    best = min(points, key=lambda p: (round(score(p), 12), p["gripper_radius"]))

    os.makedirs(args.out, exist_ok=True)
    summary = {"format": "duet.calibration/1", "parameter": "tgraph.gripper_radius",
               "criterion": "min sum over N of ((SEARCH mean relocated - paper) / paper)^2",
               "paper_search_relocated": {str(n): v for n, v in PAPER_SEARCH_RELOCATED.items()},
               "seed": args.seed, "count": args.count, "margin": args.margin,
               "chosen": best["gripper_radius"], "points": points}
    with open(os.path.join(args.out, "sweep.json"), "w") as f:
        json.dump(summary, f, indent=1, sort_keys=True)
        f.write("\n")
    with open(os.path.join(args.out, "sweep.csv"), "w") as f:
        f.write("gripper_radius,margin,objects,method,mean_relocated,sd_relocated,runs\n")
        for p in points:
            for n in sizes:
                for m in METHODS:
                    c = p["sizes"][str(n)][m]
                    f.write("%.4f,%.4f,%d,%s,%.4f,%.4f,%d\n" % (p["gripper_radius"], p["margin"], n, m,
                                                              c["mean"], c["sd"], c["runs"]))
    plot(points, sizes, best["gripper_radius"], args.out)
    print("chosen r_g = %.4f (margin %.4f)" % (best["gripper_radius"], args.margin))


def plot(points, sizes, chosen, out):
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "duet"
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    rg = [p["gripper_radius"] for p in points]
    for n, colour in zip(sizes, ["tab:blue", "tab:orange", "tab:green"]):
        ax.plot(rg, [p["sizes"][str(n)]["search"]["mean"] for p in points], "o-", color=colour, ms=3,
                label="SEARCH, N = %d" % n)
        ax.axhline(PAPER_SEARCH_RELOCATED[n], color=colour, ls="--", lw=0.8)
    ax.axvline(chosen, color="grey", lw=0.8)
    ax.set_xlabel("gripper surrogate radius r_g (m), margin fixed")
    ax.set_ylabel("mean objects relocated (task level)")
    ax.set_title("r_g sweep; dashed: paper's Table I; grey: chosen")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "sweep.png"), dpi=120, metadata={"Software": None})
    fig.savefig(os.path.join(out, "sweep.svg"), metadata={"Date": None})


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Prints the README's reproduction tables from the committed reproductions.

    /usr/bin/python3 scripts/readme-tables.py paper_results/reproduction paper_results/reproduction-k300

Three Markdown blocks: Table I and II per K (each reproduction's table1.md and table2.md, Duet's
means with the paper's in parentheses, the makespan per N from the results files as table2.md
computes it at N = 20), the paired statistics of both K side by side (statistics.json), and the
headline claim of both K (statistics.json's claim).  The README's tables are pasted from it, so
that they are the committed files' numbers.
"""
import json
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "analysis"))
from duet_analysis import tables  # noqa: E402
from duet_analysis.results import load_results  # noqa: E402

METHODS = ("SEARCH", "GREEDY", "DISTANCE", "RANDOM")
ROWS = ("Switching rate (%)", "#objects relocated", "Success rate (%)", "#replanning", "TAMP time (s)")


def cells(table_md):
    """{(N, measure, 'Duet'|'paper'): [4 strings]} from a table1.md."""
    out, n, measure = {}, None, None
    for line in open(table_md):
        m = re.match(r"## N = (\d+)", line)
        if m:
            n = int(m.group(1))
            continue
        if not line.startswith("| ") or n is None:
            continue
        parts = [p.strip() for p in line.strip().strip("|").split("|")]
        if parts[0]:
            measure = parts[0]
        if parts[1] in ("Duet", "paper"):
            out[(n, measure, parts[1])] = parts[2:6]
    return out


def mean(cell):
    return cell.split(" (")[0]


def makespans(folder, n):
    """Duet's mean makespan of successful runs per method at N, formatted as table2.md does."""
    runs = load_results([os.path.join(folder, f"results-n{n}.jsonl")]).runs
    out = []
    for m in METHODS:
        values = [r.makespan_s for r in runs if r.method == m.lower() and r.success and r.makespan_s is not None]
        out.append(tables.fmt_sig(sum(values) / len(values)) if values else "–")
    return out


def table(folder):
    c = cells(os.path.join(folder, "table1.md"))
    t2 = {}
    for line in open(os.path.join(folder, "table2.md")):
        parts = [p.strip() for p in line.strip().strip("|").split("|")]
        if len(parts) >= 6 and parts[1] == "paper" and prev.startswith("Total execution"):
            t2 = dict(zip(METHODS, (mean(x) for x in parts[2:6])))
        if len(parts) >= 2 and parts[0]:
            prev = parts[0]
    print("| N | method | switching rate (%) | #objects relocated | success (%) | #replanning | TAMP time (s) | makespan (s), kinematic |")
    print("|---|---|---|---|---|---|---|---|")
    for n in (12, 16, 20):
        ms = makespans(folder, n)
        for i, m in enumerate(METHODS):
            row = [f"{mean(c[(n, r, 'Duet')][i])} ({mean(c[(n, r, 'paper')][i])})" for r in ROWS]
            paper_ms = t2.get(m, "–") if n == 20 else "–"
            print(f"| {n} | {m} | " + " | ".join(row) + f" | {ms[i]} ({paper_ms}) |")


def stats(k30, k300):
    a = json.load(open(os.path.join(k30, "statistics.json")))["comparisons"]
    b = json.load(open(os.path.join(k300, "statistics.json")))["comparisons"]

    def key(c):
        return (c["objects"], c["method"])

    def fmt(c, unit_ci=True):
        d, (lo, hi) = c["mean_difference"], c["ci95"]
        p = c["p_holm"]
        ps = "n/a" if p is None else (f"{p:.3f}" if p >= 0.001 else f"{p:.1e}")
        return f"{d:+.1f} [{lo:+.1f}, {hi:+.1f}], {ps}" if unit_ci else f"{d:+.1f}, {ps}"

    def fmt_s(c):
        d, (lo, hi) = c["mean_difference"], c["ci95"]
        p = c["p_holm"]
        ps = "n/a" if p is None else (f"{p:.3f}" if p >= 0.001 else f"{p:.1e}")
        return f"{d:+.2f} [{lo:+.2f}, {hi:+.2f}], {ps}"

    sa = {key(c): c for c in a["switching_rate"]}
    ma = {key(c): c for c in a["makespan"]}
    sb = {key(c): c for c in b["switching_rate"]}
    mb = {key(c): c for c in b["makespan"]}
    print("| N | SEARCH vs | K = 30: switching rate, Δ (pp) [95 % CI], p (Holm) | K = 30: makespan, Δ (s) [95 % CI], p (Holm) | K = 300: switching rate, Δ (pp), p (Holm) | K = 300: makespan, Δ (s) [95 % CI], p (Holm) |")
    print("|---|---|---|---|---|---|")
    for k in sorted(sa, key=lambda k: (k[0], ["greedy", "distance", "random"].index(k[1]))):
        print(f"| {k[0]} | {k[1].upper()} | {fmt(sa[k])} | {fmt_s(ma[k])} | {fmt(sb[k], False)} | {fmt_s(mb[k])} |")


def claim(k30, k300):
    a = json.load(open(os.path.join(k30, "statistics.json")))["claim"]["rows"]
    b = json.load(open(os.path.join(k300, "statistics.json")))["claim"]["rows"]
    paper = {"greedy": "20.1 %", "distance": "27.3 %", "random": "22.9 %"}
    print("| SEARCH vs | K = 30: pairs | reduction, Duet [95 % CI] | K = 300: pairs | reduction, Duet [95 % CI] | paper |")
    print("|---|---:|---|---:|---|---|")
    for x, y in zip(a, b):
        def red(r):
            lo, hi = r["ci95"]
            return f"{100 * r['reduction']:.1f} % [{100 * lo:.1f} %, {100 * hi:.1f} %]"
        print(f"| {x['method'].upper()} | {x['n_pairs']} | {red(x)} | {y['n_pairs']} | {red(y)} | {paper[x['method']]} |")


if __name__ == "__main__":
    k30, k300 = sys.argv[1], sys.argv[2]
    for folder, name in ((k30, "K = 30"), (k300, "K = 300")):
        print(f"**{name}**\n")
        table(folder)
        print()
    stats(k30, k300)
    print()
    claim(k30, k300)

"""Fig. 7 and Fig. 8 of the paper (Section V), redrawn from Duet's runs with the paper's values.

Figures are built on matplotlib's object API (no pyplot state) under fixed rcParams, and saved
without dates or software tags and with a fixed SVG hash salt, so that the same inputs give the
same PNG and SVG bytes.
"""

from __future__ import annotations

import colorsys
import io
from typing import Dict, List, Optional, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")  # noqa: E402  (before anything imports a backend)
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

import numpy as np  # noqa: E402

from .results import BREAKDOWN_FIELDS, Dataset, PaperTable  # noqa: E402
from .stats import PAPER_TEXT_REDUCTIONS, REFERENCE  # noqa: E402
from .tables import MEASURES, TABLE2_OBJECTS, Cell, cell  # noqa: E402

DPI = 100
RC = {
    "svg.hashsalt": "duet-analysis",
    "svg.fonttype": "path",
    "font.family": "DejaVu Sans",
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "legend.fontsize": 8.0,
    "figure.dpi": DPI,
    "savefig.dpi": DPI,
    "path.simplify": True,
}
# One colour per method, by its place among the methods present (header order): matplotlib's tab10 (grey
# last) and then tab20's light shades; past those, hues spread by the golden angle. Deterministic.
COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
          "#bcbd22", "#17becf", "#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94",
          "#f7b6d2", "#dbdb8d", "#9edae5", "#c7c7c7"]
BREAKDOWN_LABELS = {"task_planning_time_s": "task planning", "motion_planning_time_s": "motion planning",
                    "timing_time_s": "timing", "other": "other"}
HATCHES = ["", "///", "...", "xxx"]


def _color(i: int) -> str:
    if i < len(COLORS):
        return COLORS[i]
    hue = ((i - len(COLORS)) * 0.381966) % 1.0  # golden-angle steps: distinct, never repeating
    r, g, b = colorsys.hsv_to_rgb(hue, 0.75, 0.8)
    return f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"


def _save(fig: Figure) -> Tuple[bytes, bytes]:
    png, svg = io.BytesIO(), io.BytesIO()
    fig.savefig(png, format="png", dpi=DPI, metadata={"Software": None})
    fig.savefig(svg, format="svg", metadata={"Date": None})
    return png.getvalue(), svg.getvalue()


def _empty(ax: Axes, text: str) -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, wrap=True, color="#555555")
    ax.set_xticks([])
    ax.set_yticks([])


def _grouped(ax: Axes, sizes: Sequence[int], labels: Sequence[str],
             ours: Dict[Tuple[int, int], Cell], paper: Dict[Tuple[int, int], Tuple[float, Optional[float]]],
             ylabel: str, paper_errors: bool = False) -> None:
    """Bars (Duet, mean with sd) grouped by N, one colour per method; paper means as diamonds beside."""
    k = len(labels)
    width = 0.8 / max(k, 1)
    for j, label in enumerate(labels):
        xs = [i + (j - (k - 1) / 2) * width for i in range(len(sizes))]
        for x, n in zip(xs, sizes):
            c = ours.get((n, j))
            if c is not None and c.mean is not None:
                ax.bar(x, c.mean, width * 0.9, color=_color(j), yerr=c.sd if c.sd is not None else None,
                       capsize=2, error_kw={"elinewidth": 0.8, "ecolor": "#333333"})
            p = paper.get((n, j))
            if p is not None:
                err = p[1] if paper_errors and p[1] is not None else None
                if ours:  # beside Duet's bar, hollow
                    ax.errorbar(x + width * 0.3, p[0], yerr=err, fmt="D", ms=4.5, mfc="white", mec="black",
                                mew=0.9, ecolor="black", elinewidth=0.6, capsize=1.5)
                else:  # the paper alone on this axis: in the method's colour
                    ax.errorbar(x, p[0], yerr=err, fmt="D", ms=5.5, mfc=_color(j), mec="black",
                                mew=0.6, ecolor="#333333", elinewidth=0.8, capsize=2)
    if not ours and any(all((n, j) not in paper for n in sizes) for j in range(k)):
        ax.set_xlim(-0.5, len(sizes) - 0.5)  # the paper alone, without a method of one's own: keep its slot
    ax.set_xticks(range(len(sizes)))
    ax.set_xticklabels([f"N = {n}" for n in sizes])
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))  # microsecond task-level times
    ax.grid(axis="y", linewidth=0.4, alpha=0.5)
    ax.set_axisbelow(True)


def _legend_handles(labels: Sequence[str], paper_marker: bool) -> List[object]:
    handles: List[object] = [Patch(color=_color(j), label=label) for j, label in enumerate(labels)]
    if paper_marker:
        handles.append(Line2D([], [], marker="D", ls="", mfc="white", mec="black", label="paper (mean)"))
    return handles


def _figure_legend(fig: Figure, labels: Sequence[str]) -> None:
    """One key for all panels, below them, so that no legend hides a bar."""
    fig.legend(handles=_legend_handles(labels, True), loc="lower center", ncol=len(labels) + 1, frameon=False)


def _cells(data: Dataset, sizes: Sequence[int], key: str) -> Dict[Tuple[int, int], Cell]:
    methods = data.methods_present()
    return {(n, j): cell(data.group(n, m.name), MEASURES[key]) for n in sizes for j, m in enumerate(methods)}


def _paper_cells(data: Dataset, paper: PaperTable, sizes: Sequence[int], key: str):
    out = {}
    for j, m in enumerate(data.methods_present()):
        for n in sizes:
            v = paper.cell(n, key, m.label)
            if v is not None:
                out[(n, j)] = v
    return out


def _breakdown(data: Dataset, n: int, method: str) -> Optional[List[float]]:
    """Mean seconds per planning stage over all runs, with the unattributed rest as "other"."""
    runs = data.group(n, method)
    if not runs or any(r.breakdown is None for r in runs):
        return None
    parts = np.mean(np.asarray([r.breakdown for r in runs], dtype=float), axis=0)
    total = float(np.mean([r.tamp_time_s for r in runs]))
    return [float(p) for p in parts] + [max(0.0, total - float(parts.sum()))]


def _tamp_panel(ax: Axes, data: Dataset, sizes: Sequence[int]) -> bool:
    """Fig. 7b: Duet's TAMP time, stacked by stage when every record carries the breakdown."""
    methods = data.methods_present()
    labels = [m.label for m in methods]
    totals = _cells(data, sizes, "tamp_time")
    stacked = data.has_breakdown()
    if not stacked:
        _grouped(ax, sizes, labels, totals, {}, "TAMP time per run, Duet (s)")
        return False
    k = len(methods)
    width = 0.8 / max(k, 1)
    for j, m in enumerate(methods):
        for i, n in enumerate(sizes):
            parts = _breakdown(data, n, m.name)
            if parts is None:
                continue
            x = i + (j - (k - 1) / 2) * width
            bottom = 0.0
            for h, value in enumerate(parts):
                ax.bar(x, value, width * 0.9, bottom=bottom, color=_color(j), hatch=HATCHES[h],
                       edgecolor="white", linewidth=0.0)
                bottom += value
            c = totals[(n, j)]
            if c.mean is not None and c.sd is not None:
                ax.errorbar(x, c.mean, yerr=c.sd, fmt="none", ecolor="#333333", elinewidth=0.8, capsize=2)
    ax.set_xticks(range(len(sizes)))
    ax.set_xticklabels([f"N = {n}" for n in sizes])
    ax.set_ylabel("TAMP time per run, Duet (s)")
    ax.set_ylim(bottom=0)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))
    ax.grid(axis="y", linewidth=0.4, alpha=0.5)
    ax.set_axisbelow(True)
    return True


def fig7(data: Dataset, paper: PaperTable) -> Tuple[bytes, bytes]:
    """(a) switching rate, (b) Duet's TAMP time, (c) the paper's TAMP time on its own axis (its times
    are about two orders of magnitude longer: MoveIt on a Ryzen 7 2700)."""
    with matplotlib.rc_context():
        matplotlib.rcdefaults()
        matplotlib.rcParams.update(RC)
        sizes = data.sizes()
        labels = [m.label for m in data.methods_present()]
        fig = Figure(figsize=(15.0, 5.0))
        axes = fig.subplots(1, 3)
        _grouped(axes[0], sizes, labels, _cells(data, sizes, "switching_rate"),
                 _paper_cells(data, paper, sizes, "switching_rate"), "switching rate (%)")
        axes[0].set_title("(a) Switching rate (%), successful runs")
        stacked = _tamp_panel(axes[1], data, sizes)
        axes[1].set_title("(b) TAMP time per run, Duet (s)" + (", by stage" if stacked else ""))
        if stacked:
            low, high = axes[1].get_ylim()
            axes[1].set_ylim(low, high * 1.3)  # room for the stage key above the bars
            stages = [Patch(facecolor="#777777", hatch=HATCHES[h], edgecolor="white", label=BREAKDOWN_LABELS[k])
                      for h, k in enumerate(list(BREAKDOWN_FIELDS) + ["other"])]
            axes[1].legend(handles=stages, loc="upper left", frameon=False)
        paper_tamp = _paper_cells(data, paper, sizes, "tamp_time")
        if paper_tamp:
            _grouped(axes[2], sizes, labels, {}, paper_tamp, "TAMP time per run, paper (s)", paper_errors=True)
        else:
            _empty(axes[2], "the paper reports no TAMP time for these N")
        axes[2].set_title("(c) TAMP time per run, paper (s), mean and sd:\n"
                          "MoveIt on a Ryzen 7 2700, on its own scale")
        _figure_legend(fig, labels)
        if any(f.motion == "none" for f in data.files):
            fig.text(0.99, 0.01, "Task-level results (--motion none): Duet's TAMP times are task planning only",
                     ha="right", va="bottom", fontsize=7.5, color="#555555")
        fig.suptitle("Fig. 7: task and motion planning. Bars: Duet, mean with sd error bars; diamonds: the paper",
                     fontsize=10)
        fig.tight_layout(rect=(0, 0.07, 1, 0.95))
        return _save(fig)


def _per_method(ax: Axes, labels: Sequence[str], ours: Sequence[Optional[Cell]],
                paper: Sequence[Optional[Tuple[float, Optional[float]]]], ylabel: str,
                paper_bars: bool = False) -> None:
    """One bar per method (N = 20): Duet's cells, or the paper's when paper_bars."""
    xs = np.arange(len(labels))
    for j, label in enumerate(labels):
        if paper_bars:
            p = paper[j]
            if p is not None:
                ax.bar(j, p[0], 0.6, color=_color(j), alpha=0.55, hatch="///", edgecolor=_color(j),
                       yerr=p[1], capsize=3, error_kw={"elinewidth": 0.8, "ecolor": "#333333"})
            else:  # a method the paper does not have (one's own): keep its slot, say why it is empty
                ax.bar(j, 0.0, 0.6, color="none")
                ax.text(j, 0.0, "not in\nthe paper", ha="center", va="bottom", fontsize=7.5, color="#555555")
            continue
        c = ours[j]
        if c is not None and c.mean is not None:
            ax.bar(j, c.mean, 0.6, color=_color(j), yerr=c.sd, capsize=3,
                   error_kw={"elinewidth": 0.8, "ecolor": "#333333"})
        p = paper[j]
        if p is not None:
            ax.plot(j + 0.22, p[0], "D", ms=5, mfc="white", mec="black", mew=0.9)
    ax.set_xticks(xs)
    ax.set_xticklabels(labels)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))  # microsecond task-level times
    ax.grid(axis="y", linewidth=0.4, alpha=0.5)
    ax.set_axisbelow(True)


def fig8(data: Dataset, paper: PaperTable) -> Tuple[bytes, bytes]:
    """N = 20: (a) Duet's kinematic makespan, (b) the paper's Unity execution time, (c) #switching,
    (d) switching rate."""
    n = TABLE2_OBJECTS
    with matplotlib.rc_context():
        matplotlib.rcdefaults()
        matplotlib.rcParams.update(RC)
        methods = data.methods_present()
        labels = [m.label for m in methods]
        fig = Figure(figsize=(11.0, 8.2))
        axes = fig.subplots(2, 2)
        (a, b), (c, d) = axes
        runs20 = [r for r in data.runs if r.objects == n]

        def ours(key: str) -> List[Optional[Cell]]:
            return [cell(data.group(n, m.name), MEASURES[key]) for m in methods]

        def theirs(key: str) -> List[Optional[Tuple[float, Optional[float]]]]:
            return [paper.cell(n, key, m.label) for m in methods]

        if not runs20:
            _empty(a, f"no runs with N = {n} in the results")
        elif not any(r.makespan_s is not None for r in runs20):
            _empty(a, "no makespan in these results:\ntask-level (--motion none) or no timing;\n"
                      "the makespan needs motion results")
        else:
            _per_method(a, labels, ours("makespan"), [None] * len(methods), "makespan (s)")
        a.set_title("(a) Makespan, Duet: kinematic estimate (s)")
        _per_method(b, labels, [], theirs("makespan"), "total execution time (s)", paper_bars=True)
        b.set_title("(b) Total execution time, paper: Unity dynamic simulation (s)")
        if runs20:
            _per_method(c, labels, ours("switches"), theirs("switches"), "#switching")
            _per_method(d, labels, ours("switching_rate"), theirs("switching_rate"), "switching rate (%)")
        else:
            _empty(c, f"no runs with N = {n}")
            _empty(d, f"no runs with N = {n}")
        c.set_title("(c) #switching")
        d.set_title("(d) Switching rate (%)")
        _figure_legend(fig, labels)
        fig.suptitle(f"Fig. 8: execution at N = {n}, successful runs, mean with sd error bars. Duet's kinematic "
                     "makespan and the paper's\nsimulated execution time have separate axes; "
                     "diamonds: the paper's means", fontsize=10)
        fig.tight_layout(rect=(0, 0.05, 1, 0.94))
        return _save(fig)


# --- the regime report's figures (regimes.py): one per axis and velocity scaling ----------------


def _n_style(i: int, k: int) -> Tuple[str, str]:
    """N's lines: shades of grey, each with its own marker, apart from the methods' colours."""
    g = round((0.1 + 0.5 * i / max(k - 1, 1)) * 255)
    return f"#{g:02x}{g:02x}{g:02x}", "osD^vPX"[i % 7]


def _method_style(k: int) -> Dict[str, object]:
    """A method's line: its colour, and a marker and dash of its own, larger for the earlier methods, so
    that methods with the same values (all succeed, none switches) stay visible on top of each other."""
    return {"color": _color(k), "marker": "os^Dvp"[k % 6], "ms": max(7.0 - 1.2 * k, 2.5),
            "ls": ["-", "--", "-.", ":"][k % 4], "lw": 1.3, "mfc": "none" if k % 2 else _color(k)}


def _nan(values: Sequence[Optional[float]]) -> List[float]:
    return [float("nan") if v is None else v for v in values]


def _axis_positions(axis) -> Tuple[List[int], List[float]]:
    """The axis' values in plotting order and their x: a numeric axis by x, a categorical one by label."""
    if axis.numeric:
        order = sorted(range(len(axis.values)), key=lambda i: axis.values[i].x)
        return order, [float(axis.values[i].x) for i in order]
    return list(range(len(axis.values))), [float(i) for i in range(len(axis.values))]


def _axis_ticks(ax: Axes, axis, order: Sequence[int], xs: Sequence[float], ylabel: str, spacing: float) -> None:
    labels = [axis.values[i].label for i in order]
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, rotation=30 if max(len(t) for t in labels) > 6 else 0,
                       ha="right" if max(len(t) for t in labels) > 6 else "center")
    ax.set_xlabel(axis.name)
    ax.set_ylabel(ylabel)
    pad = 0.25 * spacing  # room for the CIs drawn beside a value
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.grid(linewidth=0.4, alpha=0.5)
    ax.set_axisbelow(True)


def axis_figure(study, axis, scaling: float, results, labels: Dict[str, str],
                paper: Optional[PaperTable]) -> Tuple[bytes, bytes]:
    """The regime report's figure of one axis at one velocity scaling (regimes.py): (a) SEARCH's objects
    relocated per N, the paper's means dotted; (b) each method's switching rate, one panel per N; (c) the
    infeasible fraction of draws per N; (d) each method's success rate, one panel per N; (e) with motion,
    SEARCH's makespan reduction against DISTANCE and RANDOM with 95 % CIs, one panel per N."""
    sizes, methods = study.objects, study.methods
    order, xs = _axis_positions(axis)
    spacing = min((b - a for a, b in zip(xs, xs[1:]) if b > a), default=max(abs(xs[0]), 1.0))

    def series(n: int, get) -> List[Optional[float]]:
        return [get(results[(axis.values[i].cell, n, scaling)]) for i in order]

    def mean_of(method: str, key: str):
        return lambda r: r.methods[method][key].mean if method in r.methods else None

    with matplotlib.rc_context():
        matplotlib.rcdefaults()
        matplotlib.rcParams.update(RC)
        ncols = max(len(sizes), 2)
        nrows = 4 if study.has_motion else 3
        fig = Figure(figsize=(4.3 * ncols, 3.2 * nrows))
        grid = fig.subplots(nrows, ncols, squeeze=False)
        a, c = grid[0][0], grid[0][1]
        n_handles: List[object] = []
        for j, n in enumerate(sizes):
            color, marker = _n_style(j, len(sizes))
            a.plot(xs, _nan(series(n, mean_of(REFERENCE, "relocated"))), color=color, marker=marker, ms=4)
            ref = paper.cell(n, "relocated", "SEARCH") if paper is not None else None
            if ref is not None:
                a.axhline(ref[0], color=color, ls=":", lw=1.1)
            c.plot(xs, _nan(series(n, lambda r: None if r.infeasible is None else 100 * r.infeasible)),
                   color=color, marker=marker, ms=4)
            n_handles.append(Line2D([], [], color=color, marker=marker, ms=4, label=f"N = {n}"))
        _axis_ticks(a, axis, order, xs, "objects relocated (mean)", spacing)
        a.set_title("(a) SEARCH: objects relocated, successful runs")
        a.set_ylim(bottom=0)
        a.legend(handles=n_handles + ([Line2D([], [], color="black", ls=":", label="paper, Table I")]
                                      if paper is not None else []), frameon=False, fontsize=7.5)
        if all(r.draws is None for r in results.values() if r.scaling == scaling):
            _empty(c, "the instances files do not record\ntheir draws (generator.draws)")
        else:
            _axis_ticks(c, axis, order, xs, "infeasible draws (%)", spacing)
            c.set_ylim(bottom=0)
            c.legend(handles=n_handles, frameon=False, fontsize=7.5)
        c.set_title("(c) Infeasible fraction of the sampler's draws")
        for ax in grid[0][2:]:
            ax.set_axis_off()
        rows = [("(b) Switching rate (%), successful runs", "switching_rate", "switching rate (%)"),
                ("(d) Success rate (%)", "success_rate", "success rate (%)")]
        for row, (title, key, ylabel) in enumerate(rows, start=1):
            for j, n in enumerate(sizes):
                ax = grid[row][j]
                for k, m in enumerate(methods):
                    ax.plot(xs, _nan(series(n, mean_of(m, key))), **_method_style(k))
                _axis_ticks(ax, axis, order, xs, ylabel, spacing)
                ax.set_ylim(-3, 103)
                ax.set_title(f"{title}, N = {n}")
            for ax in grid[row][len(sizes):]:
                ax.set_axis_off()
        handles: List[object] = [Line2D([], [], label=labels[m], **_method_style(k)) for k, m in enumerate(methods)]
        if study.has_motion:
            against = [m for m in ("distance", "random") if m in methods]
            for j, n in enumerate(sizes):
                ax = grid[3][j]
                ax.axhline(0.0, color="#333333", lw=0.7)
                for h, m in enumerate(against):
                    k = methods.index(m)
                    offset = (h - (len(against) - 1) / 2) * 0.12 * spacing
                    pts = [(x + offset, r) for x, r in zip(xs, series(n, lambda r, m=m: r.reduction.get(m)))
                           if r is not None and r.estimate is not None and r.ci95 is not None]
                    if pts:
                        y = np.array([100 * r.estimate for _, r in pts])
                        lo = np.array([100 * r.ci95[0] for _, r in pts])
                        hi = np.array([100 * r.ci95[1] for _, r in pts])
                        ax.errorbar([x for x, _ in pts], y, yerr=[y - lo, hi - y], fmt="o", ms=4, color=_color(k),
                                    ecolor=_color(k), elinewidth=1.0, capsize=3)
                    ax.axhline(100 * PAPER_TEXT_REDUCTIONS[m], color=_color(k), ls=":", lw=1.1)
                _axis_ticks(ax, axis, order, xs, "makespan reduction (%)", spacing)
                ax.set_title(f"(e) SEARCH's makespan reduction, 95 % CI, N = {n}")
            for ax in grid[3][len(sizes):]:
                ax.set_axis_off()
            handles.append(Line2D([], [], color="#555555", ls=":", label="paper: 27.3 % vs DISTANCE, 22.9 % vs RANDOM"))
        fig.legend(handles=handles, loc="lower center", ncol=len(handles), frameon=False)
        scal = f", velocity scaling {scaling:g}" if study.has_motion or len(study.scalings) > 1 else ""
        fig.suptitle(f"Regimes along {axis.name} ({axis.key}){scal}: means per cell; motion {study.motion}",
                     fontsize=10)
        fig.tight_layout(rect=(0, 0.035, 1, 0.97))
        return _save(fig)

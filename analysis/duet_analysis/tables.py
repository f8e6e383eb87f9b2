"""Table I and Table II of the paper (Section V), Duet's numbers beside the published ones.

A cell is the mean (sample standard deviation, ddof = 1) over instances, as in the paper
(docs/design.md §9). Which runs enter a cell is the project's contract: #switching, switching rate,
#objects relocated and makespan over the successful runs (the switching rate also skips
runs with fewer than two tasks, where it is undefined); success rate, #replanning, TAMP time
and TAMP time per task over all runs.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .results import Dataset, PaperTable, Run

DASH = "–"  # U+2013, an empty cell in Markdown; "--" in LaTeX
PAPER_RUNS = 30  # "30 repetitions" (captions of Table I and Table II)
TABLE2_OBJECTS = 20  # Table II is N = 20 only (Section V-B)


@dataclass(frozen=True)
class Measure:
    key: str  # as in paper_results/paper_table*.json
    name: str
    unit: str
    successful_only: bool
    scale: float  # 100 for fractions shown in %
    value: Callable[[Run], Optional[float]]

    @property
    def title(self) -> str:
        return f"{self.name} ({self.unit})" if self.unit != "count" else self.name


MEASURES: Dict[str, Measure] = {m.key: m for m in [
    Measure("switches", "#switching", "count", True, 1.0, lambda r: r.switches),
    Measure("switching_rate", "Switching rate", "%", True, 100.0, lambda r: r.switching_rate),
    Measure("relocated", "#objects relocated", "count", True, 1.0, lambda r: r.relocated),
    Measure("success_rate", "Success rate", "%", False, 100.0, lambda r: 1.0 if r.success else 0.0),
    Measure("replans", "#replanning", "count", False, 1.0, lambda r: r.replans),
    Measure("tamp_time", "TAMP time", "s", False, 1.0, lambda r: r.tamp_time_s),
    Measure("tamp_time_per_task", "TAMP time per task", "s", False, 1.0, lambda r: r.tamp_time_per_task_s),
    Measure("makespan", "Total execution time / makespan", "s", True, 1.0, lambda r: r.makespan_s),
]}

TABLE1_MEASURES = ["switches", "switching_rate", "relocated", "success_rate", "replans", "tamp_time",
                   "tamp_time_per_task"]
TABLE2_MEASURES = ["switches", "switching_rate", "relocated", "success_rate", "replans", "tamp_time",
                   "makespan"]


@dataclass(frozen=True)
class Cell:
    mean: Optional[float]
    sd: Optional[float]  # None when fewer than two values
    n: int


def measure_values(runs: Sequence[Run], measure: Measure) -> np.ndarray:
    """The values that enter one cell, already scaled (e.g. to %)."""
    values = [measure.value(r) for r in runs if r.success or not measure.successful_only]
    return np.asarray([v for v in values if v is not None], dtype=float) * measure.scale


def cell(runs: Sequence[Run], measure: Measure) -> Cell:
    v = measure_values(runs, measure)
    if v.size == 0:
        return Cell(None, None, 0)
    sd = float(np.std(v, ddof=1)) if v.size >= 2 else None
    return Cell(float(np.mean(v)), sd, int(v.size))


def compute_cells(data: Dataset, measures: Sequence[str]) -> Dict[Tuple[int, str, str], Cell]:
    """cells[(N, method name, measure key)] for every N and method present."""
    out = {}
    for n in data.sizes():
        for m in data.methods_present():
            runs = data.group(n, m.name)
            for key in measures:
                out[(n, m.name, key)] = cell(runs, MEASURES[key])
    return out


# --- number formatting ------------------------------------------------------------------------


def fmt_sig(x: Optional[float], digits: int = 3) -> str:
    """Three significant digits as in the paper ("0.0667", "82.2", "100"), scientific below 1e-3."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return DASH
    if x == 0:
        return "0"
    r = float(f"{x:.{digits}g}")
    e = math.floor(math.log10(abs(r)))
    if e >= digits - 1:
        return f"{x:.0f}"  # no significant digits dropped before the point
    if e >= -3:
        return f"{r:.{digits - 1 - e}f}"
    mantissa, exponent = f"{r:.{digits - 1}e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def fmt_cell(c: Optional[Cell]) -> str:
    if c is None or c.mean is None:
        return DASH
    if c.sd is None:
        return fmt_sig(c.mean)
    return f"{fmt_sig(c.mean)} ({fmt_sig(c.sd)})"


def fmt_paper(value: Optional[Tuple[float, Optional[float]]]) -> str:
    """The paper's numbers as transcribed (paper_results/), without inventing digits."""
    if value is None:
        return DASH
    mean, sd = value
    return f"{mean:g}" if sd is None else f"{mean:g} ({sd:g})"


_LATEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#",
                  "_": r"\_", "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}",
                  "^": r"\textasciicircum{}", DASH: "--", "×": r"$\times$", "−": "$-$", "≥": r"$\geq$",
                  "≤": r"$\leq$", "±": r"$\pm$", "§": r"\S{}"}
_QUOTED = re.compile(r'"([^"]*)"')
_SCI = re.compile(r"(-?\d+(?:\.\d+)?)e(-?\d+)")


def latex_escape(text: str) -> str:
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in text)


def latex_value(text: str) -> str:
    """A formatted cell in LaTeX: escaped, with 5.68e-5 as $5.68\\times10^{-5}$."""
    parts = _SCI.split(text)
    out = []
    for i in range(0, len(parts), 3):
        out.append(latex_escape(parts[i]))
        if i + 2 < len(parts):
            out.append(f"${parts[i + 1]}\\times10^{{{parts[i + 2]}}}$")
    return "".join(out)


# --- rendering --------------------------------------------------------------------------------


@dataclass
class TableSpec:
    title: str
    intro: str
    sizes: List[int]
    methods: List[Tuple[str, str]]  # (name, label)
    measures: List[str]
    rows: List[Tuple[str, List[str], List[str]]]  # (measure title, Duet cells, paper cells) over N × method
    notes: List[str]
    size_headings: bool = True  # "N = 12" above each block (Table I); Table II has one N


def _spec(data: Dataset, paper: PaperTable, sizes: List[int], measures: List[str], title: str,
          intro: str, notes: List[str]) -> TableSpec:
    methods = [(m.name, m.label) for m in data.methods_present()]
    cells = compute_cells(data, measures)
    rows = []
    runs_ours, runs_paper = [], []
    for n in sizes:
        for name, label in methods:
            count = len(data.group(n, name))
            runs_ours.append(str(count) if count else DASH)
            runs_paper.append(str(PAPER_RUNS) if n in paper.cells and label in paper.methods else DASH)
    rows.append(("#runs", runs_ours, runs_paper))
    for key in measures:
        m = MEASURES[key]
        ours = [fmt_cell(cells.get((n, name, key))) for n in sizes for name, _ in methods]
        theirs = [fmt_paper(paper.cell(n, key, label)) for n in sizes for _, label in methods]
        rows.append((m.title, ours, theirs))
    return TableSpec(title, intro, sizes, methods, measures, rows, notes)


def _common_notes(data: Dataset) -> List[str]:
    notes = ["Mean (sample standard deviation, ddof = 1) over instances. #switching, switching rate, "
             "#objects relocated and makespan are averaged over the successful runs (the switching rate "
             "also skips runs with fewer than two tasks); success rate, #replanning and the TAMP times "
             "over all runs. A single value has no standard deviation; \u2013 marks an empty cell.",
             "TAMP time is wall time of all planning in a run (task, motion, timing, replanning); Duet's "
             "planners and machine differ from the paper's MoveIt pipeline on a Ryzen 7 2700, so the "
             "times are comparable only in their ordering, not in absolute value."]
    if any(f.motion == "none" for f in data.files):
        notes.append("Task-level results (`--motion none`): no motion planning, so no motion failures, no "
                     "replanning and no makespan, and TAMP times of microseconds.")
    return notes


def table1(data: Dataset, paper: PaperTable) -> TableSpec:
    sizes = data.sizes()
    intro = ("Duet's runs beside the paper's Table I (Ahn, Kim, Nam, ICRA 2022, Section V-A: "
             f"{PAPER_RUNS} instances per N). Time in seconds.")
    return _spec(data, paper, sizes, TABLE1_MEASURES, "Table I: task and motion planning", intro,
                 _common_notes(data))


def table2(data: Dataset, paper: PaperTable) -> TableSpec:
    intro = (f"N = {TABLE2_OBJECTS} only, Duet's runs beside the paper's Table II (Section V-B: "
             f"{PAPER_RUNS} instances). Time in seconds.")
    notes = _common_notes(data)
    notes.append("Makespan: Duet's is a kinematic estimate (time-parametrized trajectories within the "
                 "Franka joint limits plus gripper actuation, DESIGN §8); the paper's \"total execution "
                 "time\" was measured in a Unity-ROS dynamic simulation. Compare orderings and relative "
                 "differences, not absolute values.")
    if TABLE2_OBJECTS not in data.sizes():
        notes.append(f"The results hold no runs with N = {TABLE2_OBJECTS}, so Duet's cells are empty.")
    elif not any(r.makespan_s is not None for r in data.runs if r.objects == TABLE2_OBJECTS):
        notes.append(f"No makespan at N = {TABLE2_OBJECTS} in these results (task-level, or no successful run "
                     "with timing): the makespan row needs motion results.")
    spec = _spec(data, paper, [TABLE2_OBJECTS], TABLE2_MEASURES, "Table II: execution (N = 20)", intro, notes)
    spec.size_headings = False
    return spec


def render_markdown(spec: TableSpec, heading: str = "#") -> str:
    """One block per N (methods as columns, a Duet and a paper row per measure): fits GitHub's width."""
    lines = [f"{heading} {spec.title}", "", spec.intro, ""]
    k = len(spec.methods)
    for i, n in enumerate(spec.sizes):
        if spec.size_headings:
            lines += [f"{heading}# N = {n}", ""]
        lines.append("| Measure | | " + " | ".join(label for _, label in spec.methods) + " |")
        lines.append("|---|---|" + "---:|" * k)
        for title, ours, theirs in spec.rows:
            lines.append(f"| {title} | Duet | " + " | ".join(ours[i * k:(i + 1) * k]) + " |")
            lines.append("| | paper | " + " | ".join(theirs[i * k:(i + 1) * k]) + " |")
        lines.append("")
    lines += [f"{j}. {note}" for j, note in enumerate(spec.notes, start=1)]
    return "\n".join(lines) + "\n"


def render_latex(spec: TableSpec) -> str:
    """A booktabs tabular grouped by N, in the paper's layout; \\input it inside a table float."""
    k = len(spec.methods)
    ncols = 2 + k * len(spec.sizes)
    lines = [f"% {latex_escape(spec.title)}: generated by duet-analysis from results files.",
             "% Needs \\usepackage{booktabs}.",
             "\\begin{tabular}{ll" + ("r" * k + " ") * (len(spec.sizes) - 1) + "r" * k + "}",
             "\\toprule"]
    groups = " & ".join(f"\\multicolumn{{{k}}}{{c}}{{$N = {n}$}}" for n in spec.sizes)
    lines.append(f" & & {groups} \\\\")
    lines.append("".join(f"\\cmidrule(lr){{{3 + i * k}-{2 + (i + 1) * k}}}" for i in range(len(spec.sizes))))
    labels = " & ".join(latex_escape(label) for _ in spec.sizes for _, label in spec.methods)
    lines.append(f"Measure & & {labels} \\\\")
    lines.append("\\midrule")
    for j, (title, ours, theirs) in enumerate(spec.rows):
        if j:
            lines.append("\\addlinespace")
        lines.append(f"{latex_escape(title)} & Duet & " + " & ".join(latex_value(c) for c in ours) + " \\\\")
        lines.append(" & paper & " + " & ".join(latex_value(c) for c in theirs) + " \\\\")
    lines.append("\\bottomrule")
    for j, note in enumerate(spec.notes, start=1):
        text = latex_escape(_QUOTED.sub(r"``\1''", note.replace("`", "")))
        lines.append(f"\\multicolumn{{{ncols}}}{{p{{0.95\\linewidth}}}}{{\\footnotesize {j}. {text}}} \\\\")
    lines.append("\\end{tabular}")
    return "\n".join(lines) + "\n"

"""The regime report of `duet study` (docs/design.md §14, point 2): which of the paper's claims hold where.

A study folder holds `study.json` (format `duet.study/1`: the axes, their values and the cells they
name, N × velocity scaling crossed with every cell) and, per cell, N and scaling, one instances file
and one results file. This module loads and validates all of it, computes per (cell, N, scaling) the
relocation counts, each method's switching and success rates, the infeasible fraction of the
sampler's draws and, with motion, SEARCH's makespan reduction against DISTANCE and RANDOM, decides
the paper's claims in every cell, and renders the per-axis figures, `regimes.md`, `claims.md` and
`regimes.json`. Nothing is written before everything is computed (bad input: one line, exit 2).
Definitions are in analysis/README.md ("Regime report").
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import asdict, dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .report import _Parser, _pct, _rounded, _thousands, build_and_write
from .results import (INSTANCES_FORMAT, Dataset, InputError, PaperTable, _Cursor, json_object, load_paper_tables,
                      load_results, read_json)
from .stats import (BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, CLAIM_OTHERS, PAPER_TEXT_REDUCTIONS, REFERENCE,
                    bootstrap_mean_ci, bootstrap_reduction_ci, paired_values, relative_reduction)
from .tables import DASH, MEASURES, Cell, cell, fmt_sig

STUDY_FORMAT = "duet.study/1"
REGIMES_FORMAT = "duet.regimes/1"
STUDY_FILE = "study.json"
REPORT_MD = "regimes.md"  # replaced last: it marks a complete report
CLAIMS_MD = "claims.md"
REGIMES_JSON = "regimes.json"
DRAW_KEYS = ("total", "accepted", "infeasible", "trivial", "no_target")
MIN_PAIRS = 2  # fewer paired instances than this: a comparison is not judged
CELL_MEASURES = ("relocated", "switching_rate", "success_rate", "makespan")

# Verdicts of one claim in one cell (regimes.json), in words and as the tables' marks.
HOLDS, FAILS, UNDECIDED, TOO_FEW = "holds", "does_not_hold", "undecided", "too_few_pairs"
VERDICTS = (HOLDS, FAILS, UNDECIDED, TOO_FEW)
WORDS = {HOLDS: "holds", FAILS: "does not hold", UNDECIDED: "undecided", TOO_FEW: "too few pairs"}
MARKS = {HOLDS: "✓", FAILS: "✗", UNDECIDED: "?", TOO_FEW: "·"}
# What one comparison says about a claim.
SUPPORTS, CONTRADICTS, NEITHER = "supports", "contradicts", "neither"


# --- the study ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class AxisValue:
    label: str
    x: Optional[float]  # None: a categorical value, plotted by its label
    cell: str


@dataclass(frozen=True)
class Axis:
    name: str
    key: str
    slug: str  # the figures' file name
    values: Tuple[AxisValue, ...]

    @property
    def numeric(self) -> bool:
        return all(v.x is not None for v in self.values)


@dataclass(frozen=True)
class StudyFile:
    cell: str
    objects: int
    scaling: float
    instances: str  # paths as study.json gives them (relative to the study folder) ...
    results: str
    instances_path: str  # ... and joined to it
    results_path: str


@dataclass
class Study:
    folder: str
    plan: Any
    objects: List[int]
    scalings: List[float]
    methods: List[str]
    motion: str
    axes: List[Axis]
    cells: List[str]  # in study.json's order
    files: Dict[Tuple[str, int, float], StudyFile]

    @property
    def has_motion(self) -> bool:
        return self.motion != "none"

    def keys(self) -> List[Tuple[str, int, float]]:
        """Every (cell, N, scaling), in study order: cells, then N, then scalings."""
        return [(c, n, v) for c in self.cells for n in self.objects for v in self.scalings]


def slug(name: str) -> str:
    """A file name from an axis name: "node separation" -> "node-separation"."""
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-") or "axis"


def scaling_text(v: float) -> str:
    return f"{v:g}"


def _unique(c: _Cursor, seen: Dict[Any, str], value: Any, what: str) -> None:
    if value in seen:
        c.fail(f"{what} {json.dumps(value)} is also at {seen[value]}")
    seen[value] = c.pointer


def _relative_path(c: _Cursor, folder: str) -> Tuple[str, str]:
    rel = c.string()
    norm = os.path.normpath(rel) if rel else ""
    if not rel or os.path.isabs(rel) or norm == ".." or norm.startswith(".." + os.sep):
        c.fail(f"expected a path inside the study folder, relative to it, found {json.dumps(rel)}")
    return rel, os.path.join(folder, rel)


def _nonempty_items(c: _Cursor) -> List[_Cursor]:
    items = c.items()
    if not items:
        c.fail("expected at least one entry")
    return items


def load_study(folder: str) -> Study:
    """study.json, validated; the files it names are loaded by load_cells."""
    path = os.path.join(folder, STUDY_FILE)
    top = json_object(read_json(path), path)
    fmt = top.at("format")
    if fmt.value != STUDY_FORMAT:
        fmt.fail(f'expected "{STUDY_FORMAT}", found {json.dumps(fmt.value)}')
    plan = top.at("plan").value
    seen: Dict[Any, str] = {}
    objects = []
    for c in _nonempty_items(top.at("objects")):
        objects.append(c.integer(1))
        _unique(c, seen, objects[-1], "N")
    seen = {}
    scalings = []
    for c in _nonempty_items(top.at("velocity_scalings")):
        v = c.number(0.0)
        if v <= 0:
            c.fail(f"expected a positive number, found {json.dumps(c.value)}")
        scalings.append(v)
        _unique(c, seen, v, "velocity scaling")
    seen = {}
    methods = []
    for c in _nonempty_items(top.at("methods")):
        methods.append(c.string())
        _unique(c, seen, methods[-1], "method")
    motion = top.at("motion").string()
    if not motion:
        top.at("motion").fail('expected "none" or a motion planner\'s name')
    cells: List[str] = []
    files: Dict[Tuple[str, int, float], StudyFile] = {}
    seen = {}
    for c in _nonempty_items(top.at("cells")):
        cid = c.at("id").string()
        if not cid:
            c.at("id").fail("expected a non-empty string")
        _unique(c.at("id"), seen, cid, "cell id")
        cells.append(cid)
        placed: Dict[Any, str] = {}
        for f in c.at("files").items():
            n_c, v_c = f.at("objects"), f.at("velocity_scaling")
            n, v = n_c.integer(1), v_c.number(0.0)
            if n not in objects:
                n_c.fail(f"N = {n} is not among /objects")
            if v not in scalings:
                v_c.fail(f"velocity scaling {v:g} is not among /velocity_scalings")
            _unique(f, placed, (n, v), "(N, velocity scaling)")
            inst, inst_path = _relative_path(f.at("instances"), folder)
            res, res_path = _relative_path(f.at("results"), folder)
            files[(cid, n, v)] = StudyFile(cid, n, v, inst, res, inst_path, res_path)
        for n in objects:
            for v in scalings:
                if (cid, n, v) not in files:
                    c.at("files").fail(f"no file for N = {n} at velocity scaling {v:g} (N and the "
                                       "scalings are crossed with every cell)")
    axes: List[Axis] = []
    seen = {}
    for a in _nonempty_items(top.at("axes")):
        name = a.at("name").string()
        if not name:
            a.at("name").fail("expected a non-empty string")
        _unique(a.at("name"), seen, slug(name), "the figure name of axis")
        values = []
        for vc in _nonempty_items(a.at("values")):
            label = vc.at("label").string()
            x_c = vc.at("x")
            x = None if x_c.value is None else x_c.number(-np.inf)
            cid = vc.at("cell").string()
            if cid not in cells:
                vc.at("cell").fail(f'names the cell "{cid}", which /cells lacks')
            values.append(AxisValue(label, x, cid))
        axes.append(Axis(name, a.at("key").string(), slug(name), tuple(values)))
    return Study(folder, plan, objects, scalings, methods, motion, axes, cells, files)


# --- the files of one (cell, N, scaling) -------------------------------------------------------


@dataclass(frozen=True)
class Draws:
    total: int
    accepted: int
    infeasible: int
    trivial: int
    no_target: int
    unplaced: Optional[int] = None  # not in older files

    def fraction(self, count: int) -> Optional[float]:
        return count / self.total if self.total else None


@dataclass
class CellData:
    file: StudyFile
    instance_ids: List[str]
    draws: Optional[Draws]  # None: the instances file does not say (older files)
    data: Dataset  # the results file's runs


def load_instance_ids(path: str, objects: int) -> Tuple[List[str], Optional[Draws]]:
    """The instance ids and the generator's draws of a duet.instances/1 file (the rest is not read)."""
    top = json_object(read_json(path), path)
    fmt = top.at("format")
    if fmt.value != INSTANCES_FORMAT:
        fmt.fail(f'expected "{INSTANCES_FORMAT}", found {json.dumps(fmt.value)}')
    gen = top.at("generator")
    n_c = gen.at("objects")
    if n_c.integer(1) != objects:
        n_c.fail(f"{n_c.value} differs from study.json's N ({objects}) for this file")
    draws = None
    if gen.has("draws") and gen.value["draws"] is not None:
        d = gen.at("draws")
        counts = {k: d.at(k).integer(0) for k in DRAW_KEYS}
        if d.has("unplaced"):  # newer files: objects that did not fit without overlap
            counts["unplaced"] = d.at("unplaced").integer(0)
        for k, n in counts.items():
            if n > counts["total"]:
                d.at(k).fail(f"{n} is more than the total ({counts['total']})")
        draws = Draws(**counts)
    ids: List[str] = []
    seen: Dict[Any, str] = {}
    for inst in _nonempty_items(top.at("instances")):
        ids.append(inst.at("id").string())
        _unique(inst.at("id"), seen, ids[-1], "instance id")
    return ids, draws


def load_cell(study: Study, f: StudyFile) -> CellData:
    ids, draws = load_instance_ids(f.instances_path, f.objects)
    data = load_results([f.results_path])
    rf = data.files[0]
    names = [m.name for m in rf.methods]
    for m in study.methods:
        if m not in names:
            raise InputError(f.results_path, f'lacks the study\'s method "{m}" (it has {", ".join(names)})', 1,
                             "/header/methods")
    if (rf.motion == "none") != (not study.has_motion):
        raise InputError(f.results_path, f'is "{rf.motion}", but study.json\'s motion is "{study.motion}"', 1,
                         "/header/parameters/motion")
    known = set(ids)
    have = set()
    for r in data.runs:
        if r.objects != f.objects:
            raise InputError(r.file, f"{r.objects} differs from study.json's N ({f.objects}) for this file",
                             r.line, "/objects")
        if r.instance not in known:
            raise InputError(r.file, f'instance "{r.instance}" is not in {f.instances_path}', r.line, "/instance")
        have.add((r.instance, r.method))
    for m in study.methods:
        for i in ids:
            if (i, m) not in have:
                raise InputError(f.results_path, f'no run of method "{m}" on instance "{i}" (every method of the '
                                                 f"study runs every instance of {f.instances})")
    return CellData(f, ids, draws, data)


def load_cells(study: Study) -> Dict[Tuple[str, int, float], CellData]:
    return {key: load_cell(study, study.files[key]) for key in study.keys()}


# --- numbers per (cell, N, scaling) ------------------------------------------------------------


@dataclass
class Paired:
    """SEARCH against one other method over the instances where both runs count (both succeeded)."""

    method: str
    n_pairs: int
    mean_search: Optional[float]
    mean_other: Optional[float]
    estimate: Optional[float]  # mean of SEARCH - other; for the makespan the reduction (other - SEARCH)/other
    ci95: Optional[Tuple[float, float]]

    @property
    def judged(self) -> bool:
        return self.n_pairs >= MIN_PAIRS and self.ci95 is not None

    def as_dict(self, estimate: str) -> Dict[str, Any]:
        return {"method": self.method, "n_pairs": self.n_pairs, "mean_search": self.mean_search,
                "mean_other": self.mean_other, estimate: self.estimate,
                "ci95": list(self.ci95) if self.ci95 is not None else None}


def paired_difference(data: Dataset, objects: int, other: str, measure: str) -> Paired:
    pairs = paired_values(data, objects, other, MEASURES[measure])
    d = pairs.reference - pairs.other
    n = len(pairs.instances)
    return Paired(other, n, float(np.mean(pairs.reference)) if n else None,
                  float(np.mean(pairs.other)) if n else None, float(np.mean(d)) if n else None,
                  bootstrap_mean_ci(d))


def paired_reduction(data: Dataset, objects: int, other: str) -> Paired:
    pairs = paired_values(data, objects, other, MEASURES["makespan"])
    n = len(pairs.instances)
    return Paired(other, n, float(np.mean(pairs.reference)) if n else None,
                  float(np.mean(pairs.other)) if n else None,
                  relative_reduction(pairs.reference, pairs.other) if n else None,
                  bootstrap_reduction_ci(pairs.reference, pairs.other))


@dataclass
class CellResult:
    cell: str
    objects: int
    scaling: float
    source: StudyFile
    instances: int
    runs: int
    all_succeeded: int  # instances where every method of the study succeeded
    draws: Optional[Draws]
    methods: Dict[str, Dict[str, Cell]]  # method -> measure -> mean (sd) as in Table I
    switching: Dict[str, Paired]  # SEARCH - other, switching rate in %
    relocated: Dict[str, Paired]  # SEARCH - other, objects relocated
    reduction: Dict[str, Paired]  # makespan reduction of SEARCH against other (motion only)
    verdicts: Dict[str, str] = field(default_factory=dict)  # claim id -> verdict

    @property
    def key(self) -> Tuple[str, int, float]:
        return (self.cell, self.objects, self.scaling)

    @property
    def infeasible(self) -> Optional[float]:
        return self.draws.fraction(self.draws.infeasible) if self.draws else None

    @property
    def trivial(self) -> Optional[float]:
        return self.draws.fraction(self.draws.trivial) if self.draws else None


def compute_cell(study: Study, cd: CellData) -> CellResult:
    f, data, n = cd.file, cd.data, cd.file.objects
    methods = {m: {key: cell(data.group(n, m), MEASURES[key]) for key in CELL_MEASURES} for m in study.methods}
    succeeded = {(r.instance, r.method) for r in data.runs if r.success}
    all_ok = sum(1 for i in cd.instance_ids if all((i, m) in succeeded for m in study.methods))
    switching, relocated, reduction = {}, {}, {}
    if REFERENCE in study.methods:
        for other in study.methods:
            if other == REFERENCE:
                continue
            switching[other] = paired_difference(data, n, other, "switching_rate")
            relocated[other] = paired_difference(data, n, other, "relocated")
            if study.has_motion:
                reduction[other] = paired_reduction(data, n, other)
    return CellResult(f.cell, n, f.scaling, f, len(cd.instance_ids), len(data.runs), all_ok, cd.draws, methods,
                      switching, relocated, reduction)


# --- the claims (the paper, Section V) ---------------------------------------------------------


def _above_zero(p: Paired) -> str:
    lo, hi = p.ci95  # type: ignore[misc]
    return SUPPORTS if lo > 0 else CONTRADICTS if hi < 0 else NEITHER


def _not_below_zero(p: Paired) -> str:
    return CONTRADICTS if p.ci95[1] < 0 else SUPPORTS  # type: ignore[index]


def _not_above_zero(p: Paired) -> str:
    return CONTRADICTS if p.ci95[0] > 0 else SUPPORTS  # type: ignore[index]


def _reaches_paper(p: Paired) -> str:
    return SUPPORTS if p.ci95[1] >= PAPER_TEXT_REDUCTIONS[p.method] else CONTRADICTS  # type: ignore[index]


@dataclass(frozen=True)
class ClaimSpec:
    id: str
    text: str
    rule: str  # how a cell is decided, in words
    measure: str  # "switching", "relocated" or "reduction": CellResult's attribute
    others: Tuple[str, ...]  # compared with SEARCH; all needed, except for any_others
    test: Callable[[Paired], str]
    motion_only: bool = False
    any_others: bool = False  # C3: every other method of the paper's that the study has


CLAIMS = (
    ClaimSpec("C1", "SEARCH switches more than DISTANCE and RANDOM",
              "the paired mean difference of the switching rate, SEARCH − other, has its 95 % CI above 0 for both",
              "switching", ("distance", "random"), _above_zero),
    ClaimSpec("C2", "GREEDY does not switch more than SEARCH",
              "the CI of SEARCH − GREEDY (switching rate) is not entirely below 0",
              "switching", ("greedy",), _not_below_zero),
    ClaimSpec("C3", "SEARCH relocates no more objects than the other methods",
              "the CI of SEARCH − other (objects relocated) is not entirely above 0, for every other method "
              "(GREEDY, DISTANCE, RANDOM, those the study has)",
              "relocated", CLAIM_OTHERS, _not_above_zero, any_others=True),
    ClaimSpec("C4", "SEARCH's makespan is shorter than DISTANCE's and RANDOM's",
              "the makespan reduction (mean_other − mean_SEARCH)/mean_other has its CI above 0 for both",
              "reduction", ("distance", "random"), _above_zero, motion_only=True),
    ClaimSpec("C5", "the makespan reductions reach the paper's (27.3 % vs DISTANCE, 22.9 % vs RANDOM)",
              "the CI of the reduction contains or exceeds the paper's value (its upper end is at least the "
              "paper's), for both", "reduction", ("distance", "random"), _reaches_paper, motion_only=True),
)


def claim_others(spec: ClaimSpec, methods: Sequence[str]) -> List[str]:
    return [m for m in spec.others if m in methods]


def why_not_checked(spec: ClaimSpec, study: Study, labels: Dict[str, str]) -> Optional[str]:
    if spec.motion_only and not study.has_motion:
        return "the study is task-level (motion none): no makespan"
    missing = [labels.get(m, m.upper()) for m in (REFERENCE,) + spec.others if m not in study.methods]
    if REFERENCE not in study.methods or (missing and not spec.any_others) or not claim_others(spec, study.methods):
        return "the study has no " + " and no ".join(missing)
    return None


def decide(spec: ClaimSpec, comparisons: Sequence[Paired]) -> str:
    """One cell: a judged comparison that contradicts the claim decides it (does not hold); else any
    comparison with too few pairs leaves it open (too few pairs); else it holds if every comparison
    supports it, and is undecided otherwise (a CI contains 0)."""
    said = [spec.test(p) if p.judged else None for p in comparisons]
    if CONTRADICTS in said:
        return FAILS
    if None in said:
        return TOO_FEW
    return HOLDS if all(s == SUPPORTS for s in said) else UNDECIDED


@dataclass
class ClaimResult:
    spec: ClaimSpec
    not_checked: Optional[str]  # why, or None
    cells: Dict[str, List[Tuple[str, int, float]]]  # verdict -> (cell, N, scaling) keys, in study order
    line: str


def decide_claims(study: Study, results: Sequence[CellResult], labels: Dict[str, str],
                  names: Dict[str, str]) -> List[ClaimResult]:
    out = []
    for spec in CLAIMS:
        why = why_not_checked(spec, study, labels)
        by_verdict: Dict[str, List[Tuple[str, int, float]]] = {v: [] for v in VERDICTS}
        if why is None:
            others = claim_others(spec, study.methods)
            for r in results:
                verdict = decide(spec, [getattr(r, spec.measure)[m] for m in others])
                r.verdicts[spec.id] = verdict
                by_verdict[verdict].append(r.key)
        out.append(ClaimResult(spec, why, by_verdict, claim_line(spec, why, by_verdict, len(results), study, names)))
    return out


def _where(keys: Sequence[Tuple[str, int, float]], study: Study, names: Dict[str, str]) -> str:
    """"rule=disc 0.03 (N=12, 16), rule=disc 0.06 (N=20)": the cells, each with its N (and scalings)."""
    parts = []
    for c in study.cells:
        mine = [k for k in keys if k[0] == c]
        if not mine:
            continue
        if len(study.scalings) == 1:
            where = "N=" + ", ".join(str(n) for _, n, _ in mine)
        else:
            where = " and ".join(f"N={n} at v=" + ", ".join(scaling_text(v) for _, nn, v in mine if nn == n)
                                 for n in study.objects if any(nn == n for _, nn, _ in mine))
        parts.append(f"{names[c]} ({where})")
    return ", ".join(parts)


def claim_line(spec: ClaimSpec, why: Optional[str], by_verdict: Dict[str, List[Tuple[str, int, float]]],
               total: int, study: Study, names: Dict[str, str]) -> str:
    head = f"{spec.id} {spec.text}:"
    if why is not None:
        return f"{head} not checked: {why}"
    parts = [f"holds in {len(by_verdict[HOLDS])} of {total} cells"]
    for verdict, words in ((FAILS, "does not hold in"), (UNDECIDED, "undecided (a CI contains 0) in"),
                           (TOO_FEW, f"too few pairs (< {MIN_PAIRS}) in")):
        if by_verdict[verdict]:
            parts.append(f"{words}: {_where(by_verdict[verdict], study, names)}")
    return f"{head} " + "; ".join(parts)


# --- names and labels --------------------------------------------------------------------------


def cell_names(study: Study) -> Dict[str, str]:
    """How claim lines and tables name a cell: "axis=label" for each axis value that names it, joined by
    " / " when several do (the shared base scene); a cell that no axis names by its id."""
    named: Dict[str, List[str]] = {c: [] for c in study.cells}
    for a in study.axes:
        for v in a.values:
            named[v.cell].append(f"{a.name}={v.label}")
    return {c: " / ".join(n) if n else c for c, n in named.items()}


def method_labels(study: Study, cells: Dict[Tuple[str, int, float], CellData]) -> Dict[str, str]:
    labels: Dict[str, str] = {}
    for cd in cells.values():
        for m in cd.data.methods:
            labels.setdefault(m.name, m.label)
    return {m: labels.get(m, m.upper()) for m in study.methods}


# --- regimes.md and claims.md ------------------------------------------------------------------


def _percent(x: Optional[float]) -> str:
    return DASH if x is None else f"{x * 100:.1f}"


def _mean(c: Cell) -> str:
    return fmt_sig(c.mean)


def _reduction(p: Optional[Paired]) -> str:
    if p is None or p.estimate is None:
        return DASH
    ci = f" [{_pct(p.ci95[0])}, {_pct(p.ci95[1])}]" if p.ci95 else ""
    return f"{_pct(p.estimate)}{ci}"


def pairing_text(study: Study) -> str:
    text = ("Claims pair the runs of SEARCH and another method by instance id. The switching rate and the "
            "objects relocated are compared over the instances where both methods succeeded (for the "
            "switching rate also both rates defined: two tasks or more)")
    if study.has_motion:
        text += "; the makespan over the instances where both succeeded"
    return (text + f". 95 % CIs: percentile bootstrap of the pairs ({_thousands(BOOTSTRAP_RESAMPLES)} resamples, "
            f"numpy `default_rng({BOOTSTRAP_SEED})` for every interval), per cell, not adjusted for the number of "
            f"cells. A comparison with fewer than {MIN_PAIRS} pairs is not judged.")


def render_claims(study: Study, claims: Sequence[ClaimResult], heading: str = "#") -> str:
    lines = [f"{heading} Claims: where the paper's claims hold", "",
             "A cell is one scene of the study (a value of an axis) at one N"
             + (" and one velocity scaling" if len(study.scalings) > 1 else "")
             + "; a scene that several axes share counts once.", ""]
    lines += [f"- {c.line}" for c in claims]
    lines += ["", pairing_text(study), "", "How a cell is decided:", ""]
    lines += [f"- {c.spec.id}: {c.spec.rule}." for c in claims]
    lines += ["", "A comparison that contradicts the claim decides the cell (does not hold); otherwise a "
              "comparison with too few pairs leaves it open; otherwise the claim holds if every comparison "
              "supports it and is undecided if a CI contains 0. C2, C3 and C5 claim \"not worse\" (\"reaches\"): "
              "a CI that contains 0 (the paper's value) counts for them, so they are never undecided.", ""]
    return "\n".join(lines)


def _table_header(study: Study, labels: Dict[str, str], claims: Sequence[ClaimResult]) -> List[str]:
    cols = ["value", "N"] + (["v"] if len(study.scalings) > 1 else []) + ["pairs/instances", "SEARCH relocated"]
    cols += [f"switching % {labels[m]}" for m in study.methods] + ["infeasible %"]
    cols += [f"success % {labels[m]}" for m in study.methods]
    if study.has_motion:
        cols += [f"reduction vs {labels[m]} [95 % CI]" for m in ("distance", "random") if m in study.methods]
    cols.append("claims")
    align = ["---"] + ["---:"] * (len(cols) - 2) + ["---"]
    return ["| " + " | ".join(cols) + " |", "|" + "|".join(align) + "|"]


def _table_row(label: str, r: CellResult, study: Study, claims: Sequence[ClaimResult]) -> str:
    search = r.methods.get(REFERENCE)
    cols = [label, str(r.objects)] + ([scaling_text(r.scaling)] if len(study.scalings) > 1 else [])
    cols += [f"{r.all_succeeded}/{r.instances}", _mean(search["relocated"]) if search else DASH]
    cols += [_mean(r.methods[m]["switching_rate"]) for m in study.methods] + [_percent(r.infeasible)]
    cols += [_mean(r.methods[m]["success_rate"]) for m in study.methods]
    if study.has_motion:
        cols += [_reduction(r.reduction.get(m)) for m in ("distance", "random") if m in study.methods]
    marks = [f"{c.spec.id} {MARKS[r.verdicts[c.spec.id]]}" for c in claims if c.not_checked is None]
    cols.append(" ".join(marks) or DASH)
    return "| " + " | ".join(cols) + " |"


def render_axis(study: Study, axis: Axis, results: Dict[Tuple[str, int, float], CellResult],
                labels: Dict[str, str], claims: Sequence[ClaimResult], figures: Sequence[str]) -> str:
    lines = [f"## Axis: {axis.name} (`{axis.key}`)" if axis.key else f"## Axis: {axis.name}", ""]
    for name in figures:
        stem = name[:-len(".png")]
        lines += [f"![{axis.name}]({name}) ([SVG]({stem}.svg))", ""]
    lines += _table_header(study, labels, claims)
    for v in axis.values:
        for n in study.objects:
            for s in study.scalings:
                lines.append(_table_row(v.label, results[(v.cell, n, s)], study, claims))
    lines.append("")
    return "\n".join(lines)


def table_notes(study: Study) -> str:
    notes = ["pairs/instances: the instances where every method succeeded, of the instances in the cell.",
             "SEARCH relocated, switching %, success %: mean over the cell's runs as in Table I (relocated and "
             "switching rate over the successful runs, the switching rate also skipping runs with fewer than "
             "two tasks; success over all runs). The claims use paired runs (above).",
             "infeasible %: infeasible draws of the instance sampler / all its draws (the instances file's "
             f"`generator.draws`; {DASH} when the file does not record them)."]
    if study.has_motion:
        notes.append("reduction: SEARCH's makespan reduction (mean_other − mean_SEARCH)/mean_other over the "
                     "instances where both succeeded, with its paired bootstrap 95 % CI.")
    notes.append("claims: " + ", ".join(f"{MARKS[v]} {WORDS[v]}" for v in VERDICTS) + ".")
    return "\n".join(f"{i}. {n}" for i, n in enumerate(notes, start=1)) + "\n"


def render_inputs(study: Study, results: Sequence[CellResult], cells: Dict[Tuple[str, int, float], CellData],
                  names: Dict[str, str]) -> str:
    lines = ["## Inputs", "", "| cell | N | v | instances | runs | instances file | results file | commit |",
             "|---|---:|---:|---:|---:|---|---|---|"]
    for r in results:
        f = r.source
        commit = cells[r.key].data.files[0].header_text("commit")
        lines.append(f"| {names[r.cell]} | {r.objects} | {scaling_text(r.scaling)} | {r.instances} | {r.runs} "
                     f"| {f.instances} | {f.results} | {commit} |")
    lines.append("")
    return "\n".join(lines)


def render_report(study: Study, results: Sequence[CellResult], cells: Dict[Tuple[str, int, float], CellData],
                  labels: Dict[str, str], claims: Sequence[ClaimResult], names: Dict[str, str],
                  figures: Dict[str, List[str]], paper: Optional[PaperTable]) -> str:
    by_key = {r.key: r for r in results}
    intro = (f"{len(study.cells)} scenes × N = {', '.join(str(n) for n in study.objects)} × velocity scaling "
             f"{', '.join(scaling_text(v) for v in study.scalings)}, methods "
             f"{', '.join(labels[m] for m in study.methods)}, motion `{study.motion}`"
             + (" (task level: no makespan)" if not study.has_motion else "") + ". Generated by "
             "`analysis/regimes.py` from the study folder.")
    ref = ("The dotted lines of panel (a) are the paper's SEARCH means (Table I)."
           if paper is not None else "The paper's Table I was not found: panel (a) has no reference lines.")
    parts = ["# Regime study: which of the paper's claims hold where", "", intro, "", ref, "",
             render_claims(study, claims, "##")]
    for axis in study.axes:
        parts.append(render_axis(study, axis, by_key, labels, claims, figures[axis.slug]))
    parts += [table_notes(study), render_inputs(study, results, cells, names)]
    return "\n".join(parts)


# --- regimes.json ------------------------------------------------------------------------------


def _cell_dict(c: Cell) -> Dict[str, Any]:
    return {"mean": c.mean, "sd": c.sd, "n": c.n}


def regimes_json(study: Study, results: Sequence[CellResult], labels: Dict[str, str], claims: Sequence[ClaimResult],
                 names: Dict[str, str], figures: Dict[str, List[str]]) -> bytes:
    def ref(key: Tuple[str, int, float]) -> Dict[str, Any]:
        return {"cell": key[0], "objects": key[1], "velocity_scaling": key[2]}

    cells_out = []
    for r in results:
        entry: Dict[str, Any] = {
            "cell": r.cell, "name": names[r.cell], "objects": r.objects, "velocity_scaling": r.scaling,
            "instances_file": r.source.instances, "results_file": r.source.results, "instances": r.instances,
            "runs": r.runs, "all_succeeded": r.all_succeeded,
            "draws": None if r.draws is None else asdict(r.draws),
            "infeasible_fraction": r.infeasible, "trivial_fraction": r.trivial,
            "methods": {m: {k: _cell_dict(c) for k, c in per.items() if study.has_motion or k != "makespan"}
                        for m, per in r.methods.items()},
            "switching_rate": [p.as_dict("mean_difference") for p in r.switching.values()],
            "relocated": [p.as_dict("mean_difference") for p in r.relocated.values()],
            "claims": dict(r.verdicts)}
        if study.has_motion:
            entry["makespan_reduction"] = [p.as_dict("reduction") for p in r.reduction.values()]
        cells_out.append(entry)
    doc = {
        "format": REGIMES_FORMAT,
        "study": {"motion": study.motion, "objects": study.objects, "velocity_scalings": study.scalings,
                  "methods": [{"name": m, "label": labels[m]} for m in study.methods], "plan": study.plan},
        "definitions": {
            "pairing": pairing_text(study),
            "units": {"switching_rate": "%", "success_rate": "%", "relocated": "count", "makespan": "s",
                      "mean_difference": "SEARCH - other, in the measure's unit",
                      "reduction": "fraction: (mean_other - mean_SEARCH)/mean_other",
                      "infeasible_fraction": "infeasible draws / total draws", "trivial_fraction":
                      "trivial draws / total draws"},
            "bootstrap": {"kind": "percentile", "confidence": 0.95, "resamples": BOOTSTRAP_RESAMPLES,
                          "rng": f"numpy.random.default_rng({BOOTSTRAP_SEED})", "min_pairs": MIN_PAIRS},
            "paper_reductions": dict(PAPER_TEXT_REDUCTIONS),
            "verdicts": list(VERDICTS),
        },
        "axes": [{"name": a.name, "key": a.key, "slug": a.slug, "numeric": a.numeric, "figures": figures[a.slug],
                  "values": [{"label": v.label, "x": v.x, "cell": v.cell} for v in a.values]} for a in study.axes],
        "cells": cells_out,
        "claims": [{"id": c.spec.id, "text": c.spec.text, "rule": c.spec.rule, "checked": c.not_checked is None,
                    "not_checked": c.not_checked, "line": c.line,
                    "cells": {v: [ref(k) for k in c.cells[v]] for v in VERDICTS}} for c in claims],
    }
    return (json.dumps(_rounded(doc), indent=1, sort_keys=True, ensure_ascii=False) + "\n").encode("utf-8")


# --- the whole report --------------------------------------------------------------------------


def figure_names(study: Study, axis: Axis) -> List[str]:
    """`<axis-slug>.png`, or `<axis-slug>-v<scaling>.png` per scaling when the study has several."""
    if len(study.scalings) == 1:
        return [f"{axis.slug}.png"]
    return [f"{axis.slug}-v{scaling_text(v)}.png" for v in study.scalings]


def _paper(paper_dir: Optional[str], required: bool) -> Optional[PaperTable]:
    """The paper's Table I: required when --paper-dir was given, else used when it is there."""
    if paper_dir is None:
        return None
    if not required and not all(os.path.isfile(os.path.join(paper_dir, f"paper_table{i}.json")) for i in (1, 2)):
        return None
    return load_paper_tables(paper_dir)[0]


def build(study_dir: str, paper_dir: Optional[str] = None, paper_required: bool = False) -> Dict[str, bytes]:
    """Every output file's bytes; InputError for bad input, before anything is written."""
    study = load_study(study_dir)
    cells = load_cells(study)
    paper = _paper(paper_dir, paper_required)
    labels = method_labels(study, cells)
    names = cell_names(study)
    results = [compute_cell(study, cells[key]) for key in study.keys()]
    claims = decide_claims(study, results, labels, names)
    figures = {a.slug: figure_names(study, a) for a in study.axes}
    from .figures import axis_figure  # matplotlib only once the inputs are known to be good

    out: Dict[str, bytes] = {}
    by_key = {r.key: r for r in results}
    for axis in study.axes:
        for name, v in zip(figures[axis.slug], study.scalings):
            png, svg = axis_figure(study, axis, v, by_key, labels, paper)
            out[name] = png
            out[name[:-len(".png")] + ".svg"] = svg
    out[CLAIMS_MD] = render_claims(study, claims).encode("utf-8")
    out[REGIMES_JSON] = regimes_json(study, results, labels, claims, names, figures)
    out[REPORT_MD] = render_report(study, results, cells, labels, claims, names, figures, paper).encode("utf-8")
    return out


class _RegimesParser(_Parser):
    prefix = "regimes"


def main(argv: Optional[Sequence[str]] = None, default_paper_dir: Optional[str] = None) -> int:
    parser = _RegimesParser(prog="regimes.py", description="A duet study folder -> the regime report: per-axis "
                            "figures, regimes.md, claims.md and regimes.json (analysis/README.md).")
    parser.add_argument("--study", required=True, metavar="DIR", help="the study folder (with study.json)")
    parser.add_argument("--out", metavar="DIR", help="output folder (default: DIR/report; created if needed)")
    parser.add_argument("--paper-dir", metavar="DIR",
                        help="folder with paper_table1.json and paper_table2.json (default: the repository's "
                             "paper_results, used when it is there)")
    args = parser.parse_args(argv)
    out = args.out if args.out is not None else os.path.join(args.study, "report")
    paper_dir = args.paper_dir if args.paper_dir is not None else default_paper_dir
    return build_and_write(out, lambda: build(args.study, paper_dir, paper_required=args.paper_dir is not None),
                           _RegimesParser.prefix, REPORT_MD)

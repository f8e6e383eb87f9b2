"""Paired comparisons of a reference method (SEARCH by default) with each other method, and the
paper's headline claim (always SEARCH against DISTANCE, RANDOM and GREEDY).

The paper compares means only (Section V); the instances are shared by all methods ("the set
of test instances is identical across all methods", Section V-A), so runs pair by instance and
paired tests are the natural check. Definitions are in analysis/README.md.
"""

from __future__ import annotations

import warnings
from dataclasses import asdict, dataclass
from fractions import Fraction
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import scipy.stats

from .results import Dataset, PaperTable
from .tables import MEASURES, TABLE2_OBJECTS, Measure

REFERENCE = "search"  # the paper's proposed method: the default reference, and the claim's subject
CLAIM_OTHERS = ("greedy", "distance", "random")  # the paper's other methods, the claim's comparisons
BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 2022  # a fresh numpy default_rng(2022) for every interval: same inputs, same bytes
CONFIDENCE = 0.95
DECIMALS = 12  # differences are rounded before ranking, so float noise neither breaks ties nor hides zeros
EXACT_MAX_N = 400  # exact (conditional) Wilcoxon distribution up to this many non-zero differences
ALPHA = 0.05  # significance level of the footnote on tests that disagree (report.py)
PAIRED_MEASURES = ("switching_rate", "makespan")

# What the paper's text states about SEARCH (Section V-B), beside what its Table II
# means give.  Its "up to 9%" is GREEDY's own reduction against DISTANCE
# ((99.6 - 90.6)/99.6), not SEARCH's against GREEDY, so GREEDY has no text claim.
PAPER_TEXT_REDUCTIONS = {"distance": 0.273, "random": 0.229}
PAPER_TEXT_CLAIMS = {**{k: f"{v * 100:.1f} %" for k, v in PAPER_TEXT_REDUCTIONS.items()}, "greedy": "–"}


@dataclass
class Pairs:
    instances: List[str]
    reference: np.ndarray  # the reference method's values
    other: np.ndarray


def paired_values(data: Dataset, objects: int, other: str, measure: Measure,
                  reference: str = REFERENCE) -> Pairs:
    """Instances where both runs count for the measure (both successful if the measure says so) and
    both values exist; values scaled as in the tables (switching rate in %)."""
    ref = {r.instance: r for r in data.group(objects, reference)}
    instances, a, b = [], [], []
    for r in data.group(objects, other):
        s = ref.get(r.instance)
        if s is None:
            continue
        if measure.successful_only and not (s.success and r.success):
            continue
        va, vb = measure.value(s), measure.value(r)
        if va is None or vb is None:
            continue
        instances.append(r.instance)
        a.append(va * measure.scale)
        b.append(vb * measure.scale)
    return Pairs(instances, np.asarray(a, dtype=float), np.asarray(b, dtype=float))


def bootstrap_indices(n: int, resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED) -> np.ndarray:
    """Resampled pair indices, shape (resamples, n); pairs stay together (paired bootstrap)."""
    return np.random.default_rng(seed).integers(0, n, size=(resamples, n))


def percentile_interval(samples: np.ndarray, confidence: float = CONFIDENCE) -> Tuple[float, float]:
    tail = (1.0 - confidence) / 2.0 * 100.0
    lo, hi = np.percentile(samples, [tail, 100.0 - tail])
    return float(lo), float(hi)


def bootstrap_mean_ci(d: np.ndarray, resamples: int = BOOTSTRAP_RESAMPLES,
                      seed: int = BOOTSTRAP_SEED) -> Optional[Tuple[float, float]]:
    """Percentile bootstrap interval of the mean of d."""
    d = np.asarray(d, dtype=float)
    if d.size == 0:
        return None
    return percentile_interval(d[bootstrap_indices(d.size, resamples, seed)].mean(axis=1))


def relative_reduction(reference: np.ndarray, other: np.ndarray) -> float:
    """(mean_other - mean_reference) / mean_other: the paper's "reduction in execution time"."""
    mo = float(np.mean(other))
    return (mo - float(np.mean(reference))) / mo


def bootstrap_reduction_ci(reference: np.ndarray, other: np.ndarray, resamples: int = BOOTSTRAP_RESAMPLES,
                           seed: int = BOOTSTRAP_SEED) -> Optional[Tuple[float, float]]:
    if reference.size == 0:
        return None
    idx = bootstrap_indices(reference.size, resamples, seed)
    mo = other[idx].mean(axis=1)
    ma = reference[idx].mean(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = (mo - ma) / mo
    ratios = ratios[np.isfinite(ratios)]
    return percentile_interval(ratios) if ratios.size else None


@dataclass
class WilcoxonResult:
    statistic: Optional[float]  # min(R+, R-), scipy's two-sided statistic (midranks)
    p: Optional[float]  # None: no pairs, no test
    method: str  # "exact", "normal" or "none"
    n_nonzero: int


def nonzero_differences(d: np.ndarray) -> np.ndarray:
    d = np.round(np.asarray(d, dtype=float), DECIMALS)
    return d[d != 0]


def doubled_midranks(nz: np.ndarray) -> np.ndarray:
    """2 × the ranks of |d|, ties averaged: midranks are multiples of 1/2, so these are integers."""
    return np.rint(2.0 * scipy.stats.rankdata(np.abs(nz))).astype(np.int64)


def sign_flip_lower_tail(ranks2: Sequence[int], m: int) -> int:
    """The number of the 2^n sign patterns whose W+ (in doubled ranks) is at most m, exactly.

    The null distribution of W+ given the observed midranks is the convolution over the items of
    {0, 2·rank}, each with probability 1/2; its counts are the coefficients of prod (1 + x^r). The
    polynomial is held as one Python integer with x = 2^B (B bits per coefficient, more than any
    count, which is at most 2^n), so multiplying by (1 + x^r) is g + (g << r·B), and coefficients
    above x^m, which the tail never needs, are cut off."""
    if m < 0:
        return 0
    n = len(ranks2)
    bits = 8 * (n // 8 + 1)  # whole bytes, > n: no carry between coefficients
    limit = (m + 1) * bits
    mask = (1 << limit) - 1
    g = 1
    for r in sorted(int(r) for r in ranks2):
        if r > m:
            continue  # a positive sign here alone exceeds m: adds nothing to the tail
        g += g << (r * bits)
        if g.bit_length() > limit + limit // 2:  # trim now and then, not after every item
            g &= mask
    g &= mask
    # Sum of the coefficients x^0 .. x^m: byte j of every coefficient summed separately, weighted 256^j.
    table = np.frombuffer(g.to_bytes(limit // 8, "little"), dtype=np.uint8).reshape(m + 1, bits // 8)
    return sum(int(c) << (8 * j) for j, c in enumerate(table.sum(axis=0, dtype=np.int64)))


def exact_signed_rank_p(nz: np.ndarray) -> Tuple[float, float]:
    """(statistic, two-sided p) of the exact sign-flip test conditional on the observed midranks:
    p = P(|W+ - E| >= |w - E|), every sign pattern equally likely under H0. Doubled ranks make W+,
    E = n(n + 1)/4 (doubled: n(n + 1)/2, an integer) and the comparison exact integers."""
    ranks2 = doubled_midranks(nz)
    n = int(ranks2.size)
    total = int(ranks2.sum())  # n(n + 1)
    centre = total // 2
    w = int(ranks2[nz > 0].sum())
    statistic = min(w, total - w) / 2.0
    k = abs(w - centre)
    if k == 0:
        return statistic, 1.0
    # The distribution is symmetric about the centre (flip every sign), and for k > 0 the two tails
    # are disjoint: P(|W+ - E| >= k) = 2 P(W+ <= E - k).
    lower = sign_flip_lower_tail(ranks2, centre - k)
    return statistic, float(Fraction(2 * lower, 2 ** n))


def wilcoxon(d: np.ndarray) -> WilcoxonResult:
    """Two-sided Wilcoxon signed-rank test of paired differences, zero differences dropped
    (zero_method="wilcox"). Exact: the sign-flip distribution conditional on the midranks (ties
    and all) up to EXACT_MAX_N non-zero differences; above, the normal approximation with tie and
    continuity correction."""
    d = np.asarray(d, dtype=float)
    if d.size == 0:
        return WilcoxonResult(None, None, "none", 0)
    nz = nonzero_differences(d)
    if nz.size == 0:
        return WilcoxonResult(0.0, 1.0, "none", 0)  # no difference at all: no evidence against H0
    if nz.size <= EXACT_MAX_N:
        statistic, p = exact_signed_rank_p(nz)
        return WilcoxonResult(statistic, p, "exact", int(nz.size))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = scipy.stats.wilcoxon(nz, zero_method="wilcox", correction=True, alternative="two-sided",
                                   method="approx")
    return WilcoxonResult(float(res.statistic), min(1.0, float(res.pvalue)), "normal", int(nz.size))


def rank_biserial(d: np.ndarray) -> Optional[float]:
    """Matched-pairs rank-biserial correlation (Kerby 2014): (R+ - R-) / (R+ + R-) over the non-zero
    differences, ranks of |d| averaged over ties. +1: every non-zero difference is positive."""
    nz = nonzero_differences(d)
    if nz.size == 0:
        return None
    ranks = scipy.stats.rankdata(np.abs(nz))
    r_plus = float(ranks[nz > 0].sum())
    r_minus = float(ranks[nz < 0].sum())
    return (r_plus - r_minus) / (r_plus + r_minus)


def holm(pvalues: Sequence[Optional[float]]) -> List[Optional[float]]:
    """Holm's step-down adjustment over the defined p-values (None stays None)."""
    idx = [i for i, p in enumerate(pvalues) if p is not None]
    m = len(idx)
    order = sorted(idx, key=lambda i: (pvalues[i], i))
    adjusted: List[Optional[float]] = [None] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))  # type: ignore[operator]
        adjusted[i] = running
    return adjusted


@dataclass
class Comparison:
    measure: str
    unit: str
    objects: int
    method: str
    label: str
    n_pairs: int
    mean_reference: Optional[float]  # in statistics.json: "mean_<reference name>" (mean_search by default)
    mean_other: Optional[float]
    mean_difference: Optional[float]  # reference - other
    ci95: Optional[Tuple[float, float]]
    wilcoxon_statistic: Optional[float]
    wilcoxon_method: str
    n_nonzero: int
    p: Optional[float]
    rank_biserial: Optional[float]
    p_holm: Optional[float] = None
    # Holm-adjusted p < ALPHA while the CI of the mean difference contains 0: the rank test sees a
    # consistent shift in most pairs, the mean is pulled by a few large differences (footnoted).
    significant_but_ci_contains_0: bool = False
    reference: str = REFERENCE  # the method compared with `method`

    def as_dict(self) -> Dict[str, object]:
        d = asdict(self)
        d["ci95"] = list(self.ci95) if self.ci95 is not None else None
        del d["reference"]  # named by the key of its mean, and by definitions/difference
        d[reference_mean_key(self.reference)] = d.pop("mean_reference")
        return d


def reference_mean_key(reference: str) -> str:
    """statistics.json's key of the reference's mean: "mean_search" for SEARCH, "mean_mine" for a method
    "mine"; "mean_reference" if that would clash with another key (a method named "other" or "difference")."""
    key = f"mean_{reference}"
    return "mean_reference" if key in ("mean_other", "mean_difference") else key


def compare(data: Dataset, objects: int, other: str, measure_key: str, reference: str = REFERENCE) -> Comparison:
    m = MEASURES[measure_key]
    pairs = paired_values(data, objects, other, m, reference)
    d = pairs.reference - pairs.other
    w = wilcoxon(d)
    n = len(pairs.instances)
    return Comparison(
        measure=measure_key, unit=m.unit, objects=objects, method=other, label=data.label(other), n_pairs=n,
        mean_reference=float(np.mean(pairs.reference)) if n else None,
        mean_other=float(np.mean(pairs.other)) if n else None,
        mean_difference=float(np.mean(d)) if n else None,
        ci95=bootstrap_mean_ci(d), wilcoxon_statistic=w.statistic, wilcoxon_method=w.method,
        n_nonzero=w.n_nonzero, p=w.p, rank_biserial=rank_biserial(d), reference=reference)


def measure_available(data: Dataset, measure_key: str) -> bool:
    """The makespan exists only with motion; the switching rate always."""
    return measure_key != "makespan" or data.has_makespan()


def comparisons(data: Dataset, measure_key: str, reference: str = REFERENCE) -> List[Comparison]:
    """The reference vs every other method at every N where both ran; Holm over this list (one
    measure's family: the other methods × every N in the report)."""
    out = []
    if not measure_available(data, measure_key):
        return out
    for n in data.sizes():
        if not data.group(n, reference):
            continue
        for m in data.methods_present():
            if m.name != reference and data.group(n, m.name):
                out.append(compare(data, n, m.name, measure_key, reference))
    for c, adj in zip(out, holm([c.p for c in out])):
        c.p_holm = adj
        c.significant_but_ci_contains_0 = ci_disagrees(c)
    return out


def ci_disagrees(c: Comparison, alpha: float = ALPHA) -> bool:
    """The Wilcoxon test is significant after Holm but the bootstrap CI of the mean contains 0."""
    return (c.p_holm is not None and c.p_holm < alpha and c.ci95 is not None
            and c.ci95[0] <= 0.0 <= c.ci95[1])


# --- the headline claim (Section V-B, Table II) -------------------------------------------------


@dataclass
class ClaimRow:
    method: str
    label: str
    n_pairs: int
    mean_search_s: Optional[float]
    mean_other_s: Optional[float]
    reduction: Optional[float]  # fraction
    ci95: Optional[Tuple[float, float]]
    paper_reduction: Optional[float]  # from Table II means
    paper_text: Optional[str]
    verdict: str
    supports: Optional[bool]

    def as_dict(self) -> Dict[str, object]:
        d = asdict(self)
        d["ci95"] = list(self.ci95) if self.ci95 is not None else None
        return d


@dataclass
class Claim:
    status: str  # "ok", "no_n20", "no_makespan", "no_search", "no_others"
    message: str
    rows: List[ClaimRow]
    headline: str


def paper_reduction(paper: PaperTable, label: str) -> Optional[float]:
    s = paper.cell(TABLE2_OBJECTS, "makespan", "SEARCH")
    o = paper.cell(TABLE2_OBJECTS, "makespan", label)
    if s is None or o is None or o[0] == 0:
        return None
    return (o[0] - s[0]) / o[0]


def verdict(n: int, ci: Optional[Tuple[float, float]], paper: Optional[float]) -> Tuple[str, Optional[bool]]:
    """Plain words for one comparison: does the CI exclude 0 with the paper's sign, and how does
    it sit against the paper's magnitude."""
    if n < 2 or ci is None:
        return f"not enough paired successful instances (n = {n}) to judge", None
    lo, hi = ci
    if hi < 0:
        return "contradicts the paper: SEARCH's makespan is longer (the CI lies below 0)", False
    if lo <= 0:
        return "does not support the paper: the CI contains 0 (no clear difference)", False
    text = "supports the direction: SEARCH's makespan is shorter (the CI excludes 0)"
    if paper is not None:
        pct = f"{paper * 100:.1f} %"
        if lo <= paper <= hi:
            text += f", and the CI contains the paper's {pct}"
        elif hi < paper:
            text += f", but smaller than the paper's {pct} (the CI lies below it)"
        else:
            text += f", and larger than the paper's {pct} (the CI lies above it)"
    return text, True


def claim_check(data: Dataset, paper: PaperTable) -> Claim:
    n = TABLE2_OBJECTS
    runs = [r for r in data.runs if r.objects == n]
    if not runs:
        return Claim("no_n20", f"The claim check needs motion results at N = {n}; these results hold no "
                               f"runs with N = {n}.", [], "not checked")
    if not any(r.makespan_s is not None for r in runs):
        files = {r.file for r in runs}
        why = ("they are task-level (`--motion none`)" if all(f.motion == "none" for f in data.files if f.path in files)
               else "no successful run carries one")
        return Claim("no_makespan", f"The claim check needs motion results (makespan) at N = {n}; these "
                                    f"results have no makespan: {why}.", [], "not checked")
    if not data.group(n, REFERENCE):
        return Claim("no_search", f"The claim check needs SEARCH's runs (method name search) at N = {n}, beside "
                                  "DISTANCE's, RANDOM's or GREEDY's.", [], "not checked")
    rows = []
    # The paper's claim: SEARCH against its other methods only; a method of one's own is not part of it.
    order = [m for m in data.methods_present() if m.name in CLAIM_OTHERS and data.group(n, m.name)]
    if not order:
        return Claim("no_others", f"The claim check needs the runs of DISTANCE, RANDOM or GREEDY (method names "
                                  f"distance, random, greedy) beside SEARCH's at N = {n}.", [], "not checked")
    for m in order:
        pairs = paired_values(data, n, m.name, MEASURES["makespan"])
        k = len(pairs.instances)
        red = relative_reduction(pairs.reference, pairs.other) if k else None
        ci = bootstrap_reduction_ci(pairs.reference, pairs.other) if k else None
        pr = paper_reduction(paper, m.label)
        text, supports = verdict(k, ci, pr)
        rows.append(ClaimRow(m.name, m.label, k, float(np.mean(pairs.reference)) if k else None,
                             float(np.mean(pairs.other)) if k else None, red, ci, pr,
                             PAPER_TEXT_CLAIMS.get(m.name), text, supports))
    headline_rows = [r for r in rows if r.method in ("distance", "random")]
    if len(headline_rows) < 2:
        headline = "not checked: the headline compares SEARCH with DISTANCE and RANDOM, and one is missing"
    elif any(r.supports is None for r in headline_rows):
        headline = "not checked: too few paired successful instances"
    elif all(r.supports for r in headline_rows):
        reach = all(r.paper_reduction is None or r.ci95[1] >= r.paper_reduction  # type: ignore[index]
                    for r in headline_rows)
        headline = ("supported in direction: SEARCH's makespan is shorter than DISTANCE's and RANDOM's; "
                    + ("each CI reaches the paper's magnitude" if reach
                       else "below the paper's magnitude (a CI lies below the paper's value)"))
    elif any(r.supports for r in headline_rows):
        headline = "partly supported: only one of DISTANCE and RANDOM is clearly slower than SEARCH"
    else:
        headline = "not supported: SEARCH's makespan is not clearly shorter than DISTANCE's and RANDOM's"
    return Claim("ok", "", rows, headline)

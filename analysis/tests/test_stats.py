"""Paired statistics against independent computations on hand-made pairs."""

import itertools
import math

import numpy as np
import pytest
import scipy.stats

from conftest import MOTION, TASK, header, read_records, run, write_jsonl
from duet_analysis.results import load_results
from duet_analysis.stats import (EXACT_MAX_N, bootstrap_mean_ci, bootstrap_reduction_ci, comparisons,
                                 doubled_midranks, holm, rank_biserial, relative_reduction, sign_flip_lower_tail,
                                 ci_disagrees, wilcoxon)


def midranks(a):
    """Ranks of a, ties averaged, by definition (no scipy)."""
    s = sorted(a)
    return np.asarray([np.mean([j + 1 for j, y in enumerate(s) if y == x]) for x in a])


def exact_two_sided(d):
    """Brute force: every sign pattern of the observed (mid)ranks of the non-zero |d| is equally
    likely; p = P(|W+ - E| >= |w - E|)."""
    d = np.asarray([x for x in d if x != 0], dtype=float)
    ranks = midranks(np.abs(d))
    e = ranks.sum() / 2
    w = ranks[d > 0].sum()
    hits = sum(abs(sum(r for r, s in zip(ranks, signs) if s) - e) >= abs(w - e) - 1e-9
               for signs in itertools.product([0, 1], repeat=d.size))
    return hits / 2 ** d.size


def normal_two_sided(d):
    """Normal approximation with tie and continuity correction (as R's wilcox.test, correct = TRUE)."""
    d = np.asarray([x for x in d if x != 0], dtype=float)
    n = d.size
    a = np.abs(d)
    ranks = midranks(a)
    r_plus = ranks[d > 0].sum()
    mean = n * (n + 1) / 4
    _, counts = np.unique(a, return_counts=True)
    var = n * (n + 1) * (2 * n + 1) / 24 - np.sum(counts ** 3 - counts) / 48
    z = (abs(r_plus - mean) - 0.5) / math.sqrt(var)
    return math.erfc(z / math.sqrt(2))


@pytest.mark.parametrize("d", [[1.0, 2.0, 3.0, 4.0, 5.0], [1.5, -2.0, 3.0, 4.0, -0.5, 6.0, 7.0],
                               [-3.0, -1.0, 2.0], [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, 0.8, 0.9, 1.0, 1.1]])
def test_exact_wilcoxon_matches_enumeration(d):
    w = wilcoxon(np.asarray(d))
    assert w.method == "exact"
    assert w.p == pytest.approx(exact_two_sided(d), rel=1e-12)


def test_zeros_are_dropped_before_the_exact_test():
    d = [0.0, 0.0, 1.0, 2.0, -3.0, 4.0]
    w = wilcoxon(np.asarray(d))
    assert (w.method, w.n_nonzero) == ("exact", 4)
    assert w.p == pytest.approx(exact_two_sided([1.0, 2.0, -3.0, 4.0]))


def test_exact_matches_scipy_for_untied_samples():
    d = np.asarray([0.7, -1.9, 2.4, 3.1, -0.2, 5.6, 4.05, 6.3])
    w = wilcoxon(d)
    ref = scipy.stats.wilcoxon(d, method="exact")
    assert w.method == "exact"
    assert w.p == pytest.approx(ref.pvalue, rel=1e-12)
    assert w.statistic == ref.statistic
    rng = np.random.default_rng(3)
    for n in (1, 2, 5, 12, 25, 40):
        d = rng.normal(0.4, 1.0, size=n)
        assert wilcoxon(d).p == pytest.approx(scipy.stats.wilcoxon(d, method="exact").pvalue, rel=1e-12), n


def test_exact_with_ties():
    assert wilcoxon(np.full(5, 12.5)).p == 0.0625  # 2 of the 2^5 patterns are as extreme: all + or all -
    assert wilcoxon(np.full(5, -3.0)).p == 0.0625
    assert wilcoxon(np.asarray([1.0, -1.0, 2.0, -2.0, 0.0])).p == 1.0  # symmetric: W+ = E
    assert wilcoxon(np.asarray([3.0, -3.0])).p == 1.0
    w = wilcoxon(np.asarray([100.0, 100.0, 100.0, 0.0, 50.0, -50.0, 25.0]))
    assert (w.method, w.n_nonzero) == ("exact", 6)
    assert w.statistic == 2.5  # R- = midrank of |-50| (2.5 over 2 and 3)


@pytest.mark.parametrize("seed", range(12))
def test_exact_with_ties_matches_enumeration(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 11))
    d = rng.integers(-3, 4, size=n).astype(float) * 12.5  # heavily tied, zeros included
    w = wilcoxon(d)
    if not np.any(d):
        assert w.p == 1.0 and w.method == "none"
    else:
        assert w.method == "exact" and w.n_nonzero == np.count_nonzero(d)
        assert w.p == pytest.approx(exact_two_sided(d), rel=1e-12, abs=0.0)


def test_lower_tail_counts_are_exact_integers():
    # Against a plain dynamic programme over Python integers, with ties and more than 64 items
    # (counts beyond any float or int64).
    rng = np.random.default_rng(7)
    nz = rng.integers(1, 9, size=90).astype(float)
    ranks2 = doubled_midranks(nz)
    assert np.all(ranks2 == np.rint(2 * midranks(nz)))
    counts = [1] + [0] * int(ranks2.sum())
    for r in ranks2:
        counts = [c + (counts[k - r] if k >= r else 0) for k, c in enumerate(counts)]
    for m in (-1, 0, 5, 100, 2000, int(ranks2.sum()) // 2, int(ranks2.sum())):
        assert sign_flip_lower_tail(ranks2, m) == sum(counts[:m + 1]), m
    assert sum(counts) == 2 ** 90


def test_exact_up_to_400_then_normal():
    rng = np.random.default_rng(11)
    d = rng.integers(1, 30, size=EXACT_MAX_N + 1).astype(float) * rng.choice([-1.0, 1.0], size=EXACT_MAX_N + 1)
    d[:60] = np.abs(d[:60])
    w = wilcoxon(d[:EXACT_MAX_N])
    assert w.method == "exact" and w.n_nonzero == EXACT_MAX_N
    assert w.p == pytest.approx(normal_two_sided(d[:EXACT_MAX_N]), rel=0.05)  # large n: close to normal
    big = wilcoxon(d)
    assert big.method == "normal" and big.n_nonzero == EXACT_MAX_N + 1
    assert big.p == pytest.approx(normal_two_sided(d), rel=1e-12)


def test_float_noise_neither_breaks_ties_nor_hides_zeros():
    third = 1.0 / 3.0
    d = np.asarray([1.0 - 2 * third, third, 2 * third - third, 0.1 + 0.2 - 0.3])
    w = wilcoxon(d)
    assert w.n_nonzero == 3 and w.method == "exact"  # three tied thirds, one zero
    assert w.p == 0.25


def test_degenerate_cases_do_not_crash():
    none = wilcoxon(np.asarray([]))
    assert none.p is None and none.method == "none"
    zeros = wilcoxon(np.zeros(5))
    assert zeros.p == 1.0 and zeros.n_nonzero == 0
    assert rank_biserial(np.zeros(5)) is None
    assert bootstrap_mean_ci(np.asarray([])) is None
    single = wilcoxon(np.asarray([2.0]))
    assert single.p == 1.0


def test_rank_biserial():
    assert rank_biserial(np.asarray([0.5, 1.0, 2.0, 3.0])) == 1.0
    assert rank_biserial(np.asarray([-0.5, -1.0, 0.0, -3.0])) == -1.0
    # ranks 1, 2, 3, 4 with signs + - + +: (8 - 2) / 10
    assert rank_biserial(np.asarray([1.0, -2.0, 3.0, 4.0])) == pytest.approx(0.6)
    # ties share the average rank: |d| = 1, 1, 2 -> ranks 1.5, 1.5, 3; R+ = 4.5, R- = 1.5
    assert rank_biserial(np.asarray([1.0, -1.0, 2.0])) == pytest.approx(0.5)


def test_holm():
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert holm([None, 0.2, None]) == [None, 0.2, None]
    rng = np.random.default_rng(5)
    for _ in range(50):
        p = list(rng.uniform(0, 0.3, size=9) ** 2)
        adj = holm(p)
        assert all(a >= r for a, r in zip(adj, p))
        assert all(a <= 1.0 for a in adj)
        order = np.argsort(p, kind="stable")
        assert all(adj[i] <= adj[j] for i, j in zip(order, order[1:]))


def test_bootstrap_is_reproducible_and_contains_the_estimate():
    d = np.asarray([3.1, -1.41, 4.159, 0.265, -5.35, 8.979, 3.23, 8.46])
    ci1, ci2 = bootstrap_mean_ci(d), bootstrap_mean_ci(d)
    assert ci1 == ci2
    assert ci1[0] <= d.mean() <= ci1[1]
    assert bootstrap_mean_ci(d, seed=1) != ci1
    a, b = np.asarray([60.0, 70.0, 80.0]), np.asarray([90.0, 100.0, 115.0])
    red = bootstrap_reduction_ci(a, b)
    assert red == bootstrap_reduction_ci(a, b)
    assert red[0] <= relative_reduction(a, b) <= red[1]


def test_comparisons_pair_by_instance_over_successful_defined_rates():
    data = load_results(MOTION)
    rows = comparisons(data, "switching_rate")
    assert len(rows) == 9  # three others × three N: one Holm family
    records = [r for p in MOTION for r in read_records(p)[1:]]
    for c in rows:
        def rate(method):
            return {r["instance"]: r["switching_rate"] for r in records
                    if r["objects"] == c.objects and r["method"] == method and r["success"]
                    and r["switching_rate"] is not None}
        s, o = rate("search"), rate(c.method)
        common = sorted(set(s) & set(o))
        assert c.n_pairs == len(common)
        diff = np.mean([100 * (s[i] - o[i]) for i in common])
        assert c.mean_difference == pytest.approx(diff)
        assert c.p_holm >= c.p
        assert c.ci95[0] <= c.mean_difference <= c.ci95[1]


def test_makespan_comparisons_need_motion():
    assert comparisons(load_results(TASK), "makespan") == []
    assert len(comparisons(load_results(TASK), "switching_rate")) == 9


def test_a_hand_made_family(tmp_path):
    # SEARCH switches more on every instance against GREEDY; equal to RANDOM everywhere.
    recs = [header(objects=20)]
    for i in range(6):
        recs.append(run(f"i{i}", "search", switches=2, relocated=3))
        recs.append(run(f"i{i}", "greedy", switches=i % 2, relocated=3))
        recs.append(run(f"i{i}", "random", switches=2, relocated=3))
    data = load_results([write_jsonl(tmp_path / "r.jsonl", recs)])
    rows = {c.method: c for c in comparisons(data, "switching_rate")}
    g, r = rows["greedy"], rows["random"]
    assert g.rank_biserial == 1.0 and g.n_pairs == 6 and g.mean_difference == pytest.approx(75.0)
    assert r.p == 1.0 and r.rank_biserial is None and r.mean_difference == 0.0
    assert g.p_holm == pytest.approx(min(1.0, 2 * g.p))  # family of two
    assert r.p_holm == 1.0


def _shift_with_an_outlier(tmp_path):
    """SEARCH 0.5 s longer than GREEDY on 19 instances and 40 s shorter on one: Wilcoxon sees the
    shift, the mean difference's CI contains 0. RANDOM is 2 s faster everywhere: both agree."""
    recs = [header(objects=20)]
    for i in range(20):
        recs.append(run(f"i{i:02d}", "search", makespan=20.0))
        recs.append(run(f"i{i:02d}", "greedy", makespan=19.5 + i * 0.01 if i else 60.0))
        recs.append(run(f"i{i:02d}", "random", makespan=22.0 + i * 0.01))
    return load_results([write_jsonl(tmp_path / "r.jsonl", recs)])


def test_significant_rank_test_with_a_ci_containing_0_is_flagged(tmp_path):
    rows = {c.method: c for c in comparisons(_shift_with_an_outlier(tmp_path), "makespan")}
    g, r = rows["greedy"], rows["random"]
    assert g.p_holm < 0.05 and g.ci95[0] <= 0.0 <= g.ci95[1]
    assert g.significant_but_ci_contains_0 and ci_disagrees(g)
    assert r.p_holm < 0.05 and r.ci95[1] < 0 and not r.significant_but_ci_contains_0
    assert g.as_dict()["significant_but_ci_contains_0"] is True


def test_bootstrap_intervals_cover_a_known_mean_and_reduction_about_95_percent():
    """Coverage on synthetic paired data with a known truth: over 200 seeded samples, the
    nominal 95 % percentile intervals contain the true mean difference (40 pairs) and the true
    relative reduction (60 pairs) at least 93 % of the time, and are not so wide that they always do
    (at most 99.5 %). Measured: 197 and 189 of 200; passing 90 % intervals off as 95 % gives 184 and
    180, and fails."""
    true_mean, mean_ref, mean_other = 0.7, 10.0, 12.0
    true_reduction = (mean_other - mean_ref) / mean_other
    samples = 200
    rng = np.random.default_rng(20261218)
    hits_mean = 0
    for k in range(samples):
        lo, hi = bootstrap_mean_ci(rng.normal(true_mean, 2.0, size=40), resamples=2000, seed=k)
        hits_mean += lo <= true_mean <= hi
    rng = np.random.default_rng(20261219)
    hits_reduction = 0
    for k in range(samples):
        ref = rng.normal(mean_ref, 1.5, size=60)
        other = ref + rng.normal(mean_other - mean_ref, 1.0, size=60)  # paired: the same instances
        lo, hi = bootstrap_reduction_ci(ref, other, resamples=2000, seed=k)
        hits_reduction += lo <= true_reduction <= hi
    for hits in (hits_mean, hits_reduction):
        assert 0.93 * samples <= hits <= 0.995 * samples, (hits_mean, hits_reduction)

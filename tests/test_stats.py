"""The shared statistics, against hand-computed values and scipy's own."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from hitab import stats


def test_half_width_by_hand() -> None:
    # 1, 2, 3: mean 2, sd 1, sem 1/sqrt(3), t(0.975, 2) = 4.302652729...
    hw = float(stats.half_width([1.0, 2.0, 3.0]))
    assert hw == pytest.approx(4.302652729911275 / math.sqrt(3))
    assert stats.mean_ci([1.0, 2.0, 3.0]) == pytest.approx((2.0, hw))


def test_half_width_columns_and_degenerate() -> None:
    x = np.array([[1.0, 10.0], [3.0, 10.0]])
    hw = stats.half_width(x)
    assert hw.shape == (2,)
    assert hw[1] == 0.0
    assert hw[0] == pytest.approx(sps.t.ppf(0.975, 1) * math.sqrt(2) / math.sqrt(2))
    assert stats.half_width(np.ones((1, 3))).tolist() == [0.0, 0.0, 0.0]
    m, h = stats.mean_ci([4.0])
    assert m == 4.0
    assert math.isnan(h)
    assert all(math.isnan(v) for v in stats.mean_ci([]))


def test_welch_matches_scipy_and_handles_no_spread() -> None:
    a, b = [1.0, 2.0, 4.0, 7.0], [3.0, 5.0, 8.0, 9.0, 12.0]
    ref = sps.ttest_ind(a, b, equal_var=False)
    assert stats.welch(a, b) == pytest.approx((ref.statistic, ref.pvalue))
    assert stats.welch_p(a, b) == pytest.approx(ref.pvalue)
    assert stats.welch([2.0, 2.0], [3.0, 3.0]) == (math.inf, 0.0)
    assert stats.welch([2.0, 2.0], [2.0, 2.0]) == (0.0, 1.0)
    assert math.isnan(stats.welch_p([1.0], [1.0, 2.0]))


def test_welch_from_summary_statistics_matches_the_samples() -> None:
    a, b = np.array([1.0, 2.0, 4.0, 7.0]), np.array([3.0, 5.0, 8.0, 9.0, 12.0])
    summary = stats.welch_summary(a.mean(), a.std(ddof=1), a.size, b.mean(), b.std(ddof=1), b.size)
    assert summary == pytest.approx(stats.welch(a, b))
    assert stats.welch_summary(2.0, 0.0, 5, 3.0, 0.0, 5) == (math.inf, 0.0)
    assert stats.welch_summary(2.0, 0.0, 5, 2.0, 0.0, 5) == (0.0, 1.0)
    assert all(math.isnan(v) for v in stats.welch_summary(2.0, 1.0, 1, 3.0, 1.0, 5))


def test_paired_matches_scipy() -> None:
    a, b = [0.9, 0.8, 0.85, 0.95], [0.85, 0.8, 0.7, 0.9]
    ref = sps.ttest_rel(a, b)
    assert stats.paired(a, b) == pytest.approx((ref.statistic, ref.pvalue))
    assert stats.paired([1.0, 2.0], [1.0, 2.0]) == (0.0, 1.0)
    assert stats.paired([2.0, 3.0], [1.0, 2.0]) == (math.inf, 0.0)
    with pytest.raises(ValueError, match="equal lengths"):
        stats.paired([1.0], [1.0, 2.0])


def test_bonferroni() -> None:
    assert stats.bonferroni(0.01, 4) == pytest.approx(0.04)
    assert stats.bonferroni(0.4, 4) == 1.0
    with pytest.raises(ValueError, match="at least 1"):
        stats.bonferroni(0.1, 0)


def test_two_proportions_is_fishers_exact_test() -> None:
    assert stats.two_proportions(3, 10, 3, 10) == pytest.approx(1.0)
    p = stats.two_proportions(9924, 10_000, 9800, 10_000)
    assert p == pytest.approx(sps.fisher_exact([[9924, 76], [9800, 200]]).pvalue)
    assert p < 1e-10
    # By hand: 1 of 1 against 0 of 1 leaves two equally likely tables, p = 1.
    assert stats.two_proportions(1, 1, 0, 1) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="successes"):
        stats.two_proportions(11, 10, 0, 10)


def test_homogeneity_drops_empty_categories() -> None:
    same = stats.homogeneity([50, 0, 50], [500, 0, 500])
    assert same == pytest.approx((0.0, 1.0))
    # By hand: [[10, 0], [0, 10]] has chi2 = 20 on one degree of freedom.
    chi2, p = stats.homogeneity([10, 0, 0], [0, 0, 10])
    assert chi2 == pytest.approx(20.0)
    assert p == pytest.approx(7.744e-6, rel=1e-3)
    assert stats.homogeneity([5, 0], [7, 0]) == (0.0, 1.0)  # one category left: nothing to test
    with pytest.raises(ValueError, match="same categories"):
        stats.homogeneity([1, 2], [1, 2, 3])

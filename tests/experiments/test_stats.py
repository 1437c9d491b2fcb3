"""The shared statistics, against hand-computed values and scipy's own."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from hitab.experiments import stats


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

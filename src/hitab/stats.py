"""The statistics every experiment reports: Student-t intervals, Welch's and paired t-tests,
Bonferroni's correction, and two tests on counts (Fisher's exact test of two proportions, the
chi-square test of homogeneity).

One place for them, so that every report computes an interval or a test the same way; it sits
in the lowest layer, beside :mod:`hitab.errors`, so that a world's own summaries (keepaway's
:func:`~hitab.domains.keepaway.evaluation.summarise`) use it too. They
wrap :mod:`scipy.stats`; what they add is the handling of the degenerate cases the experiments
meet (fewer than two values, samples without spread), with the result each report needs.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

CONFIDENCE = 0.95
"""The confidence level of every interval and test of the reports (the dissertation's 95 %)."""


def half_width(x: ArrayLike, level: float = CONFIDENCE) -> NDArray[np.float64]:
    """Half-width of the two-sided Student-t confidence interval of the mean, along axis 0.

    Args:
        x: array of shape (n, ...): ``n`` observations of each quantity.
        level: the confidence level.

    Returns:
        array of shape ``x.shape[1:]``; zeros for fewer than two observations (an error bar
        of no width, for curves and plots: :func:`mean_ci`, which tables use, says NaN).
    """
    from scipy import stats

    a = np.asarray(x, dtype=np.float64)
    n = a.shape[0]
    if n < 2:
        return np.zeros(a.shape[1:])
    sem = a.std(axis=0, ddof=1) / math.sqrt(n)
    return np.asarray(sem * stats.t.ppf(0.5 + level / 2, n - 1), dtype=np.float64)


def mean_ci(x: ArrayLike, level: float = CONFIDENCE) -> tuple[float, float]:
    """Mean and half-width of its two-sided Student-t confidence interval.

    Returns:
        ``(mean, half_width)``: NaN for both when ``x`` is empty; the half-width is NaN for one
        value (no spread can be estimated).
    """
    a = np.asarray(x, dtype=np.float64).ravel()
    if a.size == 0:
        return math.nan, math.nan
    if a.size == 1:
        return float(a[0]), math.nan
    return float(a.mean()), float(half_width(a, level))


def welch(a: ArrayLike, b: ArrayLike) -> tuple[float, float]:
    """Welch's two-sided t-test that two independent samples have the same mean.

    Returns:
        ``(t, p)``. When neither sample has any spread (or one has fewer than two values) the
        test is decided by the means alone: ``(inf, 0)`` if they differ, ``(0, 1)`` if not.
    """
    from scipy import stats

    xa = np.asarray(a, dtype=np.float64).ravel()
    xb = np.asarray(b, dtype=np.float64).ravel()
    if xa.size < 2 or xb.size < 2 or (xa.std() == 0 and xb.std() == 0):
        if xa.size == 0 or xb.size == 0:
            return math.nan, math.nan
        differ = bool(xa.mean() != xb.mean())
        return (math.inf, 0.0) if differ else (0.0, 1.0)
    res = stats.ttest_ind(xa, xb, equal_var=False)
    return float(res.statistic), float(res.pvalue)


def welch_summary(
    mean_a: float, sd_a: float, n_a: int, mean_b: float, sd_b: float, n_b: int
) -> tuple[float, float]:
    """:func:`welch` from summary statistics: means, sample standard deviations and sizes.

    For a published mean whose samples are not available, with a spread estimated elsewhere.

    Returns:
        ``(t, p)``; the degenerate cases as :func:`welch` (no spread: decided by the means;
        NaN for fewer than two values in a sample).
    """
    from scipy import stats

    if n_a < 2 or n_b < 2:
        return math.nan, math.nan
    if sd_a == 0 and sd_b == 0:
        return (math.inf, 0.0) if mean_a != mean_b else (0.0, 1.0)
    res = stats.ttest_ind_from_stats(mean_a, sd_a, n_a, mean_b, sd_b, n_b, equal_var=False)
    return float(res.statistic), float(res.pvalue)


def welch_p(a: ArrayLike, b: ArrayLike) -> float:
    """The p-value of :func:`welch`; NaN when a sample has fewer than two values."""
    xa = np.asarray(a, dtype=np.float64).ravel()
    xb = np.asarray(b, dtype=np.float64).ravel()
    if xa.size < 2 or xb.size < 2:
        return math.nan
    return welch(xa, xb)[1]


def paired(a: ArrayLike, b: ArrayLike) -> tuple[float, float]:
    """The two-sided paired t-test that two matched samples have the same mean.

    Returns:
        ``(t, p)``; ``(0, 1)`` when every difference is zero, ``(inf, 0)`` when every
        difference is the same non-zero number.

    Raises:
        ValueError: the samples have different lengths.
    """
    from scipy import stats

    xa = np.asarray(a, dtype=np.float64).ravel()
    xb = np.asarray(b, dtype=np.float64).ravel()
    if xa.shape != xb.shape:
        raise ValueError(f"paired samples need equal lengths, got {xa.size} and {xb.size}")
    d = xa - xb
    if d.size < 2 or d.std() == 0:
        if d.size == 0:
            return math.nan, math.nan
        return (math.inf, 0.0) if d.mean() != 0 else (0.0, 1.0)
    res = stats.ttest_rel(xa, xb)
    return float(res.statistic), float(res.pvalue)


def bonferroni(p: float, m: int) -> float:
    """The Bonferroni-corrected p-value of one of ``m`` comparisons: ``min(1, p * m)``."""
    if m < 1:
        raise ValueError(f"the number of comparisons must be at least 1, got {m}")
    return min(1.0, float(p) * m)


def two_proportions(k_a: int, n_a: int, k_b: int, n_b: int) -> float:
    """Fisher's exact two-sided test that ``k_a`` successes out of ``n_a`` and ``k_b`` out of
    ``n_b`` come from the same proportion.

    Returns:
        the p-value.

    Raises:
        ValueError: a count is negative or larger than its total, or a total is zero.
    """
    from scipy import stats

    for k, n in ((k_a, n_a), (k_b, n_b)):
        if n < 1 or not 0 <= k <= n:
            raise ValueError(f"need 0 <= successes <= trials and trials >= 1, got {k} of {n}")
    res = stats.fisher_exact([[k_a, n_a - k_a], [k_b, n_b - k_b]])
    return float(res.pvalue)


def homogeneity(counts_a: ArrayLike, counts_b: ArrayLike) -> tuple[float, float]:
    """The chi-square test that two samples of counts over the same categories come from the
    same distribution (a 2 x K contingency table).

    Categories empty in both samples are dropped.

    Returns:
        ``(chi2, p)``; ``(0, 1)`` when fewer than two categories are left (nothing to tell
        apart).

    Raises:
        ValueError: the samples have different shapes, a count is negative, or a sample is
            empty.
    """
    from scipy import stats

    a = np.asarray(counts_a, dtype=np.float64).ravel()
    b = np.asarray(counts_b, dtype=np.float64).ravel()
    if a.shape != b.shape:
        raise ValueError(f"count samples need the same categories, got {a.size} and {b.size}")
    if (a < 0).any() or (b < 0).any() or a.sum() == 0 or b.sum() == 0:
        raise ValueError("counts must be non-negative and each sample non-empty")
    keep = (a + b) > 0
    if keep.sum() < 2:
        return 0.0, 1.0
    res = stats.chi2_contingency(np.stack([a[keep], b[keep]]), correction=False)
    return float(res.statistic), float(res.pvalue)


__all__ = [
    "CONFIDENCE",
    "bonferroni",
    "half_width",
    "homogeneity",
    "mean_ci",
    "paired",
    "two_proportions",
    "welch",
    "welch_p",
    "welch_summary",
]

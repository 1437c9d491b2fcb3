"""The keepaway experiment's statistics: means with 95 % intervals, Welch's t-tests with
Bonferroni's correction, and the spread over training seeds (:mod:`hitab.stats`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hitab import stats
from hitab.domains.keepaway.evaluation import Summary, summarise
from hitab.errors import HitabError
from hitab.experiments.keepaway.design import COMPARISONS, PUBLISHED_A, QUARTER, SPEEDS, TRAINED
from hitab.experiments.keepaway.run import Measured, MissingCellError, Result

Row = Summary
"""One cell summarised: episodes, mean possession and passes with 95 % half-widths, and the
share of episodes the takers ended (:class:`~hitab.domains.keepaway.evaluation.Summary`)."""


def row(m: Measured) -> Row:
    """A cell's summary (:func:`~hitab.domains.keepaway.evaluation.summarise`)."""
    if not len(m.episodes):
        raise HitabError(f"cell {m.cell.key} has no episodes")
    return summarise(m.episodes)


@dataclass(frozen=True)
class Test:
    """Welch's two-sided t-test of two treatments' possession times at one speed.

    Attributes:
        a: the first treatment's key.
        b: the second's.
        speed: the takers' speed.
        diff: mean of ``a`` minus mean of ``b``, seconds.
        t: the statistic.
        p: the p-value.
        p_bonferroni: ``p`` times the number of tests (at most 1).
    """

    a: str
    b: str
    speed: float
    diff: float
    t: float
    p: float
    p_bonferroni: float

    @property
    def significant(self) -> bool:
        """Whether the corrected p-value is below 1 - the confidence level."""
        return self.p_bonferroni < 1 - stats.CONFIDENCE

    @property
    def better(self) -> str:
        """The treatment with the longer mean possession."""
        return self.a if self.diff > 0 else self.b


def main_cell(result: Result, key: str, speed: float) -> Measured:
    """A treatment's cell of the main table: a decomposition's with the training seed."""
    if key in TRAINED:
        seed = result.settings["train_seed"]
        return result.cell("main", key, speed, variant=f"seed {seed}")
    return result.cell("main", key, speed)


def welch_tests(result: Result) -> list[Test]:
    """The comparisons of :data:`~hitab.experiments.keepaway.design.COMPARISONS` at every
    speed in the main table, Bonferroni-corrected over all of them (in a report of a run under
    way, those whose cells are both measured, corrected over all that are planned)."""
    m = len(COMPARISONS) * len(SPEEDS)
    out = []
    for speed in SPEEDS:
        for a, b in COMPARISONS:
            try:
                xa = main_cell(result, a, speed).episodes.seconds
                xb = main_cell(result, b, speed).episodes.seconds
            except MissingCellError:
                if not result.missing:
                    raise
                continue
            t, p = stats.welch(xa, xb)
            diff = float(np.mean(xa) - np.mean(xb))
            out.append(Test(a, b, speed, diff, t, p, stats.bonferroni(p, m)))
    return out


def against_published(result: Result) -> tuple[Row, float]:
    """Decomposition A at 1/4 speed beside line 1420: its row, and the two-sided p-value of a
    one-sample t-test that its mean possession is 14.6 s (the published interval's spread is
    unknown, so the published mean is taken as exact)."""
    from scipy import stats as sps

    m = main_cell(result, "A", QUARTER)
    x = m.episodes.seconds
    p = float(sps.ttest_1samp(x, PUBLISHED_A["seconds"]).pvalue) if np.std(x) > 0 else 0.0
    return row(m), p


@dataclass(frozen=True)
class Spread:
    """A treatment trained with several seeds, each measured at one speed.

    Attributes:
        seeds: the training seeds.
        means: each seed's mean possession time.
        mean: their mean.
        half_width: the 95 % half-width over seeds.
    """

    seeds: tuple[int, ...]
    means: tuple[float, ...]
    mean: float
    half_width: float


def spread(result: Result, decomposition: str, speed: float) -> Spread:
    """The seed spread of one decomposition at one speed in the main table."""
    cells = [
        m
        for m in result.group("main")
        if m.cell.treatment.key == decomposition and m.cell.speed == speed
    ]
    seeds = tuple(int(m.cell.variant.split()[-1]) for m in cells)
    means = tuple(float(np.mean(m.episodes.seconds)) for m in cells)
    mean, hw = stats.mean_ci(means)
    return Spread(seeds, means, mean, hw)


__all__ = [
    "Row",
    "Spread",
    "Test",
    "against_published",
    "main_cell",
    "row",
    "spread",
    "welch_tests",
]

"""The foraging experiments' statistics: mean curves with 95 % bands, and Welch's t-tests at
the final step with Bonferroni's correction over a set-up's comparisons."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hitab.errors import HitabError
from hitab.experiments import stats
from hitab.experiments.foraging.runs import RunResult
from hitab.experiments.foraging.setups import Setup


@dataclass(frozen=True)
class Arm:
    """The runs of one treatment, summarised.

    Attributes:
        name: the treatment.
        runs: number of runs.
        times: sample times, shape (n_times,).
        mean: mean boxes collected at each time.
        half_width: half width of the 95 % confidence interval of the mean at each time.
        finals: boxes collected by the last step, per run.
    """

    name: str
    runs: int
    times: list[int]
    mean: list[float]
    half_width: list[float]
    finals: list[int]

    @property
    def final_mean(self) -> float:
        """Mean boxes collected by the last step."""
        return float(np.mean(self.finals))

    @property
    def final_half_width(self) -> float:
        """Half width of its 95 % confidence interval."""
        return self.half_width[-1]


@dataclass(frozen=True)
class Test:
    """A two-tailed Welch t-test of two treatments at the final step.

    Attributes:
        a: the first treatment (the one expected to be better).
        b: the second.
        diff: mean of ``a`` minus mean of ``b``.
        t: the t statistic.
        p: the two-tailed p-value.
        p_bonferroni: ``p`` times the number of tests in the experiment (at most 1).
        significant: ``p_bonferroni < 0.05``.
    """

    a: str
    b: str
    diff: float
    t: float
    p: float
    p_bonferroni: float
    significant: bool


def summarise(setup: Setup, results: Sequence[RunResult]) -> tuple[list[Arm], list[Test]]:
    """Curves with confidence bands per treatment, and the setup's tests at the final step."""
    arms: list[Arm] = []
    for t in setup.treatments:
        rs = sorted((r for r in results if r.treatment == t.name), key=lambda r: r.run)
        if not rs:
            raise HitabError(f"no runs of treatment {t.name!r}")
        curves = np.array([r.collected for r in rs], dtype=np.float64)
        arms.append(
            Arm(
                t.name,
                len(rs),
                rs[0].times,
                curves.mean(axis=0).tolist(),
                stats.half_width(curves).tolist(),
                [r.final for r in rs],
            )
        )
    by_name = {a.name: a for a in arms}
    tests = []
    m = len(setup.comparisons)
    for a, b in setup.comparisons:
        xa = np.array(by_name[a].finals, dtype=np.float64)
        xb = np.array(by_name[b].finals, dtype=np.float64)
        t_stat, p = stats.welch(xa, xb)
        p_adj = stats.bonferroni(p, m)
        tests.append(
            Test(a, b, float(xa.mean() - xb.mean()), t_stat, p, p_adj, p_adj < 1 - stats.CONFIDENCE)
        )
    return arms, tests


__all__ = ["Arm", "Test", "summarise"]

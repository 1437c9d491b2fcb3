"""The foraging experiments' statistics: mean curves with 95 % bands, and Welch's t-tests at
the final step with Bonferroni's correction over a set-up's comparisons."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hitab import stats
from hitab.errors import HitabError
from hitab.experiments.foraging.runs import RunResult
from hitab.experiments.foraging.setups import SETUPS, Setup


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


def need_weighted(by_need: Mapping[str, float]) -> float:
    """Boxes weighted by their need, from boxes by need (``{"5": 90.5, "25": 7.1}``): a box
    for 25 counts 25, one for five 5, so the sum is the agent-loads delivered."""
    return float(sum(int(k) * v for k, v in by_need.items()))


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


def table_tests(rows: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str, int], dict[str, Any]]:
    """Every test of the rows that have raw p-values, Bonferroni-corrected across all of them.

    Returns:
        by (variant, setup, comparison index): ``diff``, ``p``, ``p_table`` (``p`` times the
        number of such tests, at most 1) and the ``verdict`` at that corrected p.
    """
    cells = [
        (r, i, t)
        for r in rows
        for i, t in enumerate(r["tests"])
        if isinstance(t, Mapping) and isinstance(t.get("p"), int | float)
    ]
    out: dict[tuple[str, str, int], dict[str, Any]] = {}
    for r, i, t in cells:
        claim = SETUPS[r["setup"]].claims[i]
        p_table = stats.bonferroni(float(t["p"]), len(cells))
        significant = p_table < 1 - stats.CONFIDENCE
        out[(str(r["variant"]), r["setup"], i)] = {
            "diff": float(t["diff"]),
            "p": float(t["p"]),
            "p_table": p_table,
            "verdict": claim.verdict(float(t["diff"]), significant),
        }
    return out


__all__ = ["Arm", "Test", "need_weighted", "summarise", "table_tests"]

"""Statistics of the trials: cell means, the significance marks, and the comparison with the
dissertation's numbers.

The marks follow the dissertation (line 1283): **bold** where an unlearning method is
significantly above the naive approach, underlined where one unlearning method is significantly
above the other, "all statistical tests at the 95% confidence level with the appropriate
Bonferroni correction". Which test it used there is not said; its other experiments use Welch's
two-sample t-tests with a Bonferroni correction (line 424) and two-tailed t-tests (line 1607), so
the default here is Welch's test (:data:`TESTS`), corrected over every test of the
dissertation's marks in the run (three per cell). The paired t-test, which the design allows
(every method sees the same splits), is the other choice.

What deleting adds on its own is tested the same way (:data:`~.design.DELETION`): each
unlearning method against the classifier learned from U+C+E, which has the corrective examples
and deletes nothing, at the same corrected level as the marks (so adding these tests changes no
mark of the dissertation's kinds; :func:`analyse` with ``n_tests`` makes the family larger).

The dissertation's bold marks are not in its text. What they would be is estimated by applying
the same test to its published means with the standard deviations measured here (and its 1000
repetitions): :func:`implied_verdicts`.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hitab import stats
from hitab.errors import HitabError
from hitab.experiments.unlearning.design import (
    COMPARISONS,
    DELETION,
    FAMILIES,
    METHODS,
    CellKey,
    Settings,
)
from hitab.experiments.unlearning.published import DISSERTATION
from hitab.experiments.unlearning.run import METRIC_RULES, Trial, rule_field
from hitab.learn.unlearning import Rule

LEVEL = 1.0 - stats.CONFIDENCE
"""Family-wise significance level before the Bonferroni correction."""

TESTS: dict[str, Callable[[NDArray[np.float64], NDArray[np.float64]], tuple[float, float]]] = {
    "welch": stats.welch,
    "paired": stats.paired,
}
"""``test`` option of :func:`analyse` -> the two-sided test (the first is the default)."""

CLOSE = 0.02
"""How close a naive cell must be to the dissertation's to count as reproduced. The standard
error of the difference of two 1000-repetition means of a K-NN naive cell is 0.002 to 0.010 in
the committed run, so 0.02 is two to ten of them, and a quarter of the dissertation's mean naive
loss in those cells (0.083): close enough that a different protocol would show."""

SHARE = 0.9
"""The share of K-NN naive cells that must be that close for the naive column to count as
reproduced: a few cells of 54 may sit beyond 0.02 by sampling noise and small untold details."""

READINGS = ("naive", "errant", "uce")
"""Accuracies compared with the dissertation's naive column: the run's naive classifier, the one
learned from U+E, and the one learned from U+C+E."""

Verdicts = dict[tuple[str, str], str]
"""Per comparison of :data:`~.design.COMPARISONS`: ``"better"`` / ``"worse"`` (the first method
significantly above / below the second) or ``"same"``."""


@dataclass(frozen=True)
class CellResult:
    """Statistics of one cell over the repetitions.

    Attributes:
        mean: mean accuracy per method key, plus ``"errant"`` (U+E) and ``"uce"`` (U+C+E) when
            the trials recorded them.
        sd: sample standard deviation of the accuracy, same keys.
        n: repetitions.
        p: two-sided p-value per comparison (before the correction).
        verdict: per comparison, after the Bonferroni correction.
        removed: mean examples deleted, per unlearning method.
        errors_removed: mean error examples deleted, per unlearning method.
        corrective_removed: mean corrective examples deleted again, per unlearning method.
        n_errors: error examples per repetition.
        fits: mean classifier fits per unlearning method.
    """

    mean: dict[str, float]
    sd: dict[str, float]
    n: int
    p: dict[tuple[str, str], float]
    verdict: Verdicts
    removed: dict[str, float]
    errors_removed: dict[str, float]
    corrective_removed: dict[str, float]
    n_errors: int
    fits: dict[str, float]


def verdict_at(p: float, diff: float, n_tests: int) -> str:
    """``"better"`` / ``"worse"`` when ``p`` passes the Bonferroni-corrected level for
    ``n_tests`` tests (by the sign of ``diff``), else ``"same"``."""
    if math.isnan(p) or diff == 0.0 or stats.bonferroni(p, n_tests) >= LEVEL:
        return "same"
    return "better" if diff > 0 else "worse"


def analyse(
    trials: Sequence[Trial], test: str = "welch", n_tests: int | None = None
) -> dict[CellKey, CellResult]:
    """Cell statistics with Bonferroni-corrected tests.

    Args:
        trials: the results of :func:`~.run.run_trials`.
        test: a key of :data:`TESTS`.
        n_tests: the number of tests the correction is for; default: three per cell present.

    Returns:
        ``{(omega, classifier, dataset, eta): CellResult}``.
    """
    if test not in TESTS:
        raise HitabError(f"unknown test {test!r}, expected one of: {', '.join(TESTS)}")
    groups: dict[CellKey, list[Trial]] = {}
    for t in trials:
        groups.setdefault((t.omega, t.classifier, t.dataset, t.eta), []).append(t)
    m = n_tests if n_tests is not None else max(1, len(COMPARISONS) * len(groups))
    out: dict[CellKey, CellResult] = {}
    for key, ts in groups.items():
        keys = list(METHODS) + [
            k for k in ("errant", "uce") if all(getattr(t, f"correct_{k}") >= 0 for t in ts)
        ]
        acc = {k: np.array([t.accuracy(k) for t in ts]) for k in keys}
        p: dict[tuple[str, str], float] = {}
        verdict: Verdicts = {}
        for a, b in COMPARISONS + (DELETION if "uce" in acc else ()):
            with warnings.catch_warnings():
                # scipy warns about nearly identical samples (cells where unlearning rarely
                # changes a prediction); the p-value is still what the test gives.
                warnings.simplefilter("ignore", RuntimeWarning)
                p[(a, b)] = TESTS[test](acc[a], acc[b])[1]
            verdict[(a, b)] = verdict_at(p[(a, b)], float(acc[a].mean() - acc[b].mean()), m)

        def mean_of(field: str, trials: list[Trial] = ts) -> dict[str, float]:
            return {
                u: float(np.mean([getattr(t, f"{field}_{u}") for t in trials]))
                for u in ("metric", "nonmetric")
            }

        out[key] = CellResult(
            mean={k: float(v.mean()) for k, v in acc.items()},
            sd={k: float(v.std(ddof=1)) if v.size > 1 else math.nan for k, v in acc.items()},
            n=len(ts),
            p=p,
            verdict=verdict,
            removed=mean_of("removed"),
            errors_removed=mean_of("errors_removed"),
            corrective_removed=mean_of("corrective_removed"),
            n_errors=ts[0].n_errors,
            fits=mean_of("fits"),
        )
    return out


@dataclass(frozen=True)
class Marks:
    """The marks of one cell, as the dissertation's tables print them.

    Attributes:
        bold: unlearning methods significantly above the naive approach.
        worse: unlearning methods significantly below it (printed in italics here; the
            dissertation has no such mark).
        underlined: the unlearning method significantly above the other, if any.
        above_uce: unlearning methods significantly above the U+C+E classifier (what deleting
            adds; empty when the trials did not record it).
        below_uce: unlearning methods significantly below it.
    """

    bold: frozenset[str]
    worse: frozenset[str]
    underlined: frozenset[str]
    above_uce: frozenset[str] = frozenset()
    below_uce: frozenset[str] = frozenset()


def marks(verdict: Verdicts) -> Marks:
    """The marks that follow from a cell's verdicts."""
    unlearning = ("metric", "nonmetric")
    order = verdict[("metric", "nonmetric")]
    return Marks(
        bold=frozenset(m for m in unlearning if verdict[(m, "naive")] == "better"),
        worse=frozenset(m for m in unlearning if verdict[(m, "naive")] == "worse"),
        underlined=frozenset(
            ("metric",) if order == "better" else ("nonmetric",) if order == "worse" else ()
        ),
        above_uce=frozenset(m for m in unlearning if verdict.get((m, "uce")) == "better"),
        below_uce=frozenset(m for m in unlearning if verdict.get((m, "uce")) == "worse"),
    )


def implied_verdicts(
    cells: dict[CellKey, CellResult], reps: int = 1000, n_tests: int | None = None
) -> dict[CellKey, Verdicts]:
    """The verdicts Welch's test gives the dissertation's means, with the spreads measured here.

    Args:
        cells: this run's cells (their standard deviations stand in for the dissertation's).
        reps: the dissertation's repetitions per cell (line 1269: 1000).
        n_tests: the number of tests corrected for; default: three per cell present.

    Returns:
        For each cell present in both, the verdict per comparison.
    """
    keys = [k for k in cells if k in DISSERTATION]
    m = n_tests if n_tests is not None else max(1, len(COMPARISONS) * len(cells))
    out: dict[CellKey, Verdicts] = {}
    for k in keys:
        theirs, sd = DISSERTATION[k].values, cells[k].sd
        verdict: Verdicts = {}
        for a, b in COMPARISONS:
            p = stats.welch_summary(theirs[a], sd[a], reps, theirs[b], sd[b], reps)[1]
            verdict[(a, b)] = verdict_at(p, theirs[a] - theirs[b], m)
        out[k] = verdict
    return out


Decision = tuple[CellKey, str]
"""One mark decision: a cell and ``"bold:metric"``, ``"bold:nonmetric"`` or ``"underline"``."""


def mark_states(ms: dict[CellKey, Marks], which: str) -> dict[Decision, str]:
    """Every mark decision of one kind in some cells, and its outcome.

    Args:
        ms: the cells' marks.
        which: ``"bold"``: per cell and unlearning method ``"bold"``, ``"worse"`` or ``""`` (no
            mark); ``"underline"``: per cell the underlined method or ``""``.
    """
    out: dict[Decision, str] = {}
    for k, m in ms.items():
        if which == "bold":
            for u in ("metric", "nonmetric"):
                out[(k, f"bold:{u}")] = "bold" if u in m.bold else "worse" if u in m.worse else ""
        else:
            out[(k, "underline")] = next(iter(m.underlined), "")
    return out


def mark_agreement(first: dict[Decision, str], second: dict[Decision, str]) -> dict[str, int]:
    """How two sets of mark decisions compare, over the decisions both have.

    Returns:
        ``{"decisions", "agree", "first only", "second only", "opposite"}``: the same outcome,
        a mark only the first (second) has, different marks.
    """
    keys = [k for k in first if k in second]
    return {
        "decisions": len(keys),
        "agree": sum(first[k] == second[k] for k in keys),
        "first only": sum(bool(first[k]) and not second[k] for k in keys),
        "second only": sum(bool(second[k]) and not first[k] for k in keys),
        "opposite": sum(bool(first[k]) and bool(second[k]) and first[k] != second[k] for k in keys),
    }


def printed_marks(keys: Sequence[CellKey]) -> dict[CellKey, Marks]:
    """The dissertation's printed marks (underlines only: its bold marks are not in its text)."""
    none: frozenset[str] = frozenset()
    return {k: Marks(none, none, DISSERTATION[k].underlined) for k in keys}


def family_counts(
    cells: dict[CellKey, CellResult],
) -> dict[str, dict[tuple[str, str], dict[str, int]]]:
    """Per family and comparison, how many cells were ``better`` / ``same`` / ``worse``."""
    out: dict[str, dict[tuple[str, str], dict[str, int]]] = {}
    for family, members in FAMILIES.items():
        sel = [c for k, c in cells.items() if k[1] in members]
        if not sel:
            continue
        out[family] = {
            comp: {v: sum(c.verdict[comp] == v for c in sel) for v in ("better", "same", "worse")}
            for comp in COMPARISONS
        }
    return out


def family_keys(cells: dict[CellKey, CellResult], family: str) -> list[CellKey]:
    """The cells of a family's classifiers that the dissertation also reports."""
    return [k for k in cells if k[1] in FAMILIES[family] and k in DISSERTATION]


def gain(cells: dict[CellKey, CellResult], keys: Sequence[CellKey], method: str) -> float:
    """Mean over ``keys`` of our ``method`` accuracy minus the naive one (NaN for no keys)."""
    if not keys:
        return math.nan
    return float(np.mean([cells[k].mean[method] - cells[k].mean["naive"] for k in keys]))


def their_gain(keys: Sequence[CellKey], method: str) -> float:
    """The same for the dissertation's numbers."""
    if not keys:
        return math.nan
    v = [DISSERTATION[k].values for k in keys]
    return float(np.mean([d[method] - d["naive"] for d in v]))


@dataclass(frozen=True)
class NaiveCell:
    """One cell's naive accuracy against the dissertation's.

    Attributes:
        key: the cell.
        ours: our mean accuracy of the reading compared.
        theirs: the dissertation's naive (U+C+E column) accuracy.
        z: ``(ours - theirs)`` over the standard error of a difference of two means of
            ``n`` repetitions each with our spread: beyond about 3 the gap is more than sampling
            noise.
    """

    key: CellKey
    ours: float
    theirs: float
    z: float

    @property
    def diff(self) -> float:
        """Ours minus theirs."""
        return self.ours - self.theirs


def naive_cells(
    cells: dict[CellKey, CellResult], reading: str = "naive", reps: int = 1000
) -> list[NaiveCell]:
    """Our ``reading`` (a key of :data:`READINGS`) against the dissertation's naive column.

    Args:
        cells: this run's cells.
        reading: which of our classifiers to compare.
        reps: the dissertation's repetitions (for its standard error, estimated with our spread).

    Returns:
        One entry per cell both have, empty when the trials did not record ``reading``.
    """
    out = []
    for k, c in cells.items():
        if k not in DISSERTATION or reading not in c.mean:
            continue
        se = math.hypot(c.sd[reading] / math.sqrt(c.n), c.sd[reading] / math.sqrt(reps))
        diff = c.mean[reading] - DISSERTATION[k].values["naive"]
        z = diff / se if se > 0 else (0.0 if diff == 0 else math.copysign(math.inf, diff))
        out.append(NaiveCell(k, c.mean[reading], DISSERTATION[k].values["naive"], z))
    return out


def rule_shares(trials: Sequence[Trial]) -> dict[str, dict[Rule, float]]:
    """Per classifier, the share of corrective examples metric unlearning decided by each rule."""
    totals: dict[str, NDArray[np.float64]] = {}
    for t in trials:
        row = np.array([getattr(t, rule_field(r)) for r in METRIC_RULES], dtype=np.float64)
        totals[t.classifier] = totals.get(t.classifier, np.zeros(len(METRIC_RULES))) + row
    return {
        clf: {r: float(v[i] / max(v.sum(), 1.0)) for i, r in enumerate(METRIC_RULES)}
        for clf, v in totals.items()
    }


def mean_candidates(trials: Sequence[Trial], classifier: str) -> float:
    """Mean size of the candidate sets metric unlearning gathered for ``classifier``."""
    sel = [t for t in trials if t.classifier == classifier]
    gathered = sum(t.gathered_metric for t in sel)
    return sum(t.candidates_metric for t in sel) / gathered if gathered else 0.0


@dataclass(frozen=True)
class OtherRun:
    """Another run of the experiment, reported beside the main one.

    Attributes:
        label: how the report names it, e.g. ``"literal"``.
        trials: its trials (same seed, possibly fewer repetitions or other settings).
        settings: its settings, when known (they say which noise reading it measured).
    """

    label: str
    trials: Sequence[Trial]
    settings: Settings | None = None


def trial_key(t: Trial) -> tuple[int, float, str, str, str]:
    """What pairs a trial with the same trial of another run."""
    return (t.rep, t.omega, t.classifier, t.dataset, t.eta)

"""Cross-validated accuracy of hitab's classifiers on Iris, Wine and Glass.

The dissertation's unlearning experiments (chapter 5) use these three UCI data sets with C4.5
(unpruned and with Pessimistic Error Pruning), 1-NN, 3-NN and an RBF SVM. This experiment checks
the classifiers themselves: stratified k-fold cross-validation (shuffled, seeded), every classifier
on the same folds, scikit-learn's CART tree as an outside reference, and a paired t-test of C4.5
against CART over the folds.

Run ``hitab experiment classifier-cv``: it writes ``classifier-cv.md`` (the tables) and
``classifier-cv.json`` (every fold's accuracy) to ``--out`` (default
``./hitab-results/classifier-cv``).
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from hitab import stats
from hitab.data import load_glass
from hitab.errors import HitabError
from hitab.learn import C45, KNN, SVM
from hitab.model.features import Column, Domain

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

DATASETS = ("iris", "wine", "glass")
"""Data sets the experiment knows, in report order."""


class _Model(Protocol):
    def predict(self, X: FloatArray) -> IntArray: ...


Fitter = Callable[[FloatArray, IntArray, list[Column]], _Model]
"""Fits one classifier on a training fold: ``fit(X, y, columns) -> model with predict``."""


def _cart(X: FloatArray, y: IntArray, columns: list[Column]) -> _Model:
    from sklearn.tree import DecisionTreeClassifier

    model: _Model = DecisionTreeClassifier(random_state=0).fit(X, y)
    return model


CLASSIFIERS: dict[str, Fitter] = {
    "C4.5": lambda X, y, cols: C45().fit(X, y, cols),
    "C4.5+PEP": lambda X, y, cols: C45(pruning="pep").fit(X, y, cols),
    "1-NN": lambda X, y, cols: KNN(k=1).fit(X, y, cols),
    "3-NN": lambda X, y, cols: KNN(k=3).fit(X, y, cols),
    "SVM": lambda X, y, cols: SVM().fit(X, y, cols),
    "CART": _cart,
}
"""Classifier name -> fitter; CART is scikit-learn's DecisionTreeClassifier (random_state=0)."""

PAIRED_TESTS = (("C4.5", "CART"), ("C4.5+PEP", "CART"))
"""Pairs compared with a paired t-test over folds."""


def load_dataset(name: str) -> tuple[FloatArray, IntArray, list[Column]]:
    """A data set with one continuous column per feature, bounded by its observed range.

    The bounds only scale features for K-NN and the SVM; they play the role of the declared
    ranges of a HiTAB feature, so they come from the whole data set, not from each fold.

    Args:
        name: ``"iris"``, ``"wine"`` or ``"glass"``.

    Returns:
        X of shape (n, d), y of shape (n,) and the d columns.
    """
    if name == "glass":
        X, y, names, _ = load_glass()
    elif name in ("iris", "wine"):
        from sklearn import datasets

        bunch = datasets.load_iris() if name == "iris" else datasets.load_wine()
        X = np.asarray(bunch.data, dtype=np.float64)
        y = np.asarray(bunch.target, dtype=np.intp)
        names = [str(f) for f in bunch.feature_names]
    else:
        raise HitabError(f"unknown data set {name!r}, expected one of: {', '.join(DATASETS)}")
    low, high = X.min(axis=0), X.max(axis=0)
    columns = [
        Column(n, Domain.continuous(float(lo), float(hi) if hi > lo else float(lo) + 1.0))
        for n, lo, hi in zip(names, low, high, strict=True)
    ]
    return X, y, columns


def cross_validate(
    seed: int = 0,
    folds: int = 10,
    datasets: Sequence[str] = DATASETS,
    classifiers: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Stratified k-fold accuracy of each classifier on each data set, on shared folds.

    Args:
        seed: seed of the fold shuffling (``StratifiedKFold(shuffle=True, random_state=seed)``).
        folds: number of folds.
        datasets: which data sets, from :data:`DATASETS`.
        classifiers: which classifiers, from :data:`CLASSIFIERS`; default all.

    Returns:
        ``{"seed", "folds", "classifiers", "datasets": {name: {"n", "n_features", "n_classes",
        "smallest_class", "results": {classifier: {"fold_accuracy", "mean", "ci95"}},
        "paired_t": [{"a", "b", "mean_difference", "t", "p"}]}}}``; JSON-able. ``ci95`` is the
        95% Student-t interval of the mean fold accuracy, clipped to [0, 1].
    """
    from sklearn.model_selection import StratifiedKFold

    if isinstance(folds, bool) or not isinstance(folds, int) or folds < 2:
        raise HitabError(f"folds must be an integer >= 2, got {folds!r}")
    names = list(CLASSIFIERS) if classifiers is None else list(classifiers)
    unknown = [n for n in names if n not in CLASSIFIERS]
    if unknown:
        raise HitabError(f"unknown classifiers {unknown}, expected some of: {list(CLASSIFIERS)}")
    report: dict[str, Any] = {"seed": seed, "folds": folds, "classifiers": names, "datasets": {}}
    for ds in datasets:
        X, y, columns = load_dataset(ds)
        splitter = StratifiedKFold(n_splits=folds, shuffle=True, random_state=seed)
        acc: dict[str, list[float]] = {n: [] for n in names}
        with warnings.catch_warnings():
            # A class smaller than the number of folds (Glass's 9 "Tabl" fragments with 10 folds)
            # is expected; the report notes it instead.
            warnings.filterwarnings("ignore", "The least populated class", UserWarning)
            try:
                splits = list(splitter.split(X, y))
            except ValueError as e:  # more folds than examples of every class
                raise HitabError(f"cannot make {folds} folds of {ds}: {e}") from None
        for train, test in splits:
            for n in names:
                model = CLASSIFIERS[n](X[train], y[train], columns)
                acc[n].append(float(np.mean(model.predict(X[test]) == y[test])))
        results = {}
        for n in names:
            mean, half = stats.mean_ci(acc[n])
            # An accuracy interval lies in [0, 1]; a single fold has no interval.
            half = 0.0 if math.isnan(half) else half
            low, high = max(mean - half, 0.0), min(mean + half, 1.0)
            results[n] = {"fold_accuracy": acc[n], "mean": mean, "ci95": [low, high]}
        paired = []
        for a, b in PAIRED_TESTS:
            if a in acc and b in acc:
                diff = np.asarray(acc[a]) - np.asarray(acc[b])
                t_stat, p = stats.paired(acc[a], acc[b])
                if diff.mean() < 0:
                    t_stat = -abs(t_stat)  # stats.paired gives +inf for any constant difference
                paired.append(
                    {"a": a, "b": b, "mean_difference": float(diff.mean()), "t": t_stat, "p": p}
                )
        smallest = int(np.bincount(y).min())
        report["datasets"][ds] = {
            "smallest_class": smallest,
            "n": int(X.shape[0]),
            "n_features": int(X.shape[1]),
            "n_classes": int(np.unique(y).size),
            "results": results,
            "paired_t": paired,
        }
    return report


def to_markdown(results: dict[str, Any]) -> str:
    """The report of :func:`cross_validate` as two Markdown tables (accuracy, paired tests)."""
    names: list[str] = results["classifiers"]
    k = results["folds"]
    lines = [
        f"Mean accuracy over {k}-fold stratified cross-validation (seed {results['seed']}), "
        "with 95% t confidence intervals.",
        "",
        "| Data set | " + " | ".join(names) + " |",
        "|---" * (len(names) + 1) + "|",
    ]
    for ds, r in results["datasets"].items():
        cells = []
        for n in names:
            res = r["results"][n]
            low, high = res["ci95"]
            cells.append(f"{res['mean']:.3f} [{low:.3f}, {high:.3f}]")
        label = f"{ds} (n={r['n']}, d={r['n_features']}, {r['n_classes']} classes)"
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    small = [
        f"{ds} ({r['smallest_class']})"
        for ds, r in results["datasets"].items()
        if r["smallest_class"] < k
    ]
    if small:
        lines += [
            "",
            f"Smallest class has fewer examples than folds in: {', '.join(small)}; some test "
            "folds hold no example of it.",
        ]
    tests = [(ds, t) for ds, r in results["datasets"].items() for t in r["paired_t"]]
    if tests:
        lines += [
            "",
            f"Paired t-tests over the {k} folds (difference = first minus second).",
            "",
            "| Data set | Comparison | Mean difference | t | p |",
            "|---|---|---|---|---|",
        ]
        for ds, t in tests:
            lines.append(
                f"| {ds} | {t['a']} vs {t['b']} | {t['mean_difference']:+.3f} | {t['t']:.2f} | "
                f"{t['p']:.3f} |"
            )
    return "\n".join(lines)


def write_report(results: dict[str, Any], out: Path, command: str = "") -> list[Path]:
    """Write ``classifier-cv.md`` and ``classifier-cv.json`` to ``out``.

    Args:
        results: what :func:`cross_validate` returned.
        out: the folder (created if needed).
        command: the command line that made them, named at the top of the report.

    Returns:
        The files written.
    """
    out.mkdir(parents=True, exist_ok=True)
    report, data = out / "classifier-cv.md", out / "classifier-cv.json"
    head = f"Command: `{command}`\n\n" if command else ""
    report.write_text(head + to_markdown(results) + "\n", encoding="utf-8")
    data.write_text(json.dumps({"command": command, **results}, indent=2) + "\n", encoding="utf-8")
    return [report, data]

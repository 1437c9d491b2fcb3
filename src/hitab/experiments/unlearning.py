"""The unlearning experiment of dissertation section 5.3 (Tables 5.1 to 5.3).

Each repetition, for each data set (Iris, Glass, Wine) and sparsity ``omega`` (100%, 50%, 25%),
shuffles the data, keeps the first ``omega`` of it and splits that into *unchanged* data ``U``
(70%), *corrective* data ``C`` (20%) and *test* data (10%). For each noise degree ``eta`` (1/5,
1/20, 1/100) the *error* examples ``E`` are copies of ``C`` with Gaussian noise of variance
``eta * (max - min)`` added to every feature (``max`` and ``min`` are the feature's bounds, here its
range over the whole data set) and a label drawn uniformly from the wrong ones. Five classifiers
(1-NN, 3-NN, C4.5 unpruned, C4.5 with Pessimistic Error Pruning, an RBF SVM) are scored on the test
data when learned from:

- ``U+C``: the perfect data (an upper bound);
- ``U+C+E`` (naive): the error examples left in, the corrective ones simply added;
- *metric*: ``U+E`` unlearned with ``C`` by metric unlearning (Algorithm 2);
- *non-metric*: the same with non-metric unlearning (Algorithm 3).

All classifiers and methods in a repetition see the same split and the same error examples, so the
comparisons are paired: each cell is tested with a paired t-test over the repetitions (the
repetition-to-repetition spread of split difficulty is much larger than the differences between
methods, and pairing removes it; a Welch test would ignore the pairing and lose that power). Three
comparisons per cell (metric vs naive, non-metric vs naive, metric vs non-metric) are made at the
95% level with a Bonferroni correction over every comparison in the experiment.

Choices the dissertation leaves open: the sizes are rounded half up (:func:`split_sizes`); the
feature bounds are each feature's range over the whole data set; the SVM is C = 1 with
``gamma = 0.5`` ("an exponent of 0.5") on features scaled by those bounds; C4.5 is unpruned or
pruned by PEP with ``min_samples_leaf = 1``. Unlearning rebuilds its classifier only after a
corrective example deleted something (``refit="on-removal"``, see :mod:`hitab.learn.unlearning`):
rebuilding after every corrective example needs about seven times the CPU time, more than the
30-minute budget of the full run on two cores; ``--refit each`` runs it that way, and the report
can set such a run beside this one (``--compare``). When unlearning deleted nothing, its result
is the naive classifier (same examples, same order) and is not fitted again.

Randomness: repetition ``r`` of data set ``d`` draws its split from
``default_rng([seed, r, d, omega_index])`` and its error examples from
``default_rng([seed, r, d, omega_index, eta_index])``, so the results do not depend on the number
of workers or on which data sets and classifiers are selected.

Run ``hitab experiment unlearning --reps 1000`` (or ``python -m hitab.experiments.unlearning``);
it writes ``unlearning.md`` (the report), ``unlearning.csv.gz`` (one row per repetition and cell)
and ``unlearning.json`` (the command, wall time and machine) to ``--out`` (default
``docs/results``); ``--report-only`` rewrites the report from those two files without rerunning.
"""

from __future__ import annotations

import argparse
import copy
import csv
import dataclasses
import functools
import gzip
import io
import itertools
import json
import math
import os
import platform
import sys
import time
import warnings
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.experiments.classifier_cv import load_dataset
from hitab.learn import C45, KNN, SVM
from hitab.learn.base import TransitionClassifier
from hitab.learn.c45 import pessimistic_prune
from hitab.learn.unlearning import (
    REFITS,
    Rule,
    UnlearningOutcome,
    metric_unlearn,
    nonmetric_unlearn,
)
from hitab.model.features import Column, Domain

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

DATASETS = ("iris", "glass", "wine")
"""Data sets, in the dissertation's row order."""

DATASET_TITLES = {"iris": "Iris", "glass": "Glass", "wine": "Wine"}

ETAS: dict[str, float] = {"1/5": 1 / 5, "1/20": 1 / 20, "1/100": 1 / 100}
"""Noise degree label -> eta, in the dissertation's column order."""

OMEGAS = (1.0, 0.5, 0.25)
"""Sparsity: the fraction of each data set used (Tables 5.1, 5.2, 5.3)."""

SVM_GAMMA = 0.5
"""The RBF exponent of the dissertation's SVM ("a radial basis function kernel with an exponent of
0.5"); C is libsvm's default 1."""

CLASSIFIERS: dict[str, Callable[[], TransitionClassifier]] = {
    "1-NN": lambda: KNN(k=1),
    "3-NN": lambda: KNN(k=3),
    "C4.5": lambda: C45(),
    "C4.5+PEP": lambda: C45(pruning="pep"),
    "SVM": lambda: SVM(C=1.0, kernel="rbf", gamma=SVM_GAMMA),
}
"""Classifier name -> factory, in the dissertation's block order."""

CLASSIFIER_TITLES = {
    "1-NN": "1-NN",
    "3-NN": "3-NN",
    "C4.5": "Decision Tree (Unpruned)",
    "C4.5+PEP": "Decision Tree (Pruned)",
    "SVM": "Support Vector Machine",
}

FAMILIES: dict[str, tuple[str, ...]] = {
    "K-NN": ("1-NN", "3-NN"),
    "Decision trees": ("C4.5", "C4.5+PEP"),
    "SVM": ("SVM",),
}
"""Classifier families for the summary counts."""

METHODS = ("uc", "naive", "metric", "nonmetric")
"""Column keys: U+C, U+C+E (naive), metric and non-metric unlearning."""

METHOD_TITLES = {"uc": "U+C", "naive": "U+C+E", "metric": "Metric", "nonmetric": "Non-Metric"}

COMPARISONS = (("metric", "naive"), ("nonmetric", "naive"), ("metric", "nonmetric"))
"""The paired tests made in every cell."""

NOISES = ("variance", "std")
"""How ``eta * (max - min)`` sets the noise: as its variance (the dissertation) or its deviation."""

LEVEL = 0.05
"""Family-wise significance level (95% confidence) before the Bonferroni correction."""

_DISSERTATION_TEXT = """
omega 100%
1-NN     Iris  .9553  .9131  .9307  .9255  .9553  .8002  .8901  .8601  .9553  .7519  .9461  .8490
1-NN     Glass .6921  .6707  .6810  .6822  .6921  .6441  .6816  .6705  .6921  .5653  .6887  .6421
1-NN     Wine  .9533  .9370  .9464  .9442  .9533  .7998  .9506u .8722  .9533  .7566  .9520  .8488
3-NN     Iris  .9537  .9409  .9468  .9492  .9537  .8887  .9361  .9295  .9537  .8539  .9370  .9331
3-NN     Glass .7008  .6734  .6895  .6980  .7008  .6615  .6927  .6971  .7008  .6193  .6866  .6828
3-NN     Wine  .9615  .9524  .9607  .9594  .9615  .8895  .9511  .9472  .9615  .8548  .9462  .9408
C4.5     Iris  .9459  .8705  .8915  .8877  .9459  .8029  .8497  .8535  .9459  .8014  .8765  .8616
C4.5     Glass .6701  .6379  .6577  .6572  .6701  .6355  .6544  .6514  .6701  .6306  .6591  .6492
C4.5     Wine  .9332  .8321  .8638  .8636  .9332  .7375  .8103  .7956  .9332  .7206  .8365u .8079
C4.5+PEP Iris  .9427  .9135  .9213  .9226  .9427  .8761  .9081  .9094  .9427  .8799  .9250  .9213
C4.5+PEP Glass .6711  .6330  .6520  .6529  .6711  .6274  .6460  .6426  .6711  .6301  .6501  .6496
C4.5+PEP Wine  .9340  .8591  .8811  .8846  .9340  .8185  .8749  .8715  .9340  .8093  .8892  .8844
SVM      Iris  .9102  .3886  .4280  .9070  .9102  .7389  .8649  .8705  .9102  .7374  .8695  .8668
SVM      Glass .3346  .3311  .3163  .3393  .3346  .3329  .3313  .3284  .3346  .3249  .3259  .3350
SVM      Wine  .9329  .3906  .3991  .9350  .9329  .6400  .8828  .8861  .9329  .6544  .8834  .8867
omega 50%
1-NN     Iris  .9471  .8982  .9176  .9194  .9471  .7839  .8969u .8534  .9471  .7458  .9445u .8430
1-NN     Glass .6532  .6257  .6437  .6502  .6532  .5911  .6345  .6346  .6532  .5383  .6543u .6004
1-NN     Wine  .9471  .9190  .9351  .9343  .9471  .7871  .9482u .8724  .9471  .7556  .9462u .8546
3-NN     Iris  .9533  .9356  .9470  .9474  .9533  .8744  .9323  .9304  .9533  .8435  .9313  .9280
3-NN     Glass .6418  .6177  .6374  .6412  .6418  .6052  .6412  .6338  .6418  .5721  .6358  .6236
3-NN     Wine  .9514  .9437  .9509  .9465  .9514  .8814  .9377  .9343  .9514  .8530  .9373  .9305
C4.5     Iris  .9396  .8531  .8776  .8765  .9396  .7714  .8404  .8337  .9396  .7681  .8591  .8370
C4.5     Glass .6241  .5875  .6075  .6003  .6241  .5756  .5966  .5988  .6241  .5695  .6034  .5938
C4.5     Wine  .8896  .8036  .8420  .8348  .8896  .7275  .7987u .7769  .8896  .7045  .8191u .7810
C4.5+PEP Iris  .9421  .9024  .9175  .9145  .9421  .8634  .9096  .9058  .9421  .8512  .9190  .9204
C4.5+PEP Glass .6311  .5905  .6094  .6093  .6311  .5777  .6009  .6040  .6311  .5634  .5987  .6006
C4.5+PEP Wine  .8873  .8324  .8621  .8543  .8873  .7906  .8480  .8446  .8873  .7722  .8483  .8514
SVM      Iris  .6733  .5751  .6700  .6733  .6733  .5235  .6350  .6401  .6733  .5321  .6424  .6304
SVM      Glass .3411  .3000  .2833  .3431  .3411  .3056  .3611  .3333  .3411  .3372  .3330  .3280
SVM      Wine  .4557  .3865  .4505  .4973  .4557  .3923  .4462  .4209  .4557  .3873  .4273  .4106
omega 25%
1-NN     Iris  .9336  .8792  .9134  .9052  .9336  .7882  .9072  .8438  .9336  .7256  .9318  .8294
1-NN     Glass .6038  .5892  .6097  .5977  .6038  .5442  .5945  .5997  .6038  .5040  .6092  .5650
1-NN     Wine  .9345  .9045  .9227  .9222  .9345  .7735  .9407u .8548  .9345  .7382  .9293  .8393
3-NN     Iris  .9378  .9202  .9354  .9314  .9378  .8474  .9174  .9238  .9378  .8328  .9182  .9232
3-NN     Glass .5897  .5755  .5950  .5927  .5897  .5577  .5953  .5953  .5897  .5172  .5772  .5768
3-NN     Wine  .9465  .9273  .9330  .9417  .9465  .8560  .9240  .9270  .9465  .8462  .9228  .9203
C4.5     Iris  .9350  .8410  .8758  .8602  .9350  .7552  .8354  .8180  .9350  .7296  .8392  .8250
C4.5     Glass .5947  .5177  .5400  .5662  .5947  .5083  .5483  .5302  .5947  .4865  .5360  .5297
C4.5     Wine  .8503  .7687  .8068  .8025  .8503  .6875  .7755  .7565  .8503  .6845  .7900u .7578
C4.5+PEP Iris  .9326  .8700  .9016  .8958  .9326  .8064  .8790  .8838  .9326  .8144  .9040  .8972
C4.5+PEP Glass .5637  .5268  .5552  .5548  .5637  .5182  .5488  .5488  .5637  .5013  .5438  .5440
C4.5+PEP Wine  .8415  .7880  .8215  .8248  .8415  .7292  .8043  .7958  .8415  .7362  .8140  .8087
SVM      Iris  .4682  .3853  .4389  .4556  .4682  .3772  .4124  .4220  .4682  .3750  .4164  .4226
SVM      Glass .3422  .3375  .3403  .3447  .3422  .4500  .4000  .3278  .3422  .3366  .3399  .3397
SVM      Wine  .3905  .3618  .3776  .3968  .3905  .3945  .3923  .3888  .3905  .3832  .3904  .3823
"""
"""Tables 5.1-5.3 as printed (leading zeros dropped), one row per classifier and data set: for
each eta (1/5, 1/20, 1/100) the U+C, U+C+E, Metric and Non-Metric accuracies. A trailing ``u``
marks an underlined number (metric and non-metric significantly different). The dissertation's
bold marks (significant against the naive approach) did not survive in the text this was
transcribed from."""


@dataclass(frozen=True)
class PublishedCell:
    """One cell of the dissertation's tables.

    Attributes:
        values: accuracy per method key of :data:`METHODS`.
        underlined: the methods whose number is underlined.
    """

    values: dict[str, float]
    underlined: frozenset[str]


CellKey = tuple[float, str, str, str]
"""``(omega, classifier, dataset, eta label)``."""


def _parse_dissertation(text: str) -> dict[CellKey, PublishedCell]:
    cells: dict[CellKey, PublishedCell] = {}
    omega = math.nan
    for line in text.strip().splitlines():
        parts = line.split()
        if parts[0] == "omega":
            omega = float(parts[1].rstrip("%")) / 100.0
            continue
        clf, ds, numbers = parts[0], parts[1].lower(), parts[2:]
        for k, eta in enumerate(ETAS):
            vals = numbers[4 * k : 4 * k + 4]
            cells[(omega, clf, ds, eta)] = PublishedCell(
                values={m: float(v.rstrip("u")) for m, v in zip(METHODS, vals, strict=True)},
                underlined=frozenset(m for m, v in zip(METHODS, vals, strict=True) if v[-1] == "u"),
            )
    return cells


DISSERTATION: dict[CellKey, PublishedCell] = _parse_dissertation(_DISSERTATION_TEXT)
"""The dissertation's Tables 5.1-5.3 by ``(omega, classifier, dataset, eta)``."""


@dataclass(frozen=True)
class Settings:
    """What to run.

    Args:
        reps: repetitions.
        seed: base seed.
        datasets: from :data:`DATASETS`.
        classifiers: from :data:`CLASSIFIERS`.
        omegas: from :data:`OMEGAS`.
        etas: labels from :data:`ETAS`.
        refit: unlearning rebuild schedule, ``"on-removal"`` or ``"each"``
            (see :mod:`hitab.learn.unlearning`).
        noise: ``"variance"`` (noise variance ``eta * (max - min)``, the dissertation's wording) or
            ``"std"`` (that value as the standard deviation).
    """

    reps: int = 1000
    seed: int = 0
    datasets: tuple[str, ...] = DATASETS
    classifiers: tuple[str, ...] = tuple(CLASSIFIERS)
    omegas: tuple[float, ...] = OMEGAS
    etas: tuple[str, ...] = tuple(ETAS)
    refit: str = "on-removal"
    noise: str = "variance"

    def __post_init__(self) -> None:
        if isinstance(self.reps, bool) or not isinstance(self.reps, int) or self.reps < 1:
            raise HitabError(f"reps must be an integer >= 1, got {self.reps!r}")
        for name, chosen, known in (
            ("data sets", self.datasets, DATASETS),
            ("classifiers", self.classifiers, tuple(CLASSIFIERS)),
            ("omegas", self.omegas, OMEGAS),
            ("etas", self.etas, tuple(ETAS)),
        ):
            bad = [c for c in chosen if c not in known]
            if bad or not chosen:
                raise HitabError(
                    f"unknown or no {name}: got {list(chosen)}, expected some of: {list(known)}"
                )
        if self.refit not in REFITS:
            raise HitabError(f"unknown refit {self.refit!r}, expected one of: {', '.join(REFITS)}")
        if self.noise not in NOISES:
            raise HitabError(f"unknown noise {self.noise!r}, expected one of: {', '.join(NOISES)}")


@dataclass(frozen=True)
class Trial:
    """One repetition of one cell: test-set results of the four methods.

    Accuracies are ``correct_* / n_test``. ``removed_*`` counts the examples of ``G = U + E``
    unlearning deleted, ``errors_removed_*`` how many of them were error examples (there are
    ``n_errors``), ``corrective_removed_*`` how many corrective examples were deleted by later
    ones, and ``fits_*`` the classifiers fitted. ``metric_<rule>`` counts the corrective
    examples metric unlearning decided by each :class:`~hitab.learn.unlearning.Rule`, and
    ``gathered_metric`` / ``candidates_metric`` the corrective examples that gathered candidates
    and the candidates they gathered in total. ``correct_errant`` is the test result of the
    errant classifier learned from ``U + E`` before unlearning (-1 in files written before it
    was recorded).
    """

    rep: int
    dataset: str
    omega: float
    eta: str
    classifier: str
    n_test: int
    n_errors: int
    correct_uc: int
    correct_naive: int
    correct_metric: int
    correct_nonmetric: int
    removed_metric: int
    errors_removed_metric: int
    removed_nonmetric: int
    errors_removed_nonmetric: int
    corrective_removed_metric: int
    corrective_removed_nonmetric: int
    fits_metric: int
    fits_nonmetric: int
    metric_correct: int
    metric_no_candidates: int
    metric_lone_similar: int
    metric_lone_dissimilar: int
    metric_outside_group: int
    metric_second_lone_dissimilar: int
    metric_second_lone_similar: int
    metric_outside_second: int
    metric_inside_second: int
    gathered_metric: int
    candidates_metric: int
    correct_errant: int = -1

    def accuracy(self, method: str) -> float:
        """Test accuracy of ``method`` (a key of :data:`METHODS`)."""
        correct: int = getattr(self, f"correct_{method}")
        return correct / self.n_test


METRIC_RULES = (
    Rule.CORRECT,
    Rule.NO_CANDIDATES,
    Rule.LONE_SIMILAR,
    Rule.LONE_DISSIMILAR,
    Rule.OUTSIDE_GROUP,
    Rule.SECOND_LONE_DISSIMILAR,
    Rule.SECOND_LONE_SIMILAR,
    Rule.OUTSIDE_SECOND,
    Rule.INSIDE_SECOND,
)
"""The rules metric unlearning can apply, in :class:`Trial` field order."""


def _rule_field(rule: Rule) -> str:
    return "metric_" + rule.value.replace("-", "_")


FIELDS = tuple(f.name for f in dataclasses.fields(Trial))
"""CSV column names."""


@functools.cache
def _data(name: str) -> tuple[FloatArray, IntArray, tuple[Column, ...]]:
    X, y, columns = load_dataset(name)
    return X, y, tuple(columns)


def _round(x: float) -> int:
    return math.floor(x + 0.5)


def split_sizes(n_total: int, omega: float) -> tuple[int, int, int]:
    """Sizes of the unchanged, corrective and test sets for a data set of ``n_total`` examples.

    ``n = round(omega * n_total)`` examples are used; the test set has ``round(0.1 n)`` (at least
    1), the corrective set ``round(0.2 n)`` (at least 1), the unchanged set the rest (halves round
    up).
    """
    n = _round(omega * n_total)
    n_test = max(1, _round(0.1 * n))
    n_corr = max(1, _round(0.2 * n))
    n_unch = n - n_test - n_corr
    if n_unch < 1:
        raise HitabError(f"omega {omega} leaves no unchanged examples out of {n_total}")
    return n_unch, n_corr, n_test


def make_errors(
    X: FloatArray,
    y: IntArray,
    low: FloatArray,
    high: FloatArray,
    eta: float,
    n_classes: int,
    rng: np.random.Generator,
    noise: str = "variance",
) -> tuple[FloatArray, IntArray]:
    """Error examples: copies with Gaussian noise on every feature and a random wrong label.

    Args:
        X: array of shape (n, d), the corrective examples.
        y: array of shape (n,), their labels in ``0 .. n_classes - 1``.
        low: array of shape (d,), each feature's minimum legal value.
        high: array of shape (d,), its maximum.
        eta: noise degree.
        n_classes: number of classes (a wrong label is drawn uniformly from the others).
        rng: the random stream (normals are drawn first, then labels).
        noise: ``"variance"``: the noise of feature ``j`` has variance ``eta * (high_j - low_j)``;
            ``"std"``: that is its standard deviation.

    Returns:
        ``(X_e, y_e)`` of the same shapes.
    """
    if noise not in NOISES:
        raise HitabError(f"unknown noise {noise!r}, expected one of: {', '.join(NOISES)}")
    if n_classes < 2:
        raise HitabError(f"need at least 2 classes for a wrong label, got {n_classes}")
    scale = eta * (np.asarray(high, dtype=np.float64) - np.asarray(low, dtype=np.float64))
    sd = np.sqrt(scale) if noise == "variance" else scale
    X_e = X + rng.normal(0.0, 1.0, size=X.shape) * sd
    y_e = (y + rng.integers(1, n_classes, size=y.shape[0])) % n_classes
    return X_e, y_e.astype(np.intp)


def fit_models(
    names: Sequence[str], X: FloatArray, y: IntArray, columns: Sequence[Column]
) -> dict[str, TransitionClassifier]:
    """Fit the named classifiers of :data:`CLASSIFIERS` on one data set.

    C4.5 with Pessimistic Error Pruning is the unpruned tree, pruned; when both are asked for,
    the tree is grown once and the pruned one derived from it (the same tree ``fit`` would give,
    at half the cost).
    """
    out: dict[str, TransitionClassifier] = {}
    for name in names:
        unpruned = out.get("C4.5")
        if name == "C4.5+PEP" and isinstance(unpruned, C45):
            pruned = copy.copy(unpruned)
            pruned.pruning = "pep"
            pruned._set_tree(pessimistic_prune(unpruned.tree_))
            out[name] = pruned
        else:
            out[name] = CLASSIFIERS[name]().fit(X, y, columns)
    return out


def _accuracy_count(clf: TransitionClassifier | None, X: FloatArray, y: IntArray) -> int:
    if clf is None:
        return 0
    return int(np.count_nonzero(clf.predict(X) == y))


def run_task(settings: Settings, rep: int, dataset: str) -> list[Trial]:
    """Every cell of one repetition for one data set (the unit of parallel work).

    Args:
        settings: what to run.
        rep: repetition number (selects the random streams).
        dataset: the data set.

    Returns:
        One :class:`Trial` per (omega, eta, classifier) in settings order.
    """
    X, y, cols = _data(dataset)
    columns = list(cols)
    low = np.array([c.domain.low for c in columns], dtype=np.float64)
    high = np.array([c.domain.high for c in columns], dtype=np.float64)
    n_classes = int(y.max()) + 1
    d_index = DATASETS.index(dataset)
    trials: list[Trial] = []
    for omega in settings.omegas:
        o_index = OMEGAS.index(omega)
        rng = np.random.default_rng([settings.seed, rep, d_index, o_index])
        n_unch, n_corr, n_test = split_sizes(y.size, omega)
        order = rng.permutation(y.size)
        test = order[:n_test]
        corr = order[n_test : n_test + n_corr]
        unch = order[n_test + n_corr : n_test + n_corr + n_unch]
        X_test, y_test = X[test], y[test]
        X_c, y_c = X[corr], y[corr]
        X_uc = np.concatenate([X[unch], X_c])
        y_uc = np.concatenate([y[unch], y_c])
        uc = {
            name: _accuracy_count(clf, X_test, y_test)
            for name, clf in fit_models(settings.classifiers, X_uc, y_uc, columns).items()
        }
        for eta_label in settings.etas:
            e_index = tuple(ETAS).index(eta_label)
            noise_rng = np.random.default_rng([settings.seed, rep, d_index, o_index, e_index])
            X_e, y_e = make_errors(
                X_c, y_c, low, high, ETAS[eta_label], n_classes, noise_rng, settings.noise
            )
            X_g = np.concatenate([X[unch], X_e])
            y_g = np.concatenate([y[unch], y_e])
            X_all = np.concatenate([X_g, X_c])
            y_all = np.concatenate([y_g, y_c])
            naives = fit_models(settings.classifiers, X_all, y_all, columns)
            # C, the errant classifier learned from G = U + E, is shared by both methods.
            errants = fit_models(settings.classifiers, X_g, y_g, columns)
            for name in settings.classifiers:
                factory = CLASSIFIERS[name]
                naive = _accuracy_count(naives[name], X_test, y_test)
                errant = errants[name]
                results: dict[str, tuple[int, int, int, int, int]] = {}
                rules: dict[str, int] = {}
                for method, unlearn in (
                    ("metric", metric_unlearn),
                    ("nonmetric", nonmetric_unlearn),
                ):
                    out: UnlearningOutcome = unlearn(
                        factory,
                        X_g,
                        y_g,
                        columns,
                        X_c,
                        y_c,
                        classifier=errant,
                        preview=True,
                        refit=settings.refit,
                    )
                    fits = out.n_fits
                    if out.removed.size == 0 and out.removed_corrective.size == 0:
                        # Nothing deleted: the final training set is the naive one, in the same
                        # order, so the refit would be the naive classifier.
                        correct = naive
                    else:
                        clf = factory().fit(out.X, out.y, columns)
                        correct = _accuracy_count(clf, X_test, y_test)
                        fits += 1
                    errors = int(np.count_nonzero(out.removed >= n_unch))
                    if method == "metric":
                        seen = [step.rule for step in out.steps]
                        rules = {_rule_field(r): seen.count(r) for r in METRIC_RULES}
                        sizes = [step.candidates.size for step in out.steps]
                        rules["gathered_metric"] = sum(1 for n in sizes if n)
                        rules["candidates_metric"] = int(sum(sizes))
                    results[method] = (
                        correct,
                        int(out.removed.size),
                        errors,
                        int(out.removed_corrective.size),
                        fits,
                    )
                trials.append(
                    Trial(
                        rep=rep,
                        dataset=dataset,
                        omega=omega,
                        eta=eta_label,
                        classifier=name,
                        n_test=n_test,
                        n_errors=n_corr,
                        correct_uc=uc[name],
                        correct_naive=naive,
                        correct_metric=results["metric"][0],
                        correct_nonmetric=results["nonmetric"][0],
                        removed_metric=results["metric"][1],
                        errors_removed_metric=results["metric"][2],
                        removed_nonmetric=results["nonmetric"][1],
                        errors_removed_nonmetric=results["nonmetric"][2],
                        corrective_removed_metric=results["metric"][3],
                        corrective_removed_nonmetric=results["nonmetric"][3],
                        fits_metric=results["metric"][4],
                        fits_nonmetric=results["nonmetric"][4],
                        **rules,
                        correct_errant=_accuracy_count(errant, X_test, y_test),
                    )
                )
    return trials


def _task(args: tuple[Settings, int, str]) -> tuple[int, str, list[Trial]]:
    settings, rep, dataset = args
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # sklearn convergence chatter on degenerate SVM folds
        return rep, dataset, run_task(settings, rep, dataset)


def run_trials(settings: Settings, workers: int = 1, progress: bool = False) -> list[Trial]:
    """Run every repetition, in parallel when ``workers > 1``.

    Args:
        settings: what to run.
        workers: worker processes (1: run in this process).
        progress: show a progress bar on stderr.

    Returns:
        Trials ordered by repetition, data set, omega, eta and classifier (the same whatever
        ``workers`` is).
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise HitabError(f"workers must be an integer >= 1, got {workers!r}")
    tasks = [(settings, r, d) for r in range(settings.reps) for d in settings.datasets]
    done: dict[tuple[int, str], list[Trial]] = {}
    with _Progress(progress, len(tasks)) as advance:
        if workers == 1:
            for t in tasks:
                rep, ds, trials = _task(t)
                done[(rep, ds)] = trials
                advance()
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(_task, t) for t in tasks]
                for fut in as_completed(futures):
                    rep, ds, trials = fut.result()
                    done[(rep, ds)] = trials
                    advance()
    return [t for r in range(settings.reps) for d in settings.datasets for t in done[(r, d)]]


class _Progress:
    """A rich progress bar as a context manager yielding ``advance()`` (a no-op when disabled)."""

    def __init__(self, enabled: bool, total: int) -> None:
        self.enabled = enabled
        self.total = total
        self._bar: Any = None

    def __enter__(self) -> Callable[[], None]:
        if not self.enabled:
            return lambda: None
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(
            TextColumn("unlearning"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            console=Console(stderr=True),
        )
        self._bar.start()
        task = self._bar.add_task("run", total=self.total)
        bar = self._bar
        return lambda: bar.advance(task)

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()


@dataclass(frozen=True)
class CellResult:
    """Statistics of one cell over the repetitions.

    Attributes:
        mean: mean accuracy per method key.
        p: two-sided paired t-test p-value per comparison of :data:`COMPARISONS`.
        verdict: per comparison, ``"better"`` / ``"worse"`` (the first method significantly
            above / below the second after the Bonferroni correction) or ``"same"``.
        removed: mean examples deleted, per unlearning method.
        errors_removed: mean error examples deleted, per unlearning method.
        corrective_removed: mean corrective examples deleted again, per unlearning method.
        n_errors: error examples per repetition.
        fits: mean classifier fits per unlearning method.
        errant: mean accuracy of the classifier learned from U+E (before any corrective example
            is added), or None when not recorded.
    """

    mean: dict[str, float]
    p: dict[tuple[str, str], float]
    verdict: dict[tuple[str, str], str]
    removed: dict[str, float]
    errors_removed: dict[str, float]
    corrective_removed: dict[str, float]
    n_errors: int
    fits: dict[str, float]
    errant: float | None = None


def paired_p(a: FloatArray, b: FloatArray) -> float:
    """Two-sided paired t-test p-value of ``a`` against ``b`` (1 when all differences are 0).

    Constant non-zero differences give p = 0 (the t statistic is infinite).
    """
    from scipy import stats

    diff = np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)
    if diff.size < 2 or np.all(diff == diff[0]):
        return 1.0 if diff.size == 0 or diff[0] == 0.0 or diff.size < 2 else 0.0
    return float(stats.ttest_rel(a, b).pvalue)


def analyse(trials: Sequence[Trial]) -> dict[CellKey, CellResult]:
    """Cell statistics with Bonferroni-corrected paired t-tests.

    The correction divides :data:`LEVEL` by the number of tests: three per cell present.

    Returns:
        ``{(omega, classifier, dataset, eta): CellResult}``.
    """
    groups: dict[CellKey, list[Trial]] = {}
    for t in trials:
        groups.setdefault((t.omega, t.classifier, t.dataset, t.eta), []).append(t)
    threshold = LEVEL / max(1, len(COMPARISONS) * len(groups))
    out: dict[CellKey, CellResult] = {}
    for key, ts in groups.items():
        acc = {m: np.array([t.accuracy(m) for t in ts]) for m in METHODS}
        p: dict[tuple[str, str], float] = {}
        verdict: dict[tuple[str, str], str] = {}
        for a, b in COMPARISONS:
            p[(a, b)] = paired_p(acc[a], acc[b])
            diff = float(acc[a].mean() - acc[b].mean())
            if p[(a, b)] < threshold and diff != 0.0:
                verdict[(a, b)] = "better" if diff > 0 else "worse"
            else:
                verdict[(a, b)] = "same"
        unl = ("metric", "nonmetric")
        out[key] = CellResult(
            mean={m: float(acc[m].mean()) for m in METHODS},
            p=p,
            verdict=verdict,
            removed={m: float(np.mean([getattr(t, f"removed_{m}") for t in ts])) for m in unl},
            errors_removed={
                m: float(np.mean([getattr(t, f"errors_removed_{m}") for t in ts])) for m in unl
            },
            corrective_removed={
                m: float(np.mean([getattr(t, f"corrective_removed_{m}") for t in ts])) for m in unl
            },
            n_errors=ts[0].n_errors,
            fits={m: float(np.mean([getattr(t, f"fits_{m}") for t in ts])) for m in unl},
            errant=(
                float(np.mean([t.correct_errant / t.n_test for t in ts]))
                if all(t.correct_errant >= 0 for t in ts)
                else None
            ),
        )
    return out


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


def svm_scaling_check(seed: int = 0, folds: int = 10) -> dict[str, dict[str, float]]:
    """10-fold accuracy of the experiment's SVM with and without scaling features by their bounds.

    "Unscaled" gives the SVM columns bounded by [0, 1], so that its encoding leaves the raw
    measurements as they are: the same RBF exponent then sees very different distances.

    Returns:
        ``{dataset: {"scaled", "unscaled", "scaled_gamma_scale", "majority"}}``: the last but one
        with scikit-learn's ``gamma="scale"`` instead of 0.5; majority: the most frequent class's
        share, what a constant prediction scores.
    """
    from sklearn.model_selection import StratifiedKFold

    out: dict[str, dict[str, float]] = {}
    for ds in DATASETS:
        X, y, cols = _data(ds)
        raw = [Column(c.name, Domain.continuous(0.0, 1.0)) for c in cols]
        splitter = StratifiedKFold(n_splits=folds, shuffle=True, random_state=seed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            splits = list(splitter.split(X, y))
        acc: dict[str, list[float]] = {"scaled": [], "unscaled": [], "scaled_gamma_scale": []}
        for train, test in splits:
            for key, columns, gamma in (
                ("scaled", list(cols), SVM_GAMMA),
                ("unscaled", raw, SVM_GAMMA),
                ("scaled_gamma_scale", list(cols), "scale"),
            ):
                clf = SVM(C=1.0, kernel="rbf", gamma=gamma).fit(X[train], y[train], columns)
                acc[key].append(float(np.mean(clf.predict(X[test]) == y[test])))
        out[ds] = {k: float(np.mean(v)) for k, v in acc.items()}
        out[ds]["majority"] = float(np.bincount(y).max() / y.size)
    return out


def _fmt(x: float) -> str:
    return f"{x:.4f}"


def _mark(text: str, bold: bool = False, italic: bool = False, underline: bool = False) -> str:
    if underline:
        text = f"<u>{text}</u>"
    if bold:
        text = f"**{text}**"
    if italic:
        text = f"*{text}*"
    return text


@dataclass(frozen=True)
class OtherRun:
    """Another run of the experiment, reported beside the main one.

    Attributes:
        label: how the report names it, e.g. ``"refit=each"``.
        trials: its trials (same seed, possibly fewer repetitions or other settings).
    """

    label: str
    trials: Sequence[Trial]


def to_markdown(
    trials: Sequence[Trial],
    settings: Settings,
    meta: dict[str, Any],
    svm_check: dict[str, dict[str, float]] | None = None,
    others: Sequence[OtherRun] = (),
) -> str:
    """The report: the summary counts, Tables 5.1-5.3 with the dissertation's numbers beside
    ours, the comparison with the dissertation, what was removed, the SVM scaling check, other
    runs, and the discussion.

    Args:
        trials: the results of :func:`run_trials`.
        settings: what was run.
        meta: ``command``, ``seconds`` (wall time), ``workers``, ``machine`` and optionally
            ``load`` (load averages before and after).
        svm_check: the result of :func:`svm_scaling_check`, if run.
        others: other runs to compare with (e.g. ``refit="each"``, or the other noise reading).
    """
    cells = analyse(trials)
    n_tests = len(COMPARISONS) * len(cells)
    counts = family_counts(cells)
    seconds = float(meta.get("seconds", math.nan))
    lines: list[str] = [
        "# Unlearning: reproduction of Tables 5.1 to 5.3",
        "",
        "Generated by `hitab.experiments.unlearning` (dissertation section 5.3; the algorithms are "
        "in `hitab.learn.unlearning`, the user guide is [docs/unlearning.md](../unlearning.md)).",
        "",
        f"- Command: `{meta.get('command', '')}`",
        f"- Wall time: {seconds:.0f} s ({seconds / 60:.1f} min), {meta.get('workers', '?')} "
        f"worker process(es), {meta.get('machine', '?')}"
        + (f"; load average {meta['load']}" if meta.get("load") else ""),
        f"- Repetitions: {settings.reps}, seed {settings.seed}; unlearning rebuild schedule "
        f"`refit={settings.refit}`; noise "
        + ("variance η·(max − min)" if settings.noise == "variance" else "deviation η·(max − min)"),
        f"- Significance: two-sided paired t-tests over the repetitions at 95% with a Bonferroni "
        f"correction over all {n_tests} tests (3 per cell): p < {LEVEL / n_tests:.2g}",
        "",
    ]
    lines += _setup_section(settings)
    lines += _counts_section(counts, cells)
    for omega in settings.omegas:
        lines += [
            "",
            f"## Table 5.{OMEGAS.index(omega) + 1}: ω = {_omega_title(omega)}",
            "",
            "Each cell: our mean test accuracy, the dissertation's in parentheses. Ours: "
            "**bold** = significantly better than U+C+E, *italic* = significantly worse, "
            "<u>underlined</u> = significantly better than the other unlearning method. "
            "Dissertation: <u>underlined</u> as printed (its bold marks did not survive in the "
            "text the numbers were transcribed from).",
            "",
        ]
        lines += _table(omega, cells, settings)
    lines += _agreement_section(cells)
    lines += _removal_section(cells, settings)
    lines += _rules_section(trials)
    if svm_check is not None:
        lines += _svm_section(svm_check)
    for other in others:
        lines += _other_run_section(trials, other)
    lines += discussion(cells, counts, settings, svm_check, others, trials)
    return "\n".join(lines) + "\n"


def _setup_section(settings: Settings) -> list[str]:
    rows = []
    for ds in settings.datasets:
        n = _data(ds)[1].size
        sizes = [split_sizes(n, om) for om in settings.omegas]
        text = "; ".join(
            f"ω={_omega_title(om)}: {u}/{c}/{t}"
            for om, (u, c, t) in zip(settings.omegas, sizes, strict=True)
        )
        rows.append(f"- {DATASET_TITLES[ds]} ({n} examples), unchanged/corrective/test: {text}")
    return [
        "## Setup",
        "",
        "Per repetition and data set: shuffle, keep ω of the data, split it 70/20/10 into "
        "unchanged (U), corrective (C) and test data; the error examples E are C with Gaussian "
        "noise on every feature and a random wrong label (new noise for each η; the same split "
        "for every η, classifier and method). U+C is the perfect data set, U+C+E the naive one "
        "(the error examples left in, the corrective ones added), and metric and non-metric "
        "unlearning start from a classifier learned from U+E and process C one example at a "
        "time. Classifiers: 1-NN and 3-NN, C4.5 unpruned and with Pessimistic Error Pruning, and "
        f"an SVM with an RBF kernel (γ = {SVM_GAMMA}, C = 1); K-NN and the SVM scale features to "
        "[0, 1] by their bounds, which are each feature's range over the whole data set. "
        "Unlearning parameters are the dissertation's: γ = 0.5, β = 0.5 (cosine similarity), "
        "α = 0.9, μ = 2, τ = 2.",
        "",
        *rows,
        "",
    ]


_VERDICT_WORDS = {
    ("metric", "naive"): "Metric vs U+C+E",
    ("nonmetric", "naive"): "Non-metric vs U+C+E",
    ("metric", "nonmetric"): "Metric vs non-metric",
}


def _counts_section(
    counts: dict[str, dict[tuple[str, str], dict[str, int]]], cells: dict[CellKey, CellResult]
) -> list[str]:
    lines = [
        "## Summary: significant differences per classifier family",
        "",
        "Cells (data set × η × ω for each classifier of the family) where the first method is "
        "significantly better than the second, not significantly different (same), or "
        "significantly worse.",
        "",
        "| Family | Comparison | Better | Same | Worse | Cells |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for family, per in counts.items():
        for comp, c in per.items():
            total = sum(c.values())
            lines.append(
                f"| {family} | {_VERDICT_WORDS[comp]} | {c['better']} | {c['same']} | "
                f"{c['worse']} | {total} |"
            )
    lines += ["", "Per classifier, better/same/worse than U+C+E:", ""]
    for clf in CLASSIFIERS:
        sel = [c for k, c in cells.items() if k[1] == clf]
        if not sel:
            continue
        parts = []
        for comp in COMPARISONS[:2]:
            v = [sum(c.verdict[comp] == w for c in sel) for w in ("better", "same", "worse")]
            parts.append("/".join(str(x) for x in v))
        lines.append(f"- {clf}: metric {parts[0]}; non-metric {parts[1]}")
    return lines


def _table(omega: float, cells: dict[CellKey, CellResult], settings: Settings) -> list[str]:
    etas = settings.etas
    head = ["Data set"] + [f"{METHOD_TITLES[m]} η={e}" for e in etas for m in METHODS]
    lines = ["| " + " | ".join(head) + " |", "|---" + "|---:" * (len(head) - 1) + "|"]
    for clf in settings.classifiers:
        lines.append(f"| *{CLASSIFIER_TITLES[clf]}* |" + " |" * (len(head) - 1))
        for ds in settings.datasets:
            row = [DATASET_TITLES[ds]]
            for eta in etas:
                key = (omega, clf, ds, eta)
                c = cells.get(key)
                pub = DISSERTATION.get(key)
                for m in METHODS:
                    ours = "—"
                    if c is not None:
                        ours = _fmt(c.mean[m])
                        if m in ("metric", "nonmetric"):
                            v = c.verdict[(m, "naive")]
                            vs = c.verdict[("metric", "nonmetric")]
                            top = vs == ("better" if m == "metric" else "worse")
                            ours = _mark(ours, v == "better", v == "worse", top)
                    theirs = "—"
                    if pub is not None:
                        theirs = _mark(_fmt(pub.values[m]), underline=m in pub.underlined)
                    row.append(f"{ours} ({theirs})")
            lines.append("| " + " | ".join(row) + " |")
    return lines


def _omega_title(omega: float) -> str:
    return f"{round(omega * 100)}%"


def _family_keys(cells: dict[CellKey, CellResult], family: str) -> list[CellKey]:
    return [k for k in cells if k[1] in FAMILIES[family]]


def _gain(cells: dict[CellKey, CellResult], keys: Sequence[CellKey], method: str) -> float:
    """Mean over ``keys`` of our ``method`` accuracy minus U+C+E's."""
    return float(np.mean([cells[k].mean[method] - cells[k].mean["naive"] for k in keys]))


def _their_gain(keys: Sequence[CellKey], method: str) -> float:
    """The same for the dissertation's numbers."""
    v = [DISSERTATION[k].values for k in keys]
    return float(np.mean([d[method] - d["naive"] for d in v]))


def _agreement_section(cells: dict[CellKey, CellResult]) -> list[str]:
    lines = [
        "",
        "## Ours against the dissertation's numbers",
        "",
        "Mean over the cells of a family: the loss of U+C+E against U+C (the damage the error "
        "examples do), and the gain of each unlearning method over U+C+E, ours / the "
        "dissertation's; then the mean difference ours − dissertation of U+C.",
        "",
        "| Family | Naive loss | Metric gain | Non-metric gain | U+C: ours − theirs |",
        "|---|---:|---:|---:|---:|",
    ]
    for family in FAMILIES:
        keys = [k for k in _family_keys(cells, family) if k in DISSERTATION]
        if not keys:
            continue
        loss = _gain(cells, keys, "uc")
        their_loss = _their_gain(keys, "uc")
        uc = float(np.mean([cells[k].mean["uc"] - DISSERTATION[k].values["uc"] for k in keys]))
        lines.append(
            f"| {family} | {loss:.4f} / {their_loss:.4f} | "
            f"{_gain(cells, keys, 'metric'):+.4f} / {_their_gain(keys, 'metric'):+.4f} | "
            f"{_gain(cells, keys, 'nonmetric'):+.4f} / {_their_gain(keys, 'nonmetric'):+.4f} | "
            f"{uc:+.4f} |"
        )
    lines += [
        "",
        "By noise degree η and by sparsity ω (K-NN and decision trees together): naive loss and "
        "metric gain, ours / the dissertation's.",
        "",
        "| Slice | Naive loss | Metric gain | Non-metric gain |",
        "|---|---:|---:|---:|",
    ]
    tree_knn = [k for k in cells if k[1] not in FAMILIES["SVM"] and k in DISSERTATION]
    slices: list[tuple[str, list[CellKey]]] = [
        (f"η = {e}", [k for k in tree_knn if k[3] == e]) for e in ETAS
    ] + [(f"ω = {_omega_title(o)}", [k for k in tree_knn if k[0] == o]) for o in OMEGAS]
    for title, keys in slices:
        if not keys:
            continue
        lines.append(
            f"| {title} | {_gain(cells, keys, 'uc'):.4f} / {_their_gain(keys, 'uc'):.4f} | "
            f"{_gain(cells, keys, 'metric'):+.4f} / {_their_gain(keys, 'metric'):+.4f} | "
            f"{_gain(cells, keys, 'nonmetric'):+.4f} / {_their_gain(keys, 'nonmetric'):+.4f} |"
        )
    with_errant = [k for k in tree_knn if cells[k].errant is not None]
    if with_errant:
        lines += [
            "",
            "The dissertation's U+C+E beside ours and beside our U+E (the errant classifier, "
            "learned before any corrective example is added), K-NN and decision trees, mean "
            "accuracy per η:",
            "",
            "| η | Dissertation U+C+E | Our U+C+E | Our U+E |",
            "|---|---:|---:|---:|",
        ]
        for e in ETAS:
            keys = [k for k in with_errant if k[3] == e]
            if keys:
                lines.append(
                    f"| {e} | {np.mean([DISSERTATION[k].values['naive'] for k in keys]):.4f} | "
                    f"{np.mean([cells[k].mean['naive'] for k in keys]):.4f} | "
                    f"{np.mean([cells[k].errant or 0.0 for k in keys]):.4f} |"
                )
    return lines


def _removal_section(cells: dict[CellKey, CellResult], settings: Settings) -> list[str]:
    lines = [
        "",
        "## What unlearning removed",
        "",
        "Mean per run over the cells of a classifier and ω: error examples present, examples "
        "deleted, the share of the error examples deleted (recall), the share of deletions that "
        "were error examples (precision), corrective examples deleted again by later ones, and "
        "the classifier fits unlearning needed besides the initial one.",
        "",
        "| Classifier | ω | Errors | Metric: deleted | recall | precision | C deleted | fits "
        "| Non-metric: deleted | recall | precision | C deleted | fits |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for clf in settings.classifiers:
        for om in settings.omegas:
            sel = [c for k, c in cells.items() if k[1] == clf and k[0] == om]
            if not sel:
                continue
            n_err = float(np.mean([c.n_errors for c in sel]))
            row = [clf, _omega_title(om), f"{n_err:.1f}"]
            for m in ("metric", "nonmetric"):
                rem = float(np.mean([c.removed[m] for c in sel]))
                err = float(np.mean([c.errors_removed[m] for c in sel]))
                corr = float(np.mean([c.corrective_removed[m] for c in sel]))
                fits = float(np.mean([c.fits[m] for c in sel]))
                prec = f"{err / rem:.2f}" if rem > 0 else "—"
                row += [f"{rem:.2f}", f"{err / n_err:.3f}", prec, f"{corr:.2f}", f"{fits:.1f}"]
            lines.append("| " + " | ".join(row) + " |")
    return lines


def rule_shares(trials: Sequence[Trial]) -> dict[str, dict[Rule, float]]:
    """Per classifier, the share of corrective examples metric unlearning decided by each rule."""
    totals: dict[str, NDArray[np.float64]] = {}
    for t in trials:
        row = np.array([getattr(t, _rule_field(r)) for r in METRIC_RULES], dtype=np.float64)
        totals[t.classifier] = totals.get(t.classifier, np.zeros(len(METRIC_RULES))) + row
    return {
        clf: {r: float(v[i] / max(v.sum(), 1.0)) for i, r in enumerate(METRIC_RULES)}
        for clf, v in totals.items()
    }


_RULE_TITLES = {
    Rule.CORRECT: "correct already",
    Rule.NO_CANDIDATES: "no candidate",
    Rule.LONE_SIMILAR: "lone, similar: deleted",
    Rule.LONE_DISSIMILAR: "lone, dissimilar",
    Rule.OUTSIDE_GROUP: "outside H: group kept",
    Rule.SECOND_LONE_DISSIMILAR: "H' lone, dissimilar: deleted",
    Rule.SECOND_LONE_SIMILAR: "H' lone, similar",
    Rule.OUTSIDE_SECOND: "outside H': deleted",
    Rule.INSIDE_SECOND: "inside H'",
}


def _rules_section(trials: Sequence[Trial]) -> list[str]:
    shares = rule_shares(trials)
    head = ["Classifier"] + [_RULE_TITLES[r] for r in METRIC_RULES]
    lines = [
        "",
        "## Which branch of Algorithm 2 decided",
        "",
        "Share of the corrective examples metric unlearning decided by each branch, over all "
        "cells of a classifier, and the mean size of a candidate set |M|.",
        "",
        "| " + " | ".join(head) + " | mean \\|M\\| |",
        "|---" + "|---:" * len(head) + "|",
    ]
    for clf in CLASSIFIERS:
        if clf in shares:
            row = [clf] + [f"{shares[clf][r]:.3f}" for r in METRIC_RULES]
            row.append(f"{mean_candidates(trials, clf):.1f}")
            lines.append("| " + " | ".join(row) + " |")
    return lines


def mean_candidates(trials: Sequence[Trial], classifier: str) -> float:
    """Mean size of the candidate sets metric unlearning gathered for ``classifier``."""
    sel = [t for t in trials if t.classifier == classifier]
    gathered = sum(t.gathered_metric for t in sel)
    return sum(t.candidates_metric for t in sel) / gathered if gathered else 0.0


def _svm_section(check: dict[str, dict[str, float]]) -> list[str]:
    lines = [
        "",
        "## The SVM with and without feature scaling",
        "",
        f"10-fold cross-validated accuracy on the full data sets of the experiment's SVM (RBF, "
        f"γ = {SVM_GAMMA}, C = 1) with features scaled to [0, 1] by their bounds (as in the "
        "experiment) and on the raw measurements, the scaled SVM with scikit-learn's "
        "γ = 1/(n_features · Var(X)) ('scale') instead, and the majority-class rate (what "
        "predicting a single class scores).",
        "",
        "| Data set | Scaled, γ = 0.5 | Unscaled, γ = 0.5 | Scaled, γ = scale | Majority class |",
        "|---|---:|---:|---:|---:|",
    ]
    for ds, r in check.items():
        lines.append(
            f"| {DATASET_TITLES[ds]} | {r['scaled']:.4f} | {r['unscaled']:.4f} | "
            f"{r['scaled_gamma_scale']:.4f} | {r['majority']:.4f} |"
        )
    return lines


def _trial_key(t: Trial) -> tuple[int, float, str, str, str]:
    return (t.rep, t.omega, t.classifier, t.dataset, t.eta)


def _other_run_section(trials: Sequence[Trial], other: OtherRun) -> list[str]:
    mine = {_trial_key(t): t for t in trials}
    pairs = [(mine[_trial_key(t)], t) for t in other.trials if _trial_key(t) in mine]
    if not pairs:
        return []
    reps = len({t.rep for t in other.trials})
    cells = analyse(other.trials)
    counts = family_counts(cells)
    same_data = all(a.correct_naive == b.correct_naive for a, b in pairs)
    lines = [
        "",
        f"## Other run: {other.label}",
        "",
        f"The same seed, {reps} repetitions (significance over those repetitions, Bonferroni over "
        f"its {len(COMPARISONS) * len(cells)} tests).",
        "",
        "| Family | Comparison | Better | Same | Worse | Naive loss | Gain |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for family, per in counts.items():
        keys = _family_keys(cells, family)
        for comp, c in per.items():
            if comp[1] != "naive":
                continue
            lines.append(
                f"| {family} | {_VERDICT_WORDS[comp]} | {c['better']} | {c['same']} | "
                f"{c['worse']} | {_gain(cells, keys, 'uc'):.4f} | "
                f"{_gain(cells, keys, comp[0]):+.4f} |"
            )
    if same_data:
        lines += [
            "",
            "Its splits and error examples are those of the main run (its U+C+E results are "
            f"identical), so its {len(pairs)} trials pair with the main run's:",
            "",
        ]
        for m in ("metric", "nonmetric"):
            d = np.array([b.accuracy(m) - a.accuracy(m) for a, b in pairs])
            lines.append(
                f"- {METHOD_TITLES[m]}: mean accuracy there − here {d.mean():+.4f}; the same "
                f"test accuracy in {float(np.mean(d == 0.0)):.1%} of trials"
            )
    return lines


def _share(n: int, total: int) -> str:
    return f"{n} of {total}"


def discussion(
    cells: dict[CellKey, CellResult],
    counts: dict[str, dict[tuple[str, str], dict[str, int]]],
    settings: Settings,
    svm_check: dict[str, dict[str, float]] | None,
    others: Sequence[OtherRun] = (),
    trials: Sequence[Trial] = (),
) -> list[str]:
    """The discussion section, written from the measured numbers.

    Sentences that depend on the outcome are chosen from the numbers (which way a difference
    goes, whether a majority holds), so a rerun with other settings stays truthful.
    """
    out = ["", "## Discussion", ""]
    full = set(settings.datasets) == set(DATASETS) and set(settings.omegas) == set(OMEGAS)
    # 1. The headline: per family, how often unlearning wins.
    for family in ("K-NN", "Decision trees"):
        if family not in counts:
            continue
        c_m = counts[family][("metric", "naive")]
        c_n = counts[family][("nonmetric", "naive")]
        total = sum(c_m.values())
        keys = [k for k in _family_keys(cells, family) if k in DISSERTATION]
        their_up = sum(
            DISSERTATION[k].values["metric"] > DISSERTATION[k].values["naive"] for k in keys
        )
        ours_up = sum(cells[k].mean["metric"] > cells[k].mean["naive"] for k in keys)
        majority = "most" if c_m["better"] > total / 2 else "a minority"
        if c_m["better"] > total / 2:
            verdict = "Most cells favour unlearning, as in the dissertation."
        else:
            verdict = (
                "Only a minority of cells separate from the naive approach, even with "
                f"{settings.reps} paired repetitions"
                + (
                    ", though the means lean the dissertation's way in most cells."
                    if ours_up > len(keys) / 2
                    else "."
                )
            )
        hurt = (
            " Unlearning almost never makes things significantly worse."
            if c_m["worse"] <= total // 10
            else " Unlike in the dissertation, it is significantly worse in many cells."
        )
        out.append(
            f"**{family}.** Metric unlearning is significantly better than the naive U+C+E in "
            f"{_share(c_m['better'], total)} cells ({majority}), not significantly different in "
            f"{c_m['same']} and worse in {c_m['worse']}; non-metric unlearning is better in "
            f"{c_n['better']}, the same in {c_n['same']} and worse in {c_n['worse']}. Our metric "
            f"mean is above the naive mean in {_share(ours_up, len(keys))} cells, the "
            f"dissertation's in {_share(their_up, len(keys))}. {verdict}{hurt}"
        )
        out.append("")
    if "SVM" in counts:
        c_m = counts["SVM"][("metric", "naive")]
        c_n = counts["SVM"][("nonmetric", "naive")]
        out += [
            f"**SVM.** Metric unlearning is better than naive in {c_m['better']}, the same in "
            f"{c_m['same']} and worse in {c_m['worse']} of {sum(c_m.values())} cells; non-metric "
            f"in {c_n['better']} / {c_n['same']} / {c_n['worse']} (see below).",
            "",
        ]
    if not full:
        out += ["(A partial run: the comparison with the dissertation below covers its cells.)", ""]
    tree_knn = [k for k in cells if k[1] not in FAMILIES["SVM"] and k in DISSERTATION]
    if tree_knn:
        uc_diff = [abs(cells[k].mean["uc"] - DISSERTATION[k].values["uc"]) for k in tree_knn]
        loss, their_loss = _gain(cells, tree_knn, "uc"), _their_gain(tree_knn, "uc")
        out += [
            "**Where we agree.** On clean data (U+C) our K-NN and C4.5 match the dissertation's "
            f"accuracies closely: the mean absolute difference over {len(tree_knn)} cells is "
            f"{float(np.mean(uc_diff)):.4f} (largest {max(uc_diff):.4f}), so the classifiers and "
            "the data sets are comparable. "
            + _ordering_sentence(cells, counts)
            + " "
            + _trend_sentence(cells, tree_knn),
            "",
            "**Where we differ: the damage the error examples do.** The naive approach loses "
            f"{loss:.4f} accuracy on average against U+C in our K-NN and tree cells, the "
            f"dissertation's {their_loss:.4f}; so there is much less for unlearning to recover "
            f"(our mean metric gain {_gain(cells, tree_knn, 'metric'):+.4f}, the dissertation's "
            f"{_their_gain(tree_knn, 'metric'):+.4f}). "
            + _noise_scale_sentence(cells, settings)
            + _errant_sentence(cells, tree_knn)
            + _noise_run_sentence(others, trials),
            "",
        ]
        out += _nonmetric_paragraph(cells, tree_knn, trials)
    out += _svm_paragraph(cells, svm_check, trials)
    out += _refit_paragraph(others, trials, settings)
    out += [
        "**Caveats.** The dissertation does not give its split rounding, its feature bounds, the "
        "details of its SVM, or whether the classifier is rebuilt after every corrective example "
        "(its prose says so; the indentation of Algorithms 2 and 3 is lost); the choices made here "
        "are listed in the docstrings of `hitab.learn.unlearning` and "
        "`hitab.experiments.unlearning`. Its bold marks (significance against the naive "
        "approach) did not survive in the text the numbers were transcribed from, so only its "
        "underlines can be compared with ours.",
    ]
    return out


def _ordering_sentence(
    cells: dict[CellKey, CellResult], counts: dict[str, dict[tuple[str, str], dict[str, int]]]
) -> str:
    m_hi = sum(c[("metric", "nonmetric")]["better"] for f, c in counts.items() if f != "SVM")
    n_hi = sum(c[("metric", "nonmetric")]["worse"] for f, c in counts.items() if f != "SVM")
    theirs = [k for k, p in DISSERTATION.items() if "metric" in p.underlined]
    ours_on_theirs = sum(
        1 for k in theirs if k in cells and cells[k].verdict[("metric", "nonmetric")] == "better"
    )
    return (
        f"Metric unlearning beats non-metric significantly in {m_hi} K-NN and tree cells and loses "
        f"in {n_hi}; the dissertation underlines {len(theirs)} cells, all for metric unlearning, "
        f"and {ours_on_theirs} of those are significant for metric here too"
        + (
            " (the same ordering: metric unlearning ahead)."
            if m_hi > n_hi
            else " (no ordering shows)."
            if m_hi == n_hi
            else " (here the ordering is reversed)."
        )
    )


def _trend_sentence(cells: dict[CellKey, CellResult], keys: Sequence[CellKey]) -> str:
    by_eta = {e: [k for k in keys if k[3] == e] for e in ETAS}
    ours = {e: _gain(cells, ks, "metric") for e, ks in by_eta.items() if ks}
    theirs = {e: _their_gain(ks, "metric") for e, ks in by_eta.items() if ks}
    if len(ours) < 2:
        return ""
    best_ours = max(ours, key=lambda e: ours[e])
    best_theirs = max(theirs, key=lambda e: theirs[e])
    text = ", ".join(f"η = {e}: {ours[e]:+.4f} / {theirs[e]:+.4f}" for e in ours)
    same = "as in the dissertation" if best_ours == best_theirs else "unlike the dissertation"
    values = [ours[e] for e in ours]
    grows = all(a < b for a, b in itertools.pairwise(values))
    return (
        "The metric gain "
        + ("grows as the noise shrinks" if grows else "depends on the noise")
        + f" (ours / theirs: {text}) and is largest at η = {best_ours}, {same}: error examples "
        "close to their corrective twin are the ones the similarity test catches."
    )


def _noise_run_sentence(others: Sequence[OtherRun], trials: Sequence[Trial]) -> str:
    for other in others:
        if "std" not in other.label and "deviation" not in other.label:
            continue
        cells = analyse(other.trials)
        keys = [k for k in cells if k[1] not in FAMILIES["SVM"] and k in DISSERTATION]
        if not keys:
            continue
        counts = family_counts(cells)
        better = sum(c[("metric", "naive")]["better"] for f, c in counts.items() if f != "SVM")
        total = sum(sum(c[("metric", "naive")].values()) for f, c in counts.items() if f != "SVM")
        return (
            f' Reading η·(max − min) as the standard deviation instead (the run "{other.label}" '
            f"below) puts the error examples closer to their twins: the naive loss becomes "
            f"{_gain(cells, keys, 'uc'):.4f} (dissertation {_their_gain(keys, 'uc'):.4f}), the "
            f"metric gain {_gain(cells, keys, 'metric'):+.4f}, and metric unlearning is "
            f"significantly better than naive in {better} of {total} K-NN and tree cells."
        )
    return ""


def _nonmetric_paragraph(
    cells: dict[CellKey, CellResult], keys: Sequence[CellKey], trials: Sequence[Trial]
) -> list[str]:
    recall = float(
        np.mean([cells[k].errors_removed["nonmetric"] / cells[k].n_errors for k in keys])
    )
    recall_m = float(np.mean([cells[k].errors_removed["metric"] / cells[k].n_errors for k in keys]))
    sizes = ", ".join(
        f"{clf} {mean_candidates(trials, clf):.1f}"
        for clf in CLASSIFIERS
        if clf != "SVM" and any(t.classifier == clf for t in trials)
    )
    return [
        "**Where we differ: non-metric unlearning.** It deletes "
        f"{recall:.1%} of the error examples in our K-NN and tree cells (metric: {recall_m:.1%}) "
        f"and gains {_gain(cells, keys, 'nonmetric'):+.4f} on average, against the "
        f"dissertation's {_their_gain(keys, 'nonmetric'):+.4f}. As specified, a lone candidate "
        "loses α = 0.9 of its initial score of 1 and is deleted at its second strike, and each "
        "of |M| candidates loses only α/|M| (mean |M| when candidates were gathered: "
        f"{sizes}). Metric unlearning deletes a lone candidate at its first gathering, "
        "non-metric unlearning only at its second, so the two recalls say that only about "
        f"one in {recall_m / recall if recall > 0 else math.inf:.0f} error examples gathered "
        "once is gathered again: an error example is usually the culprit for one corrective "
        "example only, its own noisy twin. The dissertation's non-metric gains, close to its "
        "metric gains, would need error examples to be struck repeatedly; we do not see what "
        "in the described procedure would make that happen.",
        "",
    ]


def _errant_sentence(cells: dict[CellKey, CellResult], keys: Sequence[CellKey]) -> str:
    """Whether the dissertation's naive numbers look more like our U+C+E or our U+E."""
    keys = [k for k in keys if cells[k].errant is not None]
    if not keys:
        return ""
    theirs = np.array([DISSERTATION[k].values["naive"] for k in keys])
    naive = np.array([cells[k].mean["naive"] for k in keys])
    errant = np.array([cells[k].errant or 0.0 for k in keys])
    d_naive = float(np.mean(np.abs(naive - theirs)))
    d_errant = float(np.mean(np.abs(errant - theirs)))
    closer = "our U+E" if d_errant < d_naive else "our U+C+E"
    return (
        f" The dissertation's U+C+E numbers are closer to {closer} (mean absolute difference "
        f"{min(d_naive, d_errant):.4f}, against {max(d_naive, d_errant):.4f} for "
        + ("our U+C+E" if closer == "our U+E" else "our U+E")
        + "; table above)"
        + (
            ", as if its naive classifier had not been given the corrective examples; we "
            "cannot tell from the text whether that is so."
            if closer == "our U+E"
            else "."
        )
    )


def _noise_scale_sentence(cells: dict[CellKey, CellResult], settings: Settings) -> str:
    """How large the noise is relative to each feature's range, and what that does."""
    if settings.noise != "variance":
        return "Here the noise deviation is η·(max − min), a fixed share of every feature's range."
    parts = []
    for ds in settings.datasets:
        _, _, cols = _data(ds)
        ranges = np.array([float(c.domain.high or 1.0) - float(c.domain.low or 0.0) for c in cols])
        rel = np.sqrt(0.01 / ranges)  # deviation / range at eta = 1/100
        parts.append(f"{DATASET_TITLES[ds]} {rel.min():.1%}-{rel.max():.1%}")
    one_nn = [k for k in cells if k[1] == "1-NN" and k[3] == "1/100" and k in DISSERTATION]
    their = _their_gain(one_nn, "uc") if one_nn else math.nan
    ours = _gain(cells, one_nn, "uc") if one_nn else math.nan
    return (
        "With noise of variance η·(max − min) the deviation is √(η·(max − min)), which is not "
        "a fixed share of a feature's range: at η = 1/100 it is, per feature, "
        + ", ".join(parts)
        + " of the range (large-range features such as Wine's proline get almost none, Glass's "
        "iron a lot). Error examples displaced that far from their corrective twin are often "
        "not what misclassifies it, so nothing gathers them (see the recall column), and they "
        "do less harm than examples sitting on top of correct data. Yet even error examples "
        "sitting on their twins would not do the dissertation's damage: a test point near such "
        "a pair is won by either about half the time, while the dissertation's 1-NN loses "
        f"{their:.4f} at η = 1/100 (ours {ours:.4f}), nearer what error examples do without "
        "their twins."
    )


def _svm_paragraph(
    cells: dict[CellKey, CellResult],
    svm_check: dict[str, dict[str, float]] | None,
    trials: Sequence[Trial],
) -> list[str]:
    svm = [k for k in cells if k[1] == "SVM"]
    if not svm:
        return []
    uc = {
        ds: float(np.mean([cells[k].mean["uc"] for k in svm if k[2] == ds and k[0] == 1.0]))
        for ds in DATASETS
        if any(k[2] == ds and k[0] == 1.0 for k in svm)
    }
    glass_theirs = [
        DISSERTATION[k].values["uc"] for k in DISSERTATION if k[1:3] == ("SVM", "glass")
    ]
    loss = _gain(cells, svm, "uc")
    removed = float(np.mean([cells[k].removed["metric"] for k in svm]))
    text = (
        "**The SVM, and Glass at about 33%.** The dissertation's SVM scores "
        f"{min(glass_theirs):.2f}-{max(glass_theirs):.2f} on Glass in every table, at or below "
        "the rate of always predicting the most frequent class (0.355), and its Iris and Wine "
        "SVMs fall to 0.39-0.67 at ω = 50% and 25% and to 0.39 under the coarsest noise: an "
        "SVM that, untuned for these data, mostly predicts one class. Ours, with features "
        f"scaled to [0, 1] by their bounds and the same γ = {SVM_GAMMA}, scores "
        + ", ".join(f"{DATASET_TITLES[ds]} {v:.4f}" for ds, v in uc.items())
        + " on clean data at ω = 100%"
    )
    if svm_check is not None:
        g, w = svm_check.get("glass"), svm_check.get("wine")
        if g is not None and w is not None:
            text += (
                f". On raw, unscaled measurements the same SVM scores {w['unscaled']:.4f} on "
                f"Wine (majority rate {w['majority']:.4f}): with proline in the hundreds every "
                "kernel value between different wines is about zero. On Glass it scores "
                f"{g['unscaled']:.4f} unscaled (scaled {g['scaled']:.4f}), so missing scaling "
                "can explain a Wine-like collapse but not the dissertation's Glass numbers, "
                "which need some other untuned setting we cannot identify. Ours is below K-NN "
                "and C4.5 on Glass "
                "because γ = 0.5 is too wide a kernel for [0, 1]-scaled Glass: with γ = 'scale' "
                f"the same SVM reaches {g['scaled_gamma_scale']:.4f}"
            )
    shares = rule_shares(trials).get("SVM", {})
    inside = shares.get(Rule.INSIDE_SECOND, math.nan)
    wrong = 1.0 - shares.get(Rule.CORRECT, math.nan)
    text += (
        f". The error examples cost our SVM only {loss:.4f} on average (with C = 1 and a wide "
        "kernel the decision function is smooth, and isolated wrong examples barely move it), "
        "and unlearning leaves it as it is: the margin widened to |f| ≤ 2 holds nearly every "
        f"example of the predicted class (mean |M| {mean_candidates(trials, 'SVM'):.1f}), so for "
        f"{inside:.0%} of the corrective examples (of the {wrong:.0%} misclassified) the "
        "corrective example lies inside both hyperspheres and metric unlearning keeps "
        f"everything (on average {removed:.2f} examples deleted per run), and each non-metric "
        "strike, α/|M|, is too small to matter."
    )
    return [text, ""]


def _refit_paragraph(
    others: Sequence[OtherRun], trials: Sequence[Trial], settings: Settings
) -> list[str]:
    for other in others:
        if "each" not in other.label:
            continue
        mine = {_trial_key(t): t for t in trials}
        pairs = [(mine[_trial_key(t)], t) for t in other.trials if _trial_key(t) in mine]
        if not pairs:
            continue
        d = {
            m: np.array([b.accuracy(m) - a.accuracy(m) for a, b in pairs])
            for m in ("metric", "nonmetric")
        }
        return [
            f"**Rebuild schedule.** This run rebuilds the classifier only after a corrective "
            f"example deleted something (`refit={settings.refit}`), which needs a fraction of the "
            "fits; rebuilding after every corrective example, as the dissertation's prose "
            f'describes (run "{other.label}"), changes the mean accuracy by '
            f"{d['metric'].mean():+.4f} (metric) and {d['nonmetric'].mean():+.4f} (non-metric) "
            f"over {len(pairs)} paired trials, with the same test result in "
            f"{float(np.mean(d['metric'] == 0.0)):.0%} and "
            f"{float(np.mean(d['nonmetric'] == 0.0)):.0%} of them.",
            "",
        ]
    return []


def write_csv(trials: Iterable[Trial], path: Path) -> None:
    """Write the per-repetition results as a gzip-compressed CSV (reproducible bytes)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(FIELDS)
    for t in trials:
        w.writerow([getattr(t, f) for f in FIELDS])
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as fh, gzip.GzipFile(fileobj=fh, mode="wb", mtime=0) as gz:
        gz.write(buf.getvalue().encode("utf-8"))


def read_csv(path: Path) -> list[Trial]:
    """Read trials written by :func:`write_csv`."""
    fields = dataclasses.fields(Trial)
    types = {f.name: f.type for f in fields}
    optional = {f.name for f in fields if f.default is not dataclasses.MISSING}
    conv: dict[str, Callable[[str], Any]] = {
        name: (str if tp == "str" else float if tp == "float" else int)
        for name, tp in types.items()
    }
    try:
        with gzip.open(path, "rt", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
        missing = set(types) - optional - set(rows[0] if rows else types)
        if missing:
            raise KeyError(f"columns {sorted(missing)}")
        return [Trial(**{k: conv[k](v) for k, v in row.items()}) for row in rows]
    except (OSError, KeyError, TypeError, ValueError) as e:
        raise HitabError(f"cannot read trials from {path}: {e}") from None


def _machine() -> str:
    return f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs, Python " + (
        platform.python_version()
    )


def _command(args: argparse.Namespace) -> str:
    parts = [
        "hitab experiment unlearning",
        f"--reps {args.reps}",
        f"--workers {args.workers}",
        f"--seed {args.seed}",
    ]
    if args.refit != "on-removal":
        parts.append(f"--refit {args.refit}")
    if args.noise != "variance":
        parts.append(f"--noise {args.noise}")
    if list(args.datasets) != list(DATASETS):
        parts.append("--datasets " + " ".join(args.datasets))
    if list(args.classifiers) != list(CLASSIFIERS):
        parts.append("--classifiers " + " ".join(args.classifiers))
    if args.compare:
        parts.append("--compare " + " ".join(f"'{c}'" for c in args.compare))
    parts.append(f"--out {args.out}")
    if args.name != "unlearning":
        parts.append(f"--name {args.name}")
    return " ".join(parts)


def _parse_other(text: str) -> OtherRun:
    label, sep, path = text.rpartition("=")
    if not sep or not label or not path:
        raise HitabError(f"--compare takes LABEL=PATH, got {text!r}")
    return OtherRun(label, read_csv(Path(path)))


def build_parser() -> argparse.ArgumentParser:
    """The command-line options of ``hitab experiment unlearning``."""
    parser = argparse.ArgumentParser(
        prog="hitab experiment unlearning",
        description="Reproduce the dissertation's unlearning experiment (Tables 5.1-5.3).",
    )
    parser.add_argument("--reps", type=int, default=1000, help="repetitions (default 1000)")
    parser.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="worker processes (default: CPUs)"
    )
    parser.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    parser.add_argument(
        "--out", type=Path, default=Path("docs/results"), help="output folder (docs/results)"
    )
    parser.add_argument(
        "--name", default="unlearning", help="file name stem of the report and CSV (unlearning)"
    )
    parser.add_argument(
        "--refit",
        choices=REFITS,
        default="on-removal",
        help="rebuild the classifier after every corrective example or only after deletions",
    )
    parser.add_argument(
        "--noise",
        choices=NOISES,
        default="variance",
        help="eta * (max - min) is the noise variance (default) or its standard deviation",
    )
    parser.add_argument("--datasets", nargs="+", choices=DATASETS, default=list(DATASETS))
    parser.add_argument(
        "--classifiers", nargs="+", choices=tuple(CLASSIFIERS), default=list(CLASSIFIERS)
    )
    parser.add_argument(
        "--compare",
        nargs="+",
        default=[],
        metavar="LABEL=PATH",
        help="CSVs of other runs (same seed) to report beside this one, e.g. 'refit=each=...'",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="do not run: rewrite NAME.md from NAME.csv.gz and NAME.json of an earlier run",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry: run, then write ``NAME.md`` and ``NAME.csv.gz`` to ``--out``."""
    args = build_parser().parse_args(argv)
    settings = Settings(
        reps=args.reps,
        seed=args.seed,
        datasets=tuple(args.datasets),
        classifiers=tuple(args.classifiers),
        refit=args.refit,
        noise=args.noise,
    )
    others = [_parse_other(c) for c in args.compare]
    out: Path = args.out
    report, table, sidecar = (out / f"{args.name}{ext}" for ext in (".md", ".csv.gz", ".json"))
    if args.report_only:
        # Re-render the report of an earlier run from its CSV and the run's recorded facts.
        trials = read_csv(table)
        try:
            meta = json.loads(sidecar.read_text(encoding="utf-8"))
        except (OSError, ValueError) as e:
            raise HitabError(f"cannot read the run's facts from {sidecar}: {e}") from None
        try:
            recorded: dict[str, Any] = {
                k: tuple(v) if isinstance(v, list) else v for k, v in meta["settings"].items()
            }
            settings = Settings(**recorded)
        except (KeyError, TypeError) as e:
            raise HitabError(f"{sidecar} does not record the run's settings: {e}") from None
    else:
        load_before = os.getloadavg()[0]
        start = time.perf_counter()
        trials = run_trials(settings, workers=args.workers, progress=not args.quiet)
        seconds = time.perf_counter() - start
        load_after = os.getloadavg()[0]
        meta = {
            "command": _command(args),
            "seconds": seconds,
            "workers": args.workers,
            "machine": _machine(),
            "load": f"{load_before:.1f} at the start, {load_after:.1f} at the end",
            "settings": dataclasses.asdict(settings),
        }
        out.mkdir(parents=True, exist_ok=True)
        write_csv(trials, table)
        sidecar.write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
    check = svm_scaling_check(seed=args.seed) if "SVM" in settings.classifiers else None
    report.write_text(to_markdown(trials, settings, meta, check, others), encoding="utf-8")
    print(
        f"wrote {report} ({len(trials)} trials, run took {meta['seconds']:.0f} s)", file=sys.stderr
    )


if __name__ == "__main__":
    main()

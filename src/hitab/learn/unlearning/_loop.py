"""The loop both unlearning methods share: gather, decide, add the corrective example, rebuild."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.unlearning._gather import Gatherer, empty, gather_for
from hitab.model.features import Column

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

ClassifierFactory = Callable[[], TransitionClassifier]
"""A zero-argument callable returning a fresh, unfitted classifier."""


REFITS = ("each", "on-removal")
"""``refit`` options: rebuild after every corrective example, or only after one deleted examples."""


class Rule(StrEnum):
    """Which branch of an unlearning algorithm decided a corrective example."""

    EMPTY = "empty"
    """``G`` is empty (nothing to learn from): the corrective example is simply added."""
    CORRECT = "correct"
    """The classifier already classifies the corrective example correctly: nothing gathered."""
    NO_CANDIDATES = "no-candidates"
    """Misclassified, but the gatherer returned no candidate (e.g. all border examples)."""
    LONE_SIMILAR = "lone-similar"
    """Metric: zero radius and ``SIMILARITY(m*, e') > gamma``: ``m*`` deleted."""
    LONE_DISSIMILAR = "lone-dissimilar"
    """Metric: zero radius and ``SIMILARITY(m*, e') <= gamma``: kept."""
    OUTSIDE_GROUP = "outside-group"
    """Metric: ``e`` outside the hypersphere ``H`` of the candidates: they act as a group, kept."""
    SECOND_LONE_DISSIMILAR = "second-lone-dissimilar"
    """Metric: inside ``H``, one candidate ``m''`` left and ``SIMILARITY(m'', e') < beta``:
    ``m*`` deleted."""
    SECOND_LONE_SIMILAR = "second-lone-similar"
    """Metric: inside ``H``, one candidate ``m''`` left, similar to ``e``: kept."""
    OUTSIDE_SECOND = "outside-second"
    """Metric: inside ``H`` but outside ``H'`` (the candidates without ``m*``): ``m*`` deleted."""
    INSIDE_SECOND = "inside-second"
    """Metric: inside both ``H`` and ``H'``: kept."""
    PUNISHED = "punished"
    """Non-metric: candidate scores reduced by ``alpha / |M|``; those below zero deleted."""


@dataclass(frozen=True)
class UnlearningStep:
    """What happened for one corrective example.

    Attributes:
        corrective: index of the corrective example in ``E``.
        predicted: the class the classifier gave it (-1 when ``G`` was empty).
        rule: the branch that decided.
        candidates: the gathered candidates, as *pool* indices (see :class:`UnlearningOutcome`).
        removed: the pool indices deleted at this step.
    """

    corrective: int
    predicted: int
    rule: Rule
    candidates: IntArray
    removed: IntArray


@dataclass(frozen=True)
class UnlearningOutcome:
    """The result of :func:`metric_unlearn` or :func:`nonmetric_unlearn`.

    *Pool indices* number ``G`` then ``E``: index ``i < n_g`` is ``G[i]``, index ``n_g + j`` is
    corrective example ``E[j]``.

    Attributes:
        n_g: number of examples in ``G``.
        kept: array of shape (n_kept,), ascending indices into ``G`` of the surviving examples.
        removed: indices into ``G`` of the deleted examples, in deletion order.
        added: ascending indices into ``E`` of the corrective examples in the final set (all of
            them unless one was deleted by a later corrective example).
        removed_corrective: indices into ``E`` of corrective examples deleted later in the batch.
        X: array of shape (n_final, n_features), the final training set: ``G[kept]`` then
            ``E[added]``.
        y: array of shape (n_final,), its labels.
        classifier: fitted on ``(X, y)``; ``None`` in preview mode.
        steps: one record per corrective example, in order.
        scores: non-metric only: array of shape (n_final,), the scores of the final training set.
        n_fits: classifiers fitted while unlearning (the final one included unless ``preview``).
    """

    n_g: int
    kept: IntArray
    removed: IntArray
    added: IntArray
    removed_corrective: IntArray
    X: FloatArray
    y: IntArray
    classifier: TransitionClassifier | None
    steps: tuple[UnlearningStep, ...]
    scores: FloatArray | None
    n_fits: int


class Pool:
    """``G`` and ``E`` stacked, with the mask of the examples currently in the training set."""

    def __init__(
        self,
        factory: ClassifierFactory,
        X: FloatArray,
        y: Sequence[int] | IntArray,
        columns: Sequence[Column],
        E_X: FloatArray,
        E_y: Sequence[int] | IntArray,
    ) -> None:
        X = np.asarray(X, dtype=np.float64)
        E_X = np.asarray(E_X, dtype=np.float64)
        y_arr = np.asarray(y)
        e_arr = np.asarray(E_y)
        d = len(columns)
        if X.ndim != 2 or X.shape[1] != d or y_arr.shape != (X.shape[0],):
            raise HitabError(
                f"G must be X of shape (n, {d}) and y of shape (n,), got {X.shape} and "
                f"{y_arr.shape}"
            )
        if E_X.ndim != 2 or E_X.shape[1] != d or e_arr.shape != (E_X.shape[0],):
            raise HitabError(
                f"E must be E_X of shape (m, {d}) and E_y of shape (m,), got {E_X.shape} and "
                f"{e_arr.shape}"
            )
        for name, lab in (("y", y_arr), ("E_y", e_arr)):
            if lab.size and (lab.dtype.kind not in "iu" or lab.min() < 0):
                raise HitabError(f"{name} must hold non-negative integer labels")
        self.factory = factory
        self.columns = list(columns)
        self.n_g = X.shape[0]
        self.X = np.concatenate([X, E_X], axis=0)
        self.y = np.concatenate([y_arr.astype(np.intp), e_arr.astype(np.intp)])
        self.active = np.zeros(self.X.shape[0], dtype=bool)
        self.active[: self.n_g] = True
        self.removed: list[int] = []
        self.removed_since_fit = False
        self.n_fits = 0

    def fit(self) -> tuple[TransitionClassifier | None, IntArray]:
        """The classifier of the active examples (None if there are none) and their indices."""
        idx = np.flatnonzero(self.active).astype(np.intp)
        self.removed_since_fit = False
        if idx.size == 0:
            return None, idx
        self.n_fits += 1
        return self.factory().fit(self.X[idx], self.y[idx], self.columns), idx

    def remove(self, pool_indices: IntArray) -> None:
        for i in pool_indices.tolist():
            if self.active[i]:
                self.active[i] = False
                self.removed_since_fit = True
                self.removed.append(int(i))

    def outcome(
        self,
        steps: list[UnlearningStep],
        preview: bool,
        scores: FloatArray | None,
    ) -> UnlearningOutcome:
        idx = np.flatnonzero(self.active).astype(np.intp)
        clf = None
        if not preview and idx.size:
            clf = self.factory().fit(self.X[idx], self.y[idx], self.columns)
            self.n_fits += 1
        removed = np.array(self.removed, dtype=np.intp)
        in_g = removed < self.n_g
        return UnlearningOutcome(
            n_g=self.n_g,
            kept=idx[idx < self.n_g],
            removed=removed[in_g],
            added=idx[idx >= self.n_g] - self.n_g,
            removed_corrective=np.sort(removed[~in_g] - self.n_g),
            X=self.X[idx],
            y=self.y[idx],
            classifier=clf,
            steps=tuple(steps),
            scores=None if scores is None else scores[idx],
            n_fits=self.n_fits,
        )


def run(
    pool: Pool,
    classifier: TransitionClassifier | None,
    gather: Gatherer | None,
    decide: Callable[[int, IntArray], tuple[Rule, IntArray]],
    refit: str,
) -> list[UnlearningStep]:
    """The loop shared by both methods: gather, decide, add ``e``, rebuild."""
    steps: list[UnlearningStep] = []
    n_e = pool.X.shape[0] - pool.n_g
    if classifier is not None:
        clf: TransitionClassifier | None = classifier
        idx = np.arange(pool.n_g, dtype=np.intp)
    else:
        clf, idx = pool.fit() if n_e else (None, empty())
    # Predictions of the current classifier for the corrective examples from ``first`` on; with
    # refit="on-removal" one batch call serves every example until the next rebuild.
    predicted_from, first = empty(), n_e
    for j in range(n_e):
        e = pool.n_g + j
        x, label = pool.X[e], int(pool.y[e])
        if clf is None:
            # G is empty (every example was deleted, or there was none): nothing to gather.
            steps.append(UnlearningStep(j, -1, Rule.EMPTY, empty(), empty()))
        else:
            if gather is None:
                gather = gather_for(clf)
            if j < first:
                last = n_e if refit == "on-removal" else j + 1
                predicted_from, first = clf.predict(pool.X[e : pool.n_g + last]), j
            predicted = int(predicted_from[j - first])
            if predicted == label:
                rule, cand, gone = Rule.CORRECT, empty(), empty()
            else:
                local = gather(clf, x, label, pool.X[idx], pool.y[idx])
                cand = idx[local]
                if cand.size == 0:
                    rule, gone = Rule.NO_CANDIDATES, empty()
                else:
                    rule, gone = decide(e, cand)
            pool.remove(gone)
            steps.append(UnlearningStep(j, predicted, rule, cand, gone))
        pool.active[e] = True
        if j < n_e - 1 and (refit == "each" or pool.removed_since_fit or clf is None):
            clf, idx = pool.fit()
            first = n_e
    return steps


def check_refit(refit: str) -> None:
    if refit not in REFITS:
        raise HitabError(f"unknown refit {refit!r}, expected one of: {', '.join(REFITS)}")

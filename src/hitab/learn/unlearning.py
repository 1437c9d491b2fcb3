"""Unlearning (dissertation chapter 5): remove bad examples with the help of corrective ones.

A demonstrator who notices a wrong behavior supplies a set ``E`` of *corrective examples*, assumed
accurate. For each corrective example ``e``, in order, a *candidate-gathering* function asks the
current classifier ``C`` (learned from the data set ``G``) whether it misclassifies ``e`` and, if
so, returns the set ``M`` of training examples responsible for it. An unlearning method then
deletes some of ``M`` from ``G``; ``e`` is added to ``G`` and ``C`` is rebuilt.

- :func:`metric_unlearn` is Algorithm 2 (similarity heuristic with threshold ``gamma``, bounding
  hyperspheres for the "strength in numbers" heuristic, threshold ``beta``);
- :func:`nonmetric_unlearn` is Algorithm 3 (each candidate's score, initially 1, drops by
  ``alpha / |M|``; an example is deleted once its score is below zero);
- :func:`gather_knn` (Algorithm 4, border test ``mu``), :func:`gather_tree` (Algorithm 5, the
  subtree under the misclassifying leaf's parent) and :func:`gather_svm` (Algorithm 6, the margin
  widened by ``tau``) gather candidates; :func:`gather_for` picks the one for a classifier.

Defaults are the dissertation's: ``gamma = 0.5``, ``beta = 0.5``, ``alpha = 0.9``, ``mu = 2``,
``tau = 2``.

Interpretation choices (the dissertation leaves these open; each is tested):

1. *Scaling to [0, 1]* (Algorithm 2, lines 2 and 4) uses the column domains (:func:`unit_scale`):
   continuous ``(x - low) / (high - low)`` (not clipped, so noisy values may fall outside);
   boolean 0/1; categorical one-hot; toroidal the point ``(1 + cos θ, 1 + sin θ) / 2`` on a
   circle of diameter 1 (opposite angles are 1 apart, like the ends of a continuous range).
2. *DISTANCE* is Euclidean in that space. *SIMILARITY* is cosine similarity (the dissertation's
   choice) or Pearson's (``similarity="pearson"``: cosine after centring each vector on its own
   mean). A zero vector (after centring, for Pearson) has similarity 1 with another zero vector and
   0 with anything else.
3. A radius is "zero" when it is at most ``1e-9`` (float noise of a centroid of equal points). The
   candidate most similar to ``e`` (``m*``) is the first in training order among ties.
4. Comparisons are strict as in Algorithm 2: delete a lone candidate if ``SIMILARITY > gamma``;
   ``e`` is inside ``H`` if ``DISTANCE(e', c) < r``; with one candidate ``m''`` left in ``H'``,
   delete ``m*`` if ``SIMILARITY(m'', e') < beta``; otherwise delete ``m*`` if
   ``DISTANCE(e', c') > r'``. When ``H'`` has zero radius the ``beta`` test alone decides (the
   prose: "then m* is deleted if e and m'' are not so similar..."); read literally, the pseudo-code
   would fall through to ``DISTANCE(e', c') > 0``, which deletes in almost every case and would
   leave ``beta`` without effect. Likewise a zero-radius ``H`` is decided by ``gamma`` alone (there
   the pseudo-code agrees: nothing lies strictly inside a zero radius).
5. *Candidates* are drawn from the current training set, which includes corrective examples added
   earlier in the same batch; the algorithms do not protect them, and neither does this module
   (:attr:`UnlearningOutcome.removed_corrective` lists any that were deleted).
6. *Rebuilding.* By default (``refit="each"``) ``C`` is rebuilt from ``G`` after every corrective
   example (Algorithm 2, lines 18-19: "the corrective example is then added to the database and
   the classifier is rebuilt"). ``refit="on-removal"`` rebuilds only after a corrective example
   led to a deletion: corrective examples that deleted nothing join ``G`` at once but reach ``C``
   only at the next rebuild, while a deletion always reaches ``C`` before the next corrective
   example is judged (so a candidate is never an example already deleted). It needs far fewer
   fits; the experiment of :mod:`hitab.experiments.unlearning` uses it to stay within its time
   budget and checks it against ``"each"``. The final rebuild is the returned classifier, which
   ``preview`` mode skips.
7. *Non-metric scores* start at 1.0 for every example, corrective ones included, and live for one
   call (a batch); pass ``scores`` to carry them over from an earlier batch.
8. *Misclassified* means ``C.predict(x) != label`` (for C4.5's probabilistic leaves, the most
   probable class). A label the classifier has never seen is always misclassified.
9. *K-NN gathering* (Algorithm 4): ``D`` is the members of the K nearest neighbours of ``e`` that
   have the (wrong) predicted class. For each ``d`` in ``D``, ``Q`` is the (K+1) nearest examples
   to ``d`` in the classifier, which contains ``d`` itself: ``Q`` is ``d`` plus its K nearest other
   examples (ties: lower training index). ``d`` is a candidate when at most ``mu`` members of ``Q``
   (``d`` included) have ``d``'s class, as in the pseudo-code; more than ``mu`` means ``d`` is a
   border example and is kept. With ``K = 1`` and ``mu = 2``, ``Q`` has two members, so the test
   never keeps an example; it bites for ``K >= mu`` (e.g. 3-NN: ``d`` is kept when at least two of
   its three nearest other examples share its class).
10. *Tree gathering* (Algorithm 5): the leaf ``L`` reached by ``e``; ``P`` is ``L`` at the root,
    else ``L``'s parent; candidates are the examples of ``P``'s subtree whose class is the
    predicted one. A pruned tree's leaves hold the examples of the subtree they replaced.
11. *SVM gathering* (Algorithm 6): one-vs-one machines have pairwise decision values ``f`` with
    margin ``|f| <= 1``; widening the margin width by ``tau`` gives ``|f| <= tau``. The machine
    consulted is the one between the predicted and the true class when it voted for the predicted
    class at ``e``; otherwise (the wrong class won through other pairwise votes, or the true class
    is unknown to the classifier) every machine involving the predicted class that voted for it at
    ``e``. Candidates are the training examples of the predicted class within the widened margin of
    a consulted machine. With a single training class (no machine) every example is a candidate.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.c45 import C45
from hitab.learn.knn import KNN, scaled_distance_matrix
from hitab.learn.svm import SVM
from hitab.model.features import Column, encode

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

GAMMA = 0.5
"""Default similarity threshold for a lone candidate (metric unlearning)."""
BETA = 0.5
"""Default similarity threshold for a lone candidate in the second hypersphere (metric)."""
ALPHA = 0.9
"""Default score reduction of a lone candidate (non-metric unlearning)."""
MU = 2
"""Default K-NN border threshold."""
TAU = 2.0
"""Default SVM margin widening factor."""

_ZERO_RADIUS = 1e-9
"""Radii at most this large (in unit-scaled space) count as zero."""

_C = TypeVar("_C", bound=TransitionClassifier)

ClassifierFactory = Callable[[], TransitionClassifier]
"""A zero-argument callable returning a fresh, unfitted classifier."""


Gatherer = Callable[[TransitionClassifier, FloatArray, int, FloatArray, IntArray], IntArray]
"""A candidate-gathering function bound to its parameters (see :func:`gather_for`).

``gather(clf, x, label, X, y)``: ``clf`` fitted on the training set ``X`` (array of shape
(n_train, n_features)) and ``y`` (shape (n_train,)); ``x`` (shape (n_features,)) and ``label`` the
corrective example. Returns the sorted indices into ``X`` of the candidates, empty when ``clf``
classifies ``x`` correctly.
"""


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


def unit_scale(X: FloatArray, columns: Sequence[Column]) -> FloatArray:
    """Scale feature vectors to [0, 1] by their column domains (Algorithm 2, lines 2 and 4).

    This is :func:`hitab.model.features.encode` with each toroidal circle inside the unit square.

    Args:
        X: array of shape (n, n_features), toroidal columns in any range.
        columns: the domain of each column.

    Returns:
        array of shape (n, n_scaled): one column per continuous or boolean feature, two per
        toroidal feature, one per value of each categorical feature.
    """
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2 or X.shape[1] != len(columns):
        raise HitabError(f"X must have shape (n, {len(columns)}), got {X.shape}")
    return encode(X, columns, circle_centre=0.5)


def cosine_similarity(A: FloatArray, b: FloatArray) -> FloatArray:
    """Cosine similarity of each row of ``A`` with ``b``.

    Args:
        A: array of shape (n, d).
        b: array of shape (d,).

    Returns:
        array of shape (n,) in [-1, 1]; a zero vector is 1-similar to a zero vector, 0 otherwise.
    """
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    na = np.sqrt(np.einsum("ij,ij->i", A, A))
    nb = float(np.sqrt(b @ b))
    dots = A @ b
    zero_a = na == 0.0
    if nb == 0.0:
        return np.where(zero_a, 1.0, 0.0)
    sim = dots / np.where(zero_a, 1.0, na * nb)
    out: FloatArray = np.clip(np.where(zero_a, 0.0, sim), -1.0, 1.0)
    return out


def pearson_similarity(A: FloatArray, b: FloatArray) -> FloatArray:
    """Pearson correlation of each row of ``A`` with ``b`` (cosine after centring each vector).

    Args:
        A: array of shape (n, d).
        b: array of shape (d,).

    Returns:
        array of shape (n,) in [-1, 1]; constant vectors follow :func:`cosine_similarity`'s
        convention for zero vectors.
    """
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return cosine_similarity(A - A.mean(axis=1, keepdims=True), b - b.mean())


REFITS = ("each", "on-removal")
"""``refit`` options: rebuild after every corrective example, or only after one deleted examples."""

SIMILARITIES: dict[str, Callable[[FloatArray, FloatArray], FloatArray]] = {
    "cosine": cosine_similarity,
    "pearson": pearson_similarity,
}
"""``similarity`` option of :func:`metric_unlearn` -> implementation."""


def _row(x: FloatArray) -> FloatArray:
    row = np.asarray(x, dtype=np.float64)
    if row.ndim != 1:
        raise HitabError(f"x must be 1-dimensional, got shape {row.shape}")
    return row


def _check_training(X: FloatArray, y: IntArray) -> tuple[FloatArray, IntArray]:
    X = np.asarray(X, dtype=np.float64)
    y = np.asarray(y, dtype=np.intp)
    if X.ndim != 2 or y.shape != (X.shape[0],):
        raise HitabError(f"X and y must have shapes (n, d) and (n,), got {X.shape} and {y.shape}")
    return X, y


def _empty() -> IntArray:
    return np.zeros(0, dtype=np.intp)


def gather_knn(
    clf: KNN, x: FloatArray, label: int, X: FloatArray, y: IntArray, *, mu: int = MU
) -> IntArray:
    """Algorithm 4: the wrong-class neighbours of ``x`` that are not border examples.

    Args:
        clf: a fitted :class:`~hitab.learn.knn.KNN` (``k = K``).
        x: array of shape (n_features,), the corrective example.
        label: its class.
        X: array of shape (n_train, n_features), ``clf``'s training set (unused: ``clf`` keeps it).
        y: array of shape (n_train,), its labels.
        mu: a neighbour ``d`` is a candidate when at most ``mu`` of the ``K + 1`` nearest examples
            to ``d`` (``d`` itself included) have ``d``'s class.

    Returns:
        Sorted training indices of the candidates; empty if ``x`` is classified correctly.
    """
    if isinstance(mu, bool) or not isinstance(mu, int | np.integer) or mu < 0:
        raise HitabError(f"mu must be an integer >= 0, got {mu!r}")
    _, y = _check_training(X, y)
    row = _row(x)
    nearest = clf.kneighbors(row[None, :])[0]
    # The vote of predict_proba, from the same neighbours (ties: the lower class).
    votes = np.bincount(clf.y_[nearest], minlength=clf.classes_.size)
    predicted = int(clf.classes_[int(np.argmax(votes))])
    if predicted == label:
        return _empty()
    D = nearest[y[nearest] == predicted]
    # Q for each d: d itself first (its own distance forced below every other), then its K
    # nearest other examples, ties to the lower index.
    dist = scaled_distance_matrix(clf.X_[D], clf.X_, clf.columns_)
    dist[np.arange(D.size), D] = -1.0
    kk = min(int(clf.k) + 1, dist.shape[1])
    Q = np.argsort(dist, axis=1, kind="stable")[:, :kk]
    supporters = (y[Q] == predicted).sum(axis=1)
    return np.sort(D[supporters <= mu]).astype(np.intp)


def gather_tree(clf: C45, x: FloatArray, label: int, X: FloatArray, y: IntArray) -> IntArray:
    """Algorithm 5: wrong-class examples of the subtree under the misclassifying leaf's parent.

    Args:
        clf: a fitted :class:`~hitab.learn.c45.C45`.
        x: array of shape (n_features,), the corrective example.
        label: its class.
        X: array of shape (n_train, n_features), ``clf``'s training set (unused: the tree keeps
            its examples' indices).
        y: array of shape (n_train,), its labels.

    Returns:
        Sorted training indices of the candidates; empty if ``x`` is classified correctly.
    """
    _, y = _check_training(X, y)
    leaf = int(clf.leaf_index(_row(x)[None, :])[0])
    # predict's rule: the leaf's most frequent class (ties: the lower class).
    predicted = int(clf.classes_[int(np.argmax(clf.tree_.counts[leaf]))])
    if predicted == label:
        return _empty()
    top = leaf if leaf == 0 else clf.parent_of(leaf)
    D = clf.subtree_examples(top)
    out: IntArray = D[y[D] == predicted]
    return out


def gather_svm(
    clf: SVM, x: FloatArray, label: int, X: FloatArray, y: IntArray, *, tau: float = TAU
) -> IntArray:
    """Algorithm 6: wrong-class examples within the margin widened by ``tau``.

    Args:
        clf: a fitted :class:`~hitab.learn.svm.SVM`.
        x: array of shape (n_features,), the corrective example.
        label: its class.
        X: array of shape (n_train, n_features), ``clf``'s training set.
        y: array of shape (n_train,), its labels.
        tau: margin widening factor (> 0): an example is within the widened margin of a pairwise
            machine when its decision value ``f`` has ``|f| <= tau``.

    Returns:
        Sorted training indices of the candidates; empty if ``x`` is classified correctly.
    """
    if isinstance(tau, bool) or not isinstance(tau, int | float) or not tau > 0:
        raise HitabError(f"tau must be a positive number, got {tau!r}")
    X, y = _check_training(X, y)
    row = _row(x)
    if clf.classes_.size == 1:
        predicted = int(clf.classes_[0])
        return _empty() if predicted == label else np.flatnonzero(y == predicted).astype(np.intp)
    f_e = clf.decision_margin(row[None, :])[0]
    first, second = clf.pairs_[:, 0], clf.pairs_[:, 1]
    # predict's one-vs-one vote from the same decision values (ties: the lower class).
    wins = np.where(f_e > 0, first, second)
    pc = int(np.argmax(np.bincount(wins, minlength=clf.classes_.size)))
    predicted = int(clf.classes_[pc])
    if predicted == label:
        return _empty()
    of_class = np.flatnonzero(y == predicted).astype(np.intp)
    # A machine voted for the predicted class at e when f > 0 for (pc, j), f <= 0 for (i, pc).
    voted = ((first == pc) & (f_e > 0)) | ((second == pc) & (f_e <= 0))
    use = voted
    hit = np.flatnonzero(clf.classes_ == label)
    if hit.size:
        tc = int(hit[0])
        direct = voted & (((first == pc) & (second == tc)) | ((first == tc) & (second == pc)))
        if direct.any():
            use = direct
    if of_class.size == 0 or not use.any():
        return _empty()
    f = clf.decision_margin(X[of_class])[:, use]
    within = (np.abs(f) <= tau).any(axis=1)
    out: IntArray = of_class[within]
    return out


def gather_for(clf: TransitionClassifier, *, mu: int = MU, tau: float = TAU) -> Gatherer:
    """The candidate-gathering function for a classifier's type, bound to its parameter.

    Args:
        clf: a classifier (fitted or not); only its type matters.
        mu: K-NN border threshold (Algorithm 4).
        tau: SVM margin widening factor (Algorithm 6).

    Raises:
        HitabError: no gathering algorithm for this classifier type.
    """

    def knn(
        c: TransitionClassifier, x: FloatArray, label: int, X: FloatArray, y: IntArray
    ) -> IntArray:
        return gather_knn(_as(c, KNN), x, label, X, y, mu=mu)

    def tree(
        c: TransitionClassifier, x: FloatArray, label: int, X: FloatArray, y: IntArray
    ) -> IntArray:
        return gather_tree(_as(c, C45), x, label, X, y)

    def svm(
        c: TransitionClassifier, x: FloatArray, label: int, X: FloatArray, y: IntArray
    ) -> IntArray:
        return gather_svm(_as(c, SVM), x, label, X, y, tau=tau)

    table: dict[type[TransitionClassifier], Gatherer] = {KNN: knn, C45: tree, SVM: svm}
    for cls, fn in table.items():
        if isinstance(clf, cls):
            return fn
    raise HitabError(
        f"no candidate-gathering algorithm for {type(clf).__name__}, expected one of: KNN, C45, SVM"
    )


def _as(clf: TransitionClassifier, cls: type[_C]) -> _C:
    if not isinstance(clf, cls):
        raise HitabError(f"expected a {cls.__name__}, got {type(clf).__name__}")
    return clf


class _Pool:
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


def _run(
    pool: _Pool,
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
        clf, idx = pool.fit() if n_e else (None, _empty())
    # Predictions of the current classifier for the corrective examples from ``first`` on; with
    # refit="on-removal" one batch call serves every example until the next rebuild.
    predicted_from, first = _empty(), n_e
    for j in range(n_e):
        e = pool.n_g + j
        x, label = pool.X[e], int(pool.y[e])
        if clf is None:
            # G is empty (every example was deleted, or there was none): nothing to gather.
            steps.append(UnlearningStep(j, -1, Rule.EMPTY, _empty(), _empty()))
        else:
            if gather is None:
                gather = gather_for(clf)
            if j < first:
                last = n_e if refit == "on-removal" else j + 1
                predicted_from, first = clf.predict(pool.X[e : pool.n_g + last]), j
            predicted = int(predicted_from[j - first])
            if predicted == label:
                rule, cand, gone = Rule.CORRECT, _empty(), _empty()
            else:
                local = gather(clf, x, label, pool.X[idx], pool.y[idx])
                cand = idx[local]
                if cand.size == 0:
                    rule, gone = Rule.NO_CANDIDATES, _empty()
                else:
                    rule, gone = decide(e, cand)
            pool.remove(gone)
            steps.append(UnlearningStep(j, predicted, rule, cand, gone))
        pool.active[e] = True
        if j < n_e - 1 and (refit == "each" or pool.removed_since_fit or clf is None):
            clf, idx = pool.fit()
            first = n_e
    return steps


def _check_refit(refit: str) -> None:
    if refit not in REFITS:
        raise HitabError(f"unknown refit {refit!r}, expected one of: {', '.join(REFITS)}")


def _check_unit(name: str, value: float, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise HitabError(f"{name} must be a number in [{low}, {high}], got {value!r}")
    v = float(value)
    if not low <= v <= high:
        raise HitabError(f"{name} must be in [{low}, {high}], got {v}")
    return v


def metric_decision(
    M: FloatArray,
    e: FloatArray,
    *,
    gamma: float = GAMMA,
    beta: float = BETA,
    similarity: str = "cosine",
) -> tuple[Rule, int | None]:
    """The deletion test of Algorithm 2 for one corrective example (lines 5-17).

    Args:
        M: array of shape (n_candidates, d), the candidates scaled to [0, 1] (:func:`unit_scale`).
        e: array of shape (d,), the corrective example, scaled the same way.
        gamma: similarity threshold for a lone candidate.
        beta: similarity threshold for a lone candidate left in the second hypersphere.
        similarity: ``"cosine"`` or ``"pearson"``.

    Returns:
        The rule that decided and the row of ``M`` to delete (``m*``), or ``None`` to keep all.
    """
    if similarity not in SIMILARITIES:
        raise HitabError(
            f"unknown similarity {similarity!r}, expected one of: {', '.join(SIMILARITIES)}"
        )
    M = np.asarray(M, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    if M.ndim != 2 or M.shape[0] == 0 or e.shape != (M.shape[1],):
        raise HitabError(
            f"M must have shape (n >= 1, d) and e shape (d,), got {M.shape} and {e.shape}"
        )
    sim = SIMILARITIES[similarity]
    s = sim(M, e)
    star = int(np.argmax(s))
    c = M.mean(axis=0)
    r = float(np.sqrt(((M - c) ** 2).sum(axis=1)).max())
    if r <= _ZERO_RADIUS:
        return (Rule.LONE_SIMILAR, star) if s[star] > gamma else (Rule.LONE_DISSIMILAR, None)
    if not float(np.sqrt(((e - c) ** 2).sum())) < r:
        return Rule.OUTSIDE_GROUP, None
    rest = np.delete(M, star, axis=0)
    c2 = rest.mean(axis=0)
    r2 = float(np.sqrt(((rest - c2) ** 2).sum(axis=1)).max())
    if r2 <= _ZERO_RADIUS:
        if float(sim(rest[:1], e)[0]) < beta:
            return Rule.SECOND_LONE_DISSIMILAR, star
        return Rule.SECOND_LONE_SIMILAR, None
    if float(np.sqrt(((e - c2) ** 2).sum())) > r2:
        return Rule.OUTSIDE_SECOND, star
    return Rule.INSIDE_SECOND, None


def metric_unlearn(
    factory: ClassifierFactory,
    X: FloatArray,
    y: Sequence[int] | IntArray,
    columns: Sequence[Column],
    E_X: FloatArray,
    E_y: Sequence[int] | IntArray,
    *,
    gamma: float = GAMMA,
    beta: float = BETA,
    similarity: str = "cosine",
    classifier: TransitionClassifier | None = None,
    gather: Gatherer | None = None,
    preview: bool = False,
    refit: str = "each",
) -> UnlearningOutcome:
    """Metric unlearning (Algorithm 2) of ``G = (X, y)`` with the corrective examples ``E``.

    Args:
        factory: returns a fresh, unfitted classifier of the kind ``C`` is.
        X: array of shape (n_g, n_features), the examples ``G`` the classifier is learned from.
        y: array of shape (n_g,), their labels.
        columns: the domain of each feature (for scaling and for the classifier).
        E_X: array of shape (n_e, n_features), the corrective examples, processed in order.
        E_y: array of shape (n_e,), their (correct) labels.
        gamma: similarity above which a lone candidate is deleted, in [-1, 1].
        beta: similarity below which ``m*`` is deleted when one other candidate remains, in
            [-1, 1].
        similarity: ``"cosine"`` (default) or ``"pearson"``.
        classifier: ``C``, already fitted on ``(X, y, columns)`` (the caller vouches for it);
            default: fitted here with ``factory``.
        gather: candidate-gathering function; default :func:`gather_for` of the classifier
            with the default ``mu`` and ``tau``.
        preview: compute what would be removed but do not fit the final classifier.
        refit: ``"each"`` (rebuild after every corrective example) or ``"on-removal"`` (only
            after one that deleted examples); see the module docstring.

    Returns:
        The kept and removed examples, the final training set and (unless ``preview``) the
        classifier refit on it.
    """
    gamma = _check_unit("gamma", gamma, -1.0, 1.0)
    beta = _check_unit("beta", beta, -1.0, 1.0)
    if similarity not in SIMILARITIES:
        raise HitabError(
            f"unknown similarity {similarity!r}, expected one of: {', '.join(SIMILARITIES)}"
        )
    _check_refit(refit)
    pool = _Pool(factory, X, y, columns, E_X, E_y)
    scaled = unit_scale(pool.X, pool.columns)

    def decide(e: int, cand: IntArray) -> tuple[Rule, IntArray]:
        rule, star = metric_decision(
            scaled[cand], scaled[e], gamma=gamma, beta=beta, similarity=similarity
        )
        gone = _empty() if star is None else cand[star : star + 1]
        return rule, gone

    steps = _run(pool, classifier, gather, decide, refit)
    return pool.outcome(steps, preview, None)


def nonmetric_unlearn(
    factory: ClassifierFactory,
    X: FloatArray,
    y: Sequence[int] | IntArray,
    columns: Sequence[Column],
    E_X: FloatArray,
    E_y: Sequence[int] | IntArray,
    *,
    alpha: float = ALPHA,
    scores: Sequence[float] | FloatArray | None = None,
    classifier: TransitionClassifier | None = None,
    gather: Gatherer | None = None,
    preview: bool = False,
    refit: str = "each",
) -> UnlearningOutcome:
    """Non-metric unlearning (Algorithm 3) of ``G = (X, y)`` with the corrective examples ``E``.

    Args:
        factory: returns a fresh, unfitted classifier of the kind ``C`` is.
        X: array of shape (n_g, n_features), the examples ``G``.
        y: array of shape (n_g,), their labels.
        columns: the domain of each feature.
        E_X: array of shape (n_e, n_features), the corrective examples, processed in order.
        E_y: array of shape (n_e,), their labels.
        alpha: score reduction when there is a single candidate, in (0, 1]; ``|M|`` candidates
            each lose ``alpha / |M|``.
        scores: array of shape (n_g,), starting scores of ``G`` (default all 1.0); corrective
            examples start at 1.0.
        classifier: ``C``, already fitted on ``(X, y, columns)``; default: fitted here.
        gather: candidate-gathering function; default :func:`gather_for` of the classifier.
        preview: compute what would be removed but do not fit the final classifier.
        refit: ``"each"`` or ``"on-removal"``, as for :func:`metric_unlearn`.

    Returns:
        As :func:`metric_unlearn`, plus the final scores.
    """
    alpha = _check_unit("alpha", alpha, 0.0, 1.0)
    if alpha == 0.0:
        raise HitabError("alpha must be in (0, 1], got 0.0")
    _check_refit(refit)
    pool = _Pool(factory, X, y, columns, E_X, E_y)
    score = np.ones(pool.X.shape[0])
    if scores is not None:
        start = np.asarray(scores, dtype=np.float64)
        if start.shape != (pool.n_g,) or not np.all(np.isfinite(start)):
            raise HitabError(f"scores must be finite with shape ({pool.n_g},), got {start.shape}")
        score[: pool.n_g] = start

    def decide(e: int, cand: IntArray) -> tuple[Rule, IntArray]:
        score[cand] -= alpha / cand.size
        return Rule.PUNISHED, cand[score[cand] < 0.0]

    steps = _run(pool, classifier, gather, decide, refit)
    return pool.outcome(steps, preview, score)

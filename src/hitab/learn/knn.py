"""K-nearest-neighbour transition classifier (dissertation section 2.2.3).

Training stores the examples. Distances are Euclidean over the per-column differences of
:meth:`hitab.model.features.Domain.difference`, which bring every column to a unit scale:

- continuous: ``(x - low) / (high - low)`` (not clipped: values beyond the bounds stay beyond);
- toroidal: the shorter way around the circle, ``min(|a - b|, P - |a - b|) / (P / 2)``;
- categorical and boolean: 0 when equal, 1 otherwise.

``predict_proba`` is the fraction of the ``k`` nearest training examples in each class; ties in
distance go to the lower training index. Every distance is computed elementwise, column by column,
so a row gives bit-identical results alone or inside a batch.

``predict`` is the plurality class of the ``k`` nearest (line 205); a tie in votes goes to the
tied class of the nearest of them (:func:`plurality`), so the answer does not depend on how the
classes are numbered. Weka's IBk, the usual K-NN of the dissertation's time, gives such a tie to
the first class in the data file's order (``Utils.maxIndex`` of the vote distribution).

``choose`` takes ``predict``'s class by default (``sampling="majority"``: the dissertation's
K-NN assigns "the class of the plurality of the K closest neighbors", line 205, and samples only
C4.5's leaves, line 942), or draws from the neighbours' votes (``"proportional"``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hitab.errors import FormatError, HitabError, NotFittedError
from hitab.learn.base import TransitionClassifier, format_class
from hitab.model.features import Column

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

_RENDER_MAX_EXAMPLES = 20
"""``render`` lists at most this many training examples."""


def scaled_distance_matrix(A: FloatArray, B: FloatArray, columns: Sequence[Column]) -> FloatArray:
    """Euclidean distances between rows of ``A`` and rows of ``B`` in domain-scaled units.

    Args:
        A: array of shape (n_a, n_features), toroidal columns already in ``[0, period)``.
        B: array of shape (n_b, n_features), same encoding.
        columns: the domain of each column, length n_features.

    Returns:
        array of shape (n_a, n_b).
    """
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    if A.ndim != 2 or B.ndim != 2 or A.shape[1] != B.shape[1] or A.shape[1] != len(columns):
        raise HitabError(
            f"A and B must have shapes (n, {len(columns)}), got {A.shape} and {B.shape}"
        )
    acc = np.zeros((A.shape[0], B.shape[0]))
    for j, col in enumerate(columns):
        diff = col.domain.difference(A[:, j], B[:, j])
        acc += diff * diff
    return np.sqrt(acc)


def plurality(labels: IntArray, n_classes: int) -> IntArray:
    """The plurality class of each row of neighbour labels, ties to the nearest tied neighbour.

    Args:
        labels: array of shape (n, kk), class indices of each row's neighbours, nearest first.
        n_classes: the number of classes (labels are in ``0 .. n_classes - 1``).

    Returns:
        array of shape (n,): per row, the class of the first neighbour whose class has the most
        votes.
    """
    labels = np.asarray(labels, dtype=np.intp)
    votes = (labels[:, :, None] == np.arange(n_classes)).sum(axis=1)
    top = np.take_along_axis(votes, labels, axis=1) == votes.max(axis=1, keepdims=True)
    first = np.argmax(top, axis=1)
    out: IntArray = labels[np.arange(labels.shape[0]), first]
    return out


class KNN(TransitionClassifier):
    """K-nearest-neighbour vote over domain-scaled features.

    Args:
        k: number of neighbours (uses all examples when fewer than ``k`` are stored).
        sampling: ``"majority"`` (the plurality of the neighbours) or ``"proportional"`` (drawn
            from their votes); see :data:`~hitab.learn.base.SAMPLING`.

    Attributes:
        X_: array of shape (n_train, n_features), the stored (normalised) examples.
        y_: array of shape (n_train,), their class indices into ``classes_``.
    """

    kind = "knn"
    X_: FloatArray
    y_: IntArray

    def __init__(self, *, k: int = 1, sampling: str = "majority") -> None:
        self.k = k
        self.sampling = sampling

    def _fit(self, X: FloatArray, y: IntArray) -> None:
        k = self.k
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 1:
            raise HitabError(f"k must be an integer >= 1, got {k!r}")
        self.X_ = X
        self.y_ = np.searchsorted(self.classes_, y).astype(np.intp)

    def distances(self, X: FloatArray) -> FloatArray:
        """Distances from each query row to each training example.

        Args:
            X: array of shape (n_query, n_features).

        Returns:
            array of shape (n_query, n_train).
        """
        X = self._check_X(X)
        return scaled_distance_matrix(X, self.X_, self.columns_)

    def kneighbors(self, X: FloatArray, k: int | None = None) -> IntArray:
        """Training indices of the ``k`` nearest examples, nearest first (ties: lower index).

        Args:
            X: array of shape (n_query, n_features).
            k: number of neighbours; default ``self.k``; capped at the number of examples.

        Returns:
            array of shape (n_query, min(k, n_train)).
        """
        kk = int(self.k if k is None else k)
        if kk < 1:
            raise HitabError(f"k must be >= 1, got {kk}")
        D = self.distances(X)
        kk = min(kk, D.shape[1])
        return np.argsort(D, axis=1, kind="stable")[:, :kk].astype(np.intp)

    def predict_proba(self, X: FloatArray) -> FloatArray:
        """Fraction of the k nearest examples in each class, array of shape (n, n_classes)."""
        nn = self.kneighbors(X)
        votes = (self.y_[nn][:, :, None] == np.arange(self.classes_.size)).sum(axis=1)
        proba: FloatArray = votes / float(nn.shape[1])
        return proba

    def predict(self, X: FloatArray) -> IntArray:
        """Plurality class of the k nearest examples, shape (n,); a tie in votes goes to the
        tied class of the nearest of them (:func:`plurality`), not to the lower label."""
        nn = self.kneighbors(X)
        return np.asarray(self.classes_[plurality(self.y_[nn], self.classes_.size)], np.intp)

    def responsible_examples(self, x: FloatArray) -> IntArray:
        """Training indices of the k nearest examples to ``x``, nearest first.

        Args:
            x: array of shape (n_features,).
        """
        row = np.asarray(x, dtype=np.float64)
        if row.ndim != 1:
            raise HitabError(f"x must be 1-dimensional, got shape {row.shape}")
        nearest: IntArray = self.kneighbors(row[None, :])[0]
        return nearest

    def render(self, class_names: Sequence[str] | None = None) -> str:
        """A summary: k, examples per class, and (for small sets) every example as a rule."""
        if not hasattr(self, "X_"):
            raise NotFittedError("KNN is not fitted yet; call fit first")
        n = self.X_.shape[0]
        per_class = np.bincount(self.y_, minlength=self.classes_.size)
        names = [format_class(int(c), class_names) for c in self.classes_]
        summary = ", ".join(f"{nm} {int(c)}" for nm, c in zip(names, per_class, strict=True))
        lines = [f"{self.k}-nearest neighbours over {n} examples ({summary})"]
        for i in range(min(n, _RENDER_MAX_EXAMPLES)):
            values = ", ".join(
                f"{c.name}={c.domain.format_value(float(v))}"
                for c, v in zip(self.columns_, self.X_[i], strict=True)
            )
            lines.append(f"near ({values}) -> {names[int(self.y_[i])]}")
        if n > _RENDER_MAX_EXAMPLES:
            lines.append(f"... and {n - _RENDER_MAX_EXAMPLES} more examples")
        return "\n".join(lines)

    def _state_dict(self) -> dict[str, Any]:
        return {"X": self.X_.tolist(), "y": self.y_.tolist()}

    def _load_state(self, state: dict[str, Any]) -> None:
        try:
            X = np.asarray(state["X"], dtype=np.float64)
            y = np.asarray(state["y"], dtype=np.intp)
        except (KeyError, TypeError, ValueError) as e:
            raise FormatError(f"malformed knn state: {e}") from None
        if X.ndim != 2 or X.shape[1] != self.n_features_in_ or y.shape != (X.shape[0],):
            raise FormatError(
                f"knn state must hold X of shape (n, {self.n_features_in_}) and y of shape (n,), "
                f"got {X.shape} and {y.shape}"
            )
        if y.size and (y.min() < 0 or y.max() >= self.classes_.size):
            raise FormatError(f"knn labels must index classes_ (0..{self.classes_.size - 1})")
        self.X_ = X
        self.y_ = y

"""Support-vector transition classifier: scikit-learn's ``SVC`` on a domain-aware encoding.

Features are encoded by their domains (:meth:`hitab.model.features.Domain.encode`) before
``SVC`` sees them:

- continuous: ``(x - low) / (high - low)`` (not clipped);
- toroidal: the pair ``(cos θ, sin θ) / 2`` with ``θ = 2π x / period`` (the circle centred on 0),
  so that a point and its opposite on the circle are 1 apart, like the ends of a continuous
  range, and 0 and ``period`` coincide;
- categorical: one-hot over the domain's values;
- boolean: 0 or 1.

``SVC`` is fitted once; its support vectors, dual coefficients and intercepts are then copied out
and the decision function is evaluated here in numpy (one-vs-one voting, as libsvm does). This makes
the JSON form exact and independent of scikit-learn's private attributes, and keeps single rows
bit-identical to the same rows in a batch. The tests check that the numpy evaluation agrees with
``SVC.predict``.

``predict_proba`` is each class's share of the one-vs-one votes (no Platt scaling, which would
need ``SVC``'s internal cross-validation, random and slow, for a few dozen examples); ``predict``
is the class with most votes (ties to the lower class), as libsvm's. ``choose`` takes that class
by default (``sampling="majority"``: the dissertation samples only C4.5's leaves, line 942, and
a vote share is no probability), or draws from the vote shares (``"proportional"``; with two
classes there is one machine, so that is the majority too). With a single class in the
training data (``SVC`` cannot fit one class) it always predicts that class.

Far outside its training range, an RBF machine's kernel values all vanish, so its decision
values are its intercepts alone: it predicts one fixed class there, the *intercept class*
(:meth:`SVM.intercept_class`), whatever the direction (``tests/learn/test_sampling_rules.py``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hitab.errors import FormatError, HitabError, NotFittedError
from hitab.learn.base import TransitionClassifier, format_class
from hitab.model.features import Column
from hitab.model.features import encode as encode_columns

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

_POLY_DEGREE = 3
"""``SVC``'s default degree for the polynomial kernel (coef0 is 0 for poly and sigmoid)."""


def encode(X: FloatArray, columns: Sequence[Column]) -> FloatArray:
    """The numeric encoding the SVM works on: :func:`hitab.model.features.encode` with the
    toroidal circles centred on 0 (where the machines, and their saved support vectors, live).

    Args:
        X: array of shape (n, n_features), toroidal columns in ``[0, period)``.
        columns: the domain of each column.

    Returns:
        array of shape (n, n_encoded): one column per continuous or boolean feature, two per
        toroidal feature, one per value for each categorical feature.
    """
    return encode_columns(X, columns, circle_centre=0.0)


def _dot(A: FloatArray, B: FloatArray) -> FloatArray:
    """Array of shape (n_a, n_b): row dot products, summed column by column (batch-stable)."""
    acc = np.zeros((A.shape[0], B.shape[0]))
    for d in range(A.shape[1]):
        acc += A[:, d, None] * B[None, :, d]
    return acc


def _sqdist(A: FloatArray, B: FloatArray) -> FloatArray:
    acc = np.zeros((A.shape[0], B.shape[0]))
    for d in range(A.shape[1]):
        diff = A[:, d, None] - B[None, :, d]
        acc += diff * diff
    return acc


_KERNELS: dict[str, Callable[[FloatArray, FloatArray, float], FloatArray]] = {
    "linear": lambda A, B, g: _dot(A, B),
    "rbf": lambda A, B, g: np.exp(-g * _sqdist(A, B)),
    "poly": lambda A, B, g: (g * _dot(A, B)) ** _POLY_DEGREE,
    "sigmoid": lambda A, B, g: np.tanh(g * _dot(A, B)),
}
"""``kernel`` option -> kernel matrix ``k(A, B, gamma)`` with ``SVC``'s default degree and coef0."""


class SVM(TransitionClassifier):
    """Support vector machine (C-SVC, one-vs-one) on domain-scaled features.

    Args:
        C: soft-margin penalty, > 0.
        kernel: ``"rbf"``, ``"linear"``, ``"poly"`` (degree 3) or ``"sigmoid"``.
        gamma: kernel coefficient: ``"scale"`` (``1 / (n_encoded * var(encoded X))``, as
            ``SVC``), ``"auto"`` (``1 / n_encoded``) or a positive number.
        sampling: ``"majority"`` (the voted class) or ``"proportional"`` (drawn from the vote
            shares); see :data:`~hitab.learn.base.SAMPLING`.

    Attributes:
        gamma_: the numeric gamma actually used.
        support_indices_: array of shape (n_sv,), training indices of the support vectors.
        support_vectors_: array of shape (n_sv, n_encoded), encoded support vectors.
        support_class_: array of shape (n_sv,), class index (into ``classes_``) of each.
        pairs_: array of shape (n_pairs, 2), class-index pairs ``(i, j)``, ``i < j``, in libsvm
            order; column ``p`` of :meth:`decision_margin` belongs to ``pairs_[p]``.
        pair_coef_: array of shape (n_pairs, n_sv), dual coefficients of each pairwise machine.
        pair_intercept_: array of shape (n_pairs,).
        n_train_: number of training examples.
    """

    kind = "svm"
    gamma_: float
    support_indices_: IntArray
    support_vectors_: FloatArray
    support_class_: IntArray
    pairs_: IntArray
    pair_coef_: FloatArray
    pair_intercept_: FloatArray
    n_train_: int

    def __init__(
        self,
        *,
        C: float = 1.0,
        kernel: str = "rbf",
        gamma: str | float = "scale",
        sampling: str = "majority",
    ) -> None:
        self.C = C
        self.kernel = kernel
        self.gamma = gamma
        self.sampling = sampling

    def _check_params(self) -> None:
        c = self.C
        if isinstance(c, bool) or not isinstance(c, int | float) or not c > 0:
            raise HitabError(f"C must be a positive number, got {c!r}")
        if self.kernel not in _KERNELS:
            raise HitabError(
                f"unknown kernel {self.kernel!r}, expected one of: {', '.join(_KERNELS)}"
            )
        g = self.gamma
        if isinstance(g, str):
            if g not in ("scale", "auto"):
                raise HitabError(f"gamma must be 'scale', 'auto' or a positive number, got {g!r}")
        elif isinstance(g, bool) or not isinstance(g, int | float) or not g > 0:
            raise HitabError(f"gamma must be 'scale', 'auto' or a positive number, got {g!r}")

    def _fit(self, X: FloatArray, y: IntArray) -> None:
        from sklearn.svm import SVC  # imported here: sklearn's import time would slow every CLI

        self._check_params()
        yi = np.searchsorted(self.classes_, y).astype(np.intp)
        E = encode(X, self.columns_)
        self.n_train_ = X.shape[0]
        self.gamma_ = self._gamma_value(E)
        n_classes = self.classes_.size
        if n_classes == 1:
            empty = np.zeros(0, dtype=np.intp)
            self._set_machine(
                empty, np.zeros((0, E.shape[1])), empty, np.zeros((0, 0)), np.zeros(0)
            )
            return
        svc = SVC(
            C=float(self.C),
            kernel=self.kernel,
            gamma=self.gamma_,
            degree=_POLY_DEGREE,
            coef0=0.0,
            decision_function_shape="ovo",
        )
        svc.fit(E, yi)
        support = np.asarray(svc.support_, dtype=np.intp)
        n_support = np.asarray(svc.n_support_, dtype=np.intp)
        dual = np.asarray(svc.dual_coef_, dtype=np.float64)
        intercept = np.asarray(svc.intercept_, dtype=np.float64)
        if n_classes == 2:
            # For two classes sklearn negates its public coefficients relative to libsvm; undo it
            # so that every pair uses libsvm's orientation (positive votes for the first class).
            dual, intercept = -dual, -intercept
        sv_class = np.repeat(np.arange(n_classes), n_support)
        pairs = [(i, j) for i in range(n_classes) for j in range(i + 1, n_classes)]
        coef = np.zeros((len(pairs), support.size))
        for p, (i, j) in enumerate(pairs):
            in_i, in_j = sv_class == i, sv_class == j
            coef[p, in_i] = dual[j - 1, in_i]
            coef[p, in_j] = dual[i, in_j]
        self._set_machine(support, E[support], sv_class, coef, intercept)

    def _gamma_value(self, E: FloatArray) -> float:
        if isinstance(self.gamma, str):
            n_enc = max(int(E.shape[1]), 1)
            if self.gamma == "auto":
                return 1.0 / n_enc
            var = float(E.var()) if E.size else 0.0
            return 1.0 / (n_enc * var) if var != 0.0 else 1.0
        return float(self.gamma)

    def _set_machine(
        self,
        support: IntArray,
        vectors: FloatArray,
        sv_class: IntArray,
        coef: FloatArray,
        intercept: FloatArray,
    ) -> None:
        n_classes = self.classes_.size
        self.support_indices_ = support
        self.support_vectors_ = vectors
        self.support_class_ = sv_class
        self.pairs_ = np.array(
            [(i, j) for i in range(n_classes) for j in range(i + 1, n_classes)], dtype=np.intp
        ).reshape(-1, 2)
        self.pair_coef_ = coef
        self.pair_intercept_ = intercept

    def decision_margin(self, X: FloatArray) -> FloatArray:
        """Decision values of the pairwise machines, libsvm orientation.

        Column ``p`` is ``f_p(x) = sum_s coef[p, s] k(sv_s, x) + b_p`` for the pair
        ``pairs_[p] = (i, j)``: positive votes for class index ``i``, otherwise for ``j``. The
        margin of that machine is ``|f_p| <= 1``; widening it by a factor ``tau`` means
        ``|f_p| <= tau``. For two classes this is the negative of ``SVC.decision_function``.

        Args:
            X: array of shape (n, n_features).

        Returns:
            array of shape (n, n_pairs) (no columns with a single class).
        """
        X = self._check_X(X)
        E = encode(X, self.columns_)
        K = _KERNELS[self.kernel](E, self.support_vectors_, self.gamma_)
        dec: FloatArray = (K[:, None, :] * self.pair_coef_[None, :, :]).sum(axis=2)
        return dec + self.pair_intercept_

    def _votes(self, dec: FloatArray) -> IntArray:
        """Votes per class of the machines' decision values ``dec`` (:meth:`decision_margin`)."""
        votes = np.zeros((dec.shape[0], self.classes_.size), dtype=np.intp)
        for p, (i, j) in enumerate(self.pairs_):
            first = dec[:, p] > 0
            votes[:, i] += first
            votes[:, j] += ~first
        return votes

    def predict_proba(self, X: FloatArray) -> FloatArray:
        """Each class's share of the one-vs-one votes, shape (n, n_classes) (with a single
        class, 1: it has no machine)."""
        votes = self._votes(self.decision_margin(X))
        if self.classes_.size == 1:
            return np.ones((votes.shape[0], 1))
        shares: FloatArray = votes / float(self.pairs_.shape[0])
        return shares

    def intercept_class(self) -> int:
        """The class the machines vote for when every kernel value is 0 (decision values are
        the intercepts): what an RBF machine predicts far outside its training range."""
        if not hasattr(self, "support_indices_"):
            raise NotFittedError("SVM is not fitted yet; call fit first")
        votes = self._votes(self.pair_intercept_[None, :])
        return int(self.classes_[int(np.argmax(votes[0]))])

    def responsible_examples(self, x: FloatArray) -> IntArray:
        """Sorted training indices of the support vectors of the class predicted for ``x``.

        With a single training class every training example is returned.

        Args:
            x: array of shape (n_features,).
        """
        row = np.asarray(x, dtype=np.float64)
        if row.ndim != 1:
            raise HitabError(f"x must be 1-dimensional, got shape {row.shape}")
        proba = self.predict_proba(row[None, :])
        if self.classes_.size == 1:
            return np.arange(self.n_train_, dtype=np.intp)
        winner = int(np.argmax(proba[0]))
        return np.sort(self.support_indices_[self.support_class_ == winner])

    def render(self, class_names: Sequence[str] | None = None) -> str:
        """A summary: kernel, C, gamma and support vectors per class."""
        if not hasattr(self, "support_indices_"):
            raise NotFittedError("SVM is not fitted yet; call fit first")
        names = [format_class(int(c), class_names) for c in self.classes_]
        if self.classes_.size == 1:
            return f"always -> {names[0]}  (single class, {self.n_train_} examples)"
        per = np.bincount(self.support_class_, minlength=self.classes_.size)
        sv = ", ".join(f"{nm} {int(c)}" for nm, c in zip(names, per, strict=True))
        cols = ", ".join(c.name for c in self.columns_)
        return (
            f"SVM ({self.kernel} kernel, C={self.C}, gamma={self.gamma_:.4g}) over "
            f"{self.n_train_} examples of ({cols})\n"
            f"support vectors: {sv}\n"
            f"classes: {', '.join(names)}"
        )

    def _state_dict(self) -> dict[str, Any]:
        return {
            "gamma": self.gamma_,
            "n_train": self.n_train_,
            "support": self.support_indices_.tolist(),
            "support_vectors": self.support_vectors_.tolist(),
            "support_class": self.support_class_.tolist(),
            "coef": self.pair_coef_.tolist(),
            "intercept": self.pair_intercept_.tolist(),
        }

    def _load_state(self, state: dict[str, Any]) -> None:
        try:
            gamma = float(state["gamma"])
            n_train = int(state["n_train"])
            support = np.asarray(state["support"], dtype=np.intp)
            vectors = np.asarray(state["support_vectors"], dtype=np.float64)
            sv_class = np.asarray(state["support_class"], dtype=np.intp)
            coef = np.asarray(state["coef"], dtype=np.float64)
            intercept = np.asarray(state["intercept"], dtype=np.float64)
        except (KeyError, TypeError, ValueError) as e:
            raise FormatError(f"malformed svm state: {e}") from None
        n_sv = support.shape[0]
        n_classes = self.classes_.size
        n_pairs = n_classes * (n_classes - 1) // 2
        n_enc = encode(np.zeros((0, self.n_features_in_)), self.columns_).shape[1]
        vectors = vectors.reshape(n_sv, n_enc) if vectors.size == n_sv * n_enc else vectors
        coef = coef.reshape(n_pairs, n_sv) if coef.size == n_pairs * n_sv else coef
        expected = ((n_sv, n_enc), (n_sv,), (n_pairs, n_sv), (n_pairs,))
        got = (vectors.shape, sv_class.shape, coef.shape, intercept.shape)
        if got != expected:
            raise FormatError(f"svm state arrays have shapes {got}, expected {expected}")
        self.gamma_ = gamma
        self.n_train_ = n_train
        self._set_machine(support, vectors, sv_class, coef, intercept)

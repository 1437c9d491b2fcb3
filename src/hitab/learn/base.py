"""The transition-classifier protocol shared by C4.5, K-NN and SVM.

Conventions follow scikit-learn's estimator contract: hyperparameters are keyword-only arguments of
``__init__`` stored verbatim; ``fit(X, y, columns=None)`` returns ``self``; learned state has a
trailing underscore (``classes_``, ``tree_``). On top of that HiTAB needs:

- ``columns``: the domain of each feature column (continuous, toroidal, categorical, boolean), so a
  classifier can split arcs, wrap distances and treat categories as categories;
- ``choose(X, u)``: the next state, by the classifier's ``sampling`` rule (:data:`SAMPLING`):
  drawn from ``predict_proba`` with caller-supplied uniforms, so that the vectorised runtime and
  the reference interpreter (which use the same uniforms) make the same draws whether rows come
  in a batch or one at a time, or the most probable class;
- ``to_dict`` / ``from_dict``: the fitted classifier as JSON-able data;
- ``render(class_names)``: readable rules, e.g. ``distance-to(home) <= 4.9 -> Release``;
- ``responsible_examples(x)``: indices of the training examples that produced the decision for one
  feature vector (used by unlearning).

Labels ``y`` are non-negative integers (state indices). ``classes_`` is the sorted array of labels
seen in training; ``predict_proba`` columns follow ``classes_``.
"""

from __future__ import annotations

import inspect
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any, ClassVar, TypeVar

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError, NotFittedError
from hitab.model.features import Column, Domain, FeatureKind, default_columns

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

C = TypeVar("C", bound="TransitionClassifier")

SAMPLING = ("proportional", "majority")
"""How :meth:`TransitionClassifier.choose` picks the next state: ``"proportional"`` draws it from
``predict_proba`` (row ``i`` takes the first class whose cumulative probability exceeds
``u[i]``); ``"majority"`` takes ``predict``, the most probable class (a tie broken as the
classifier's ``predict`` breaks it), whatever the uniforms. Each classifier takes it as its
keyword-only hyperparameter ``sampling``; its default is the classifier's (``docs/model.md``,
Transition classifiers)."""


class TransitionClassifier(ABC):
    """Base class of every transition classifier.

    Subclasses implement :meth:`_fit`, :meth:`predict_proba`, :meth:`_state_dict`,
    :meth:`_load_state`, :meth:`render` and :meth:`responsible_examples`. The template methods
    :meth:`fit` and :meth:`sample` should not be overridden, nor :meth:`predict` except to break
    ties otherwise (K-NN gives a tie to the nearest tied neighbour's class). :meth:`choose` may
    be, for speed, by a subclass that makes the same draws from the same uniforms (C4.5 reads
    precomputed leaf distributions; the runtime's hand-coded policies evaluate their rule
    directly): the runtimes rely on it drawing row by row exactly as in a batch.
    """

    kind: ClassVar[str]
    """Registry name used in files (``"c45"``, ``"knn"``, ``"svm"``)."""
    sampling: str = "proportional"
    """The :data:`SAMPLING` rule of :meth:`choose`; the built-in classifiers set it in
    ``__init__`` (a classifier without the hyperparameter draws from ``predict_proba``)."""

    classes_: IntArray
    columns_: list[Column]
    n_features_in_: int

    def get_params(self) -> dict[str, Any]:
        """The hyperparameters, read back from ``__init__``'s keyword-only arguments."""
        sig = inspect.signature(type(self).__init__)
        return {
            name: getattr(self, name)
            for name, p in sig.parameters.items()
            if p.kind is inspect.Parameter.KEYWORD_ONLY
        }

    def clone(self: C) -> C:
        """An unfitted copy with the same hyperparameters."""
        return type(self)(**self.get_params())

    def fit(
        self: C, X: FloatArray, y: Sequence[int] | IntArray, columns: Sequence[Column] | None = None
    ) -> C:
        """Learn from examples.

        Args:
            X: array of shape (n_examples, n_features).
            y: array of shape (n_examples,), non-negative integer labels.
            columns: the domain of each column; default: all continuous, bounded by the data.

        Returns:
            self.
        """
        X = np.asarray(X, dtype=np.float64)
        y_arr = np.asarray(y)
        if X.ndim != 2:
            raise HitabError(f"X must be 2-dimensional, got shape {X.shape}")
        if y_arr.shape != (X.shape[0],):
            raise HitabError(f"y must have shape ({X.shape[0]},), got {y_arr.shape}")
        if X.shape[0] == 0:
            raise HitabError("cannot fit a classifier on zero examples")
        if not np.all(np.isfinite(X)):
            raise HitabError("X contains NaN or infinite values")
        if y_arr.dtype.kind not in "iu" or (y_arr.size and y_arr.min() < 0):
            raise HitabError("y must hold non-negative integer labels")
        cols = list(columns) if columns is not None else default_columns(X)
        if len(cols) != X.shape[1]:
            raise HitabError(f"got {len(cols)} columns for X with {X.shape[1]} features")
        self._check_sampling()
        X = X.copy()
        for j, c in enumerate(cols):
            X[:, j] = c.domain.normalise(X[:, j])
        self.columns_ = cols
        self.n_features_in_ = X.shape[1]
        self.classes_ = np.unique(y_arr).astype(np.intp)
        self._fit(X, y_arr.astype(np.intp))
        return self

    def _check_sampling(self) -> None:
        if self.sampling not in SAMPLING:
            raise HitabError(
                f"unknown sampling {self.sampling!r}, expected one of: {', '.join(SAMPLING)}"
            )

    def _check_X(self, X: FloatArray) -> FloatArray:  # noqa: N802 - sklearn spelling of X
        if not hasattr(self, "classes_"):
            raise NotFittedError(f"{type(self).__name__} is not fitted yet; call fit first")
        X = np.asarray(X, dtype=np.float64)
        if X.ndim != 2 or X.shape[1] != self.n_features_in_:
            raise HitabError(f"X must have shape (n, {self.n_features_in_}), got {X.shape}")
        if not np.isfinite(X).all():
            raise HitabError("X contains NaN or infinite values")
        if any(c.kind is FeatureKind.TOROIDAL for c in self.columns_):
            X = X.copy()
            for j, c in enumerate(self.columns_):
                X[:, j] = c.domain.normalise(X[:, j])
        return X

    @abstractmethod
    def _fit(self, X: FloatArray, y: IntArray) -> None:
        """Learn from validated, normalised data (``columns_`` and ``classes_`` are set)."""

    @abstractmethod
    def predict_proba(self, X: FloatArray) -> FloatArray:
        """Class probabilities, array of shape (n, len(classes_)); rows sum to 1."""

    def predict(self, X: FloatArray) -> IntArray:
        """Most probable class per row (ties go to the smaller label), shape (n,)."""
        proba = self.predict_proba(X)
        return np.asarray(self.classes_[np.argmax(proba, axis=1)], dtype=np.intp)

    @property
    def ignores_u(self) -> bool:
        """Whether :meth:`choose` is a function of ``X`` alone (``sampling="majority"``, or
        every row has one sure class).

        The vectorised runtime then skips a node whose agents, states and features are those of
        a step at which nothing changed. True under majority sampling; otherwise False unless a
        subclass knows better.
        """
        return self.sampling == "majority"

    def choose(self, X: FloatArray, u: FloatArray) -> IntArray:
        """One class per row by the :data:`SAMPLING` rule, using the given uniforms.

        Proportional: row ``i`` gets the first class whose cumulative probability exceeds
        ``u[i]``. Majority: ``predict(X)``. With the same ``u``, batch and row-by-row calls agree
        exactly.

        Args:
            X: array of shape (n, n_features).
            u: array of shape (n,), uniforms in [0, 1).
        """
        u = np.asarray(u, dtype=np.float64)
        if self.sampling == "majority":
            pick = self.predict(X)
            if u.shape != pick.shape:
                raise HitabError(f"u must have shape {pick.shape}, got {u.shape}")
            return pick
        proba = self.predict_proba(X)
        if u.shape != (proba.shape[0],):
            raise HitabError(f"u must have shape ({proba.shape[0]},), got {u.shape}")
        cum = np.cumsum(proba, axis=1)
        # Guard against rounding: the last cumulative value is treated as exactly 1.
        cum[:, -1] = np.inf
        pick = np.argmax(cum > u[:, None], axis=1)
        return np.asarray(self.classes_[pick], dtype=np.intp)

    def sample(self, X: FloatArray, rng: np.random.Generator) -> IntArray:
        """One class per row by :meth:`choose`, with uniforms drawn from ``rng``."""
        X = np.asarray(X, dtype=np.float64)
        return self.choose(X, np.asarray(rng.random(X.shape[0]), dtype=np.float64))

    @abstractmethod
    def render(self, class_names: Sequence[str] | None = None) -> str:
        """Readable rules, one per line, e.g. ``distance-to(home) <= 4.9 -> Release``."""

    @abstractmethod
    def responsible_examples(self, x: FloatArray) -> IntArray:
        """Indices (into the training set) of the examples behind the decision for ``x``.

        Args:
            x: array of shape (n_features,).
        """

    @abstractmethod
    def _state_dict(self) -> dict[str, Any]:
        """The learned state as JSON-able data (without hyperparameters, columns or classes)."""

    @abstractmethod
    def _load_state(self, state: dict[str, Any]) -> None:
        """Restore the learned state written by :meth:`_state_dict`."""

    def to_dict(self) -> dict[str, Any]:
        """The classifier (hyperparameters and, when fitted, learned state) as JSON-able data."""
        d: dict[str, Any] = {"type": self.kind, "params": self.get_params()}
        if hasattr(self, "classes_"):
            d["columns"] = [{"name": c.name, **c.domain.to_dict()} for c in self.columns_]
            d["classes"] = [int(c) for c in self.classes_]
            d["state"] = self._state_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TransitionClassifier:
        """Rebuild a classifier written by :meth:`to_dict` (dispatching on ``type``)."""
        from hitab.learn.fitting import make_classifier  # the registry imports this module

        clf = make_classifier(d.get("type", ""), **d.get("params", {}))
        if "state" in d:
            clf.columns_ = [
                Column(c["name"], Domain.from_dict({k: v for k, v in c.items() if k != "name"}))
                for c in d["columns"]
            ]
            clf.n_features_in_ = len(clf.columns_)
            clf.classes_ = np.asarray(d["classes"], dtype=np.intp)
            clf._check_sampling()
            clf._load_state(d["state"])
        return clf


def format_class(label: int, class_names: Sequence[str] | None) -> str:
    """Name of a class label for rendering."""
    if class_names is not None and 0 <= label < len(class_names):
        return class_names[label]
    return str(label)

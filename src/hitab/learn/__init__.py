"""Transition classifiers: C4.5 (the default), K-NN and SVM behind one protocol.

``make_classifier("c45", min_samples_leaf=1)`` builds a classifier from its registry name, as the
automaton files spell it.
"""

from __future__ import annotations

from typing import Any

from hitab.errors import HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.c45 import C45
from hitab.learn.knn import KNN
from hitab.learn.svm import SVM

CLASSIFIERS: dict[str, type[TransitionClassifier]] = {"c45": C45, "knn": KNN, "svm": SVM}
"""Registry: file name of each classifier type -> class."""


def make_classifier(kind: str, **params: Any) -> TransitionClassifier:
    """Build an unfitted classifier from its registry name and hyperparameters.

    Raises:
        HitabError: unknown type or hyperparameter.
    """
    if kind not in CLASSIFIERS:
        raise HitabError(
            f"unknown classifier type {kind!r}, expected one of: {', '.join(sorted(CLASSIFIERS))}"
        )
    cls = CLASSIFIERS[kind]
    try:
        return cls(**params)
    except TypeError as e:
        raise HitabError(f"bad hyperparameters for classifier {kind!r}: {e}") from None


__all__ = ["C45", "CLASSIFIERS", "KNN", "SVM", "TransitionClassifier", "make_classifier"]

"""Transition classifiers: C4.5 (the default), K-NN and SVM behind one protocol.

``make_classifier("c45", min_samples_leaf=1)`` builds a classifier from its registry name, as the
automaton files spell it; :func:`fit_transitions` fits one per state of an automaton.
"""

from __future__ import annotations

from hitab.learn.base import TransitionClassifier
from hitab.learn.c45 import C45
from hitab.learn.fitting import (
    check_spec,
    classifier_for,
    classifier_types,
    fit_transitions,
    make_classifier,
    register_classifier,
)
from hitab.learn.knn import KNN
from hitab.learn.svm import SVM

for _cls in (C45, KNN, SVM):
    register_classifier(_cls)

__all__ = [
    "C45",
    "KNN",
    "SVM",
    "TransitionClassifier",
    "check_spec",
    "classifier_for",
    "classifier_types",
    "fit_transitions",
    "make_classifier",
    "register_classifier",
]

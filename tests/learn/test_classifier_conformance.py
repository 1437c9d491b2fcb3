"""Every registered classifier passes every conformance check of ``hitab.learn.checks``."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from hitab.learn import C45, KNN, SVM, TransitionClassifier, classifier_types
from hitab.learn.checks import (
    CLASSIFIER_CHECKS,
    ClassifierCheckError,
    check_classifier,
    check_hyperparameters,
    check_ignores_u,
    check_predict_proba,
)

# Default hyperparameters of every registered classifier, plus the variants the project uses.
FACTORIES: dict[str, Callable[[], TransitionClassifier]] = {
    "c45": C45,
    "c45-pep": lambda: C45(pruning="pep"),
    "c45-shallow": lambda: C45(min_samples_leaf=3, max_depth=2),
    "c45-majority": lambda: C45(sampling="majority"),
    "knn": KNN,
    "knn-3": lambda: KNN(k=3),
    "knn-3-proportional": lambda: KNN(k=3, sampling="proportional"),
    "svm": SVM,
    "svm-linear": lambda: SVM(kernel="linear", C=10.0),
    "svm-proportional": lambda: SVM(sampling="proportional"),
}


@pytest.mark.parametrize("check", CLASSIFIER_CHECKS, ids=lambda c: c.__name__)
@pytest.mark.parametrize("name", sorted(FACTORIES))
def test_classifier_passes_check(name: str, check: Callable[[Any], None]) -> None:
    check(FACTORIES[name])


def test_every_registered_classifier_is_checked() -> None:
    covered = {type(factory()).kind for factory in FACTORIES.values()}
    assert covered == set(classifier_types())
    for kind, cls in classifier_types().items():
        assert cls.kind == kind
        assert kind in FACTORIES, f"add the default {cls.__name__} to FACTORIES"


def test_check_classifier_runs_everything() -> None:
    check_classifier(KNN)


class _UnnormalisedKNN(KNN):
    """Breaks the protocol: probabilities that do not sum to 1."""

    def predict_proba(self, X: np.ndarray) -> np.ndarray:
        return super().predict_proba(X) * 2.0


class _PositionalKNN(KNN):
    """Breaks the protocol: a positional hyperparameter."""

    def __init__(self, k: int = 1) -> None:
        super().__init__(k=k)


class _LyingKNN(KNN):
    """Breaks the protocol: claims to ignore the uniforms while drawing with them."""

    @property
    def ignores_u(self) -> bool:
        return True


def test_checks_catch_broken_classifiers() -> None:
    with pytest.raises(ClassifierCheckError, match="changed with the uniforms"):
        check_ignores_u(lambda: _LyingKNN(k=5, sampling="proportional"))
    with pytest.raises(ClassifierCheckError, match="expected"):
        check_predict_proba(_UnnormalisedKNN)
    with pytest.raises(ClassifierCheckError, match="KEYWORD_ONLY"):
        check_hyperparameters(_PositionalKNN)
    with pytest.raises(ClassifierCheckError, match="check_predict_proba"):
        check_classifier(_UnnormalisedKNN)

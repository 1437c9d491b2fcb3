"""The classifier registry and the fitting of an automaton's transitions.

The model names a classifier by a :class:`~hitab.model.automaton.ClassifierSpec` (its registry
name and hyperparameters, as the automaton files spell them); this module turns specs into
classifiers and fits one per state of an automaton from its examples. Keeping both here, and
not in the model, is what lets the model stay below the learners in the layering.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hitab.errors import DefinitionError, HitabError
from hitab.learn.base import TransitionClassifier
from hitab.model.automaton import Automaton, Catalog, ClassifierSpec
from hitab.model.features import Column, Domain

_REGISTRY: dict[str, type[TransitionClassifier]] = {}


def register_classifier(cls: type[TransitionClassifier]) -> type[TransitionClassifier]:
    """Make ``cls`` available under its :attr:`~TransitionClassifier.kind` (usable as a
    decorator); the built-in C4.5, K-NN and SVM are registered on import."""
    _REGISTRY[cls.kind] = cls
    return cls


def unregister_classifier(kind: str) -> None:
    """Forget the classifier registered under ``kind`` (tests use this)."""
    _REGISTRY.pop(kind, None)


def classifier_types() -> dict[str, type[TransitionClassifier]]:
    """Registry: file name of each classifier type -> class."""
    return dict(_REGISTRY)


def make_classifier(kind: str, **params: Any) -> TransitionClassifier:
    """Build an unfitted classifier from its registry name and hyperparameters.

    Raises:
        HitabError: unknown type or hyperparameter.
    """
    cls = _REGISTRY.get(kind)
    if cls is None:
        raise HitabError(
            f"unknown classifier type {kind!r}, expected one of: {', '.join(sorted(_REGISTRY))}"
        )
    try:
        return cls(**params)
    except TypeError as e:
        raise HitabError(f"bad hyperparameters for classifier {kind!r}: {e}") from None


def classifier_for(spec: ClassifierSpec) -> TransitionClassifier:
    """An unfitted classifier as ``spec`` describes it."""
    return make_classifier(spec.type, **dict(spec.params))


def check_spec(spec: ClassifierSpec) -> None:
    """Reject an unknown classifier type or bad hyperparameters now, with a clear message.

    Classifiers check their hyperparameters when fitted, so a document whose states have no
    examples yet would otherwise carry a bad value unnoticed: fit once on two probe rows.

    Raises:
        HitabError: the message names the classifier type and the problem.
    """
    clf = classifier_for(spec)
    try:
        clf.fit(
            np.array([[0.0], [1.0]]), np.array([0, 1]), [Column("probe", Domain.continuous(0, 1))]
        )
    except HitabError as e:
        raise HitabError(f"classifier {spec.type!r}: {e}") from None
    except (TypeError, ValueError) as e:
        raise HitabError(f"classifier {spec.type!r} has bad hyperparameters: {e}") from None


def fit_transitions(catalog: Catalog, a: Automaton) -> dict[str, TransitionClassifier]:
    """Fit one classifier per state of ``a`` that has outgoing examples.

    States without examples get no classifier and stay where they are. The result is kept in
    ``catalog.memo`` while ``a`` is the catalog's own version of that automaton (adding a new
    version drops it).

    Raises:
        DefinitionError: a state's examples cannot be learned (the message names the state).
    """
    key = ("transitions", a.name, id(a))
    cached = catalog.memo.get(key)
    if cached is not None:
        out: dict[str, TransitionClassifier] = cached
        return out
    cols = catalog.columns(a)
    out = {}
    for s in a.states:
        X, y, _ = catalog.training_set(a, s.name)
        if len(y):
            try:
                out[s.name] = classifier_for(a.classifier).fit(X, y, cols)
            except DefinitionError:
                raise
            except ValueError as e:
                raise DefinitionError(
                    f"automaton {a.name!r}: cannot learn transitions of state {s.name!r}: {e}"
                ) from None
    if catalog.automata.get(a.name) is a:
        catalog.memo[key] = out
    return out

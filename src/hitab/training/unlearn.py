"""Corrections for a trained automaton: unlearning (dissertation chapter 5) for one state.

A demonstrator who sees an automaton leave a state the wrong way gives *corrective examples* for
that state: what it should have done. :func:`apply_corrections` runs metric or non-metric
unlearning (:mod:`hitab.learn.unlearning`) on the state's transition classifier, and returns which
of the automaton's examples are judged bad and removed, plus the automaton with those examples
removed and the corrective ones added. With ``preview=True`` it only reports what would be
removed, so a user interface can show the examples and ask before changing anything.

This is the entry point for a training session::

    result = apply_corrections(automaton, catalog, "go", corrections, preview=True)
    for r in result.removed:                 # show what would go
        print(r.index, r.example)
    if user_agrees:
        result = apply_corrections(automaton, catalog, "go", corrections)
        catalog.add(result.automaton, replace=True)

Both calls are deterministic, so the applied result removes exactly what the preview showed.
Nothing is modified in place: automata are immutable, and the catalog is only changed by the
caller's ``catalog.add``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hitab.errors import DefinitionError, HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.fitting import classifier_for
from hitab.learn.unlearning import (
    UnlearningOutcome,
    UnlearningStep,
    gather_for,
    metric_unlearn,
    nonmetric_unlearn,
)
from hitab.model.automaton import Automaton, Catalog, Example

METHODS = ("metric", "nonmetric")
"""Unlearning methods :func:`apply_corrections` accepts."""

_PARAMS = {
    "metric": ("gamma", "beta", "similarity", "mu", "tau", "refit"),
    "nonmetric": ("alpha", "mu", "tau", "refit"),
}
"""Keyword parameters each method accepts (``mu`` and ``tau`` go to candidate gathering)."""


@dataclass(frozen=True)
class RemovedExample:
    """An example of the automaton that unlearning removes.

    Attributes:
        index: its index in ``automaton.examples``.
        example: the example.
    """

    index: int
    example: Example


@dataclass(frozen=True)
class UnlearningResult:
    """What :func:`apply_corrections` did (or, in preview, would do).

    Attributes:
        state: the state whose transitions were corrected.
        method: ``"metric"`` or ``"nonmetric"``.
        preview: True if nothing was applied.
        removed: the automaton's examples judged bad, in the order unlearning removed them.
        dropped_corrective: indices into the corrective examples of those that a later
            corrective example of the same batch unlearned again (they are not added).
        automaton: the corrected automaton (examples removed, corrective examples appended);
            ``None`` in preview.
        classifier: the state's new transition classifier (what ``Catalog.learn`` would fit for
            the corrected automaton); ``None`` in preview or when the state has no examples left.
        steps: per corrective example, which rule decided and the candidates considered (indices
            as in :class:`~hitab.learn.unlearning.UnlearningOutcome`: the state's examples in
            order, then the corrective examples).
    """

    state: str
    method: str
    preview: bool
    removed: tuple[RemovedExample, ...]
    dropped_corrective: tuple[int, ...]
    automaton: Automaton | None
    classifier: TransitionClassifier | None
    steps: tuple[UnlearningStep, ...]

    @property
    def removed_indices(self) -> tuple[int, ...]:
        """Indices in ``automaton.examples`` of the removed examples, ascending."""
        return tuple(sorted(r.index for r in self.removed))


def apply_corrections(
    automaton: Automaton,
    catalog: Catalog,
    state: str,
    corrective_examples: Sequence[Example],
    method: str = "metric",
    preview: bool = False,
    **params: Any,
) -> UnlearningResult:
    """Unlearn bad examples of one state with a batch of corrective examples.

    The state's examples (those whose ``from_state`` is ``state``) are the data set ``G``; its
    classifier is rebuilt from them with the automaton's classifier spec. Each corrective example,
    in order, that the classifier gets wrong gathers candidate examples (K-NN, C4.5 or SVM
    gathering, by the spec's type) and the method decides which to delete; the corrective example
    is then added. Examples of other states are never touched.

    Args:
        automaton: the trained automaton (not modified).
        catalog: resolves the automaton's features (their domains scale the data).
        state: the state to correct.
        corrective_examples: examples with ``from_state == state``, each holding a value for
            every feature of the automaton; processed in order.
        method: ``"metric"`` (Algorithm 2) or ``"nonmetric"`` (Algorithm 3).
        preview: only report what would be removed (``automaton`` and ``classifier`` of the
            result are ``None``).
        **params: method parameters: ``gamma``, ``beta``, ``similarity`` (metric); ``alpha``
            (non-metric); ``mu`` (K-NN), ``tau`` (SVM) and ``refit`` (both). Defaults are the
            dissertation's (see :mod:`hitab.learn.unlearning`).

    Returns:
        The removed examples and, unless ``preview``, the corrected automaton.

    Raises:
        HitabError: unknown method or parameter, or a classifier type without gathering.
        DefinitionError: unknown state, a corrective example for another state, to an unknown
            state, or lacking a feature value.
    """
    if method not in METHODS:
        raise HitabError(
            f"unknown unlearning method {method!r}, expected one of: {', '.join(METHODS)}"
        )
    unknown = sorted(set(params) - set(_PARAMS[method]))
    if unknown:
        raise HitabError(
            f"unknown parameter(s) {', '.join(unknown)} for {method} unlearning, expected some "
            f"of: {', '.join(_PARAMS[method])}"
        )
    automaton.state(state)  # raises DefinitionError for an unknown state
    where = f"automaton {automaton.name!r}, state {state!r}"
    names = automaton.state_names
    keys = [str(f) for f in automaton.features]
    E_X = np.empty((len(corrective_examples), len(keys)))
    E_y = np.empty(len(corrective_examples), dtype=np.intp)
    for j, ex in enumerate(corrective_examples):
        if not isinstance(ex, Example):
            raise DefinitionError(f"{where}: corrective example {j} is not an Example: {ex!r}")
        if ex.from_state != state:
            raise DefinitionError(
                f"{where}: corrective example {j} leaves state {ex.from_state!r}, "
                f"expected {state!r}"
            )
        if ex.to_state not in names:
            raise DefinitionError(
                f"{where}: corrective example {j} goes to unknown state {ex.to_state!r}"
            )
        for k, key in enumerate(keys):
            if key not in ex.values:
                raise DefinitionError(f"{where}: corrective example {j} has no value for {key!r}")
            E_X[j, k] = float(ex.values[key])
        E_y[j] = names.index(ex.to_state)
    X, y, rows = catalog.training_set(automaton, state)
    columns = catalog.columns(automaton)
    spec = automaton.classifier

    def factory() -> TransitionClassifier:
        return classifier_for(spec)

    gather_params = {k: params.pop(k) for k in ("mu", "tau") if k in params}
    gather = gather_for(factory(), **gather_params)
    outcome: UnlearningOutcome
    if method == "metric":
        outcome = metric_unlearn(
            factory, X, y, columns, E_X, E_y, gather=gather, preview=preview, **params
        )
    else:
        outcome = nonmetric_unlearn(
            factory, X, y, columns, E_X, E_y, gather=gather, preview=preview, **params
        )
    removed = tuple(
        RemovedExample(rows[i], automaton.examples[rows[i]]) for i in outcome.removed.tolist()
    )
    new: Automaton | None = None
    if not preview:
        gone = {r.index for r in removed}
        kept = [ex for i, ex in enumerate(automaton.examples) if i not in gone]
        added = [corrective_examples[j] for j in outcome.added.tolist()]
        new = automaton.replace(examples=(*kept, *added))
    return UnlearningResult(
        state=state,
        method=method,
        preview=preview,
        removed=removed,
        dropped_corrective=tuple(int(j) for j in outcome.removed_corrective.tolist()),
        automaton=new,
        classifier=outcome.classifier,
        steps=outcome.steps,
    )

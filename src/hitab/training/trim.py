"""What a trainee can read, which states are one-shot, and trimming an automaton for saving.

:func:`available_features` lists every feature a trainee can read (the values every example
records, dissertation section 4.1); :func:`one_shot` says which states get no default example;
:func:`trim` removes, before saving, the states no example uses and the features no learned
classifier reads.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from hitab.learn.base import TransitionClassifier
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import START, Automaton, Catalog, StateKind
from hitab.model.refs import Ref


@dataclass(frozen=True)
class TrimResult:
    """What :func:`trim` removed.

    Attributes:
        automaton: the trimmed automaton.
        states: names of the states removed.
        features: the features removed, as reference text.
        params: the parameters removed (nothing was bound to them any more).
    """

    automaton: Automaton
    states: tuple[str, ...]
    features: tuple[str, ...]
    params: tuple[str, ...]


def available_features(catalog: Catalog, draft: Automaton) -> list[Ref]:
    """Every feature reference the trainee of ``draft`` can read, in a stable order.

    World features are bound in every way their parameters can be bound: to each world target
    and to each parameter of ``draft``. Built-ins: ``counter`` always; ``done``, ``failed``,
    ``child-counter`` and ``flag(x)`` (for every flag of a child automaton) when a state runs an
    automaton.
    """
    vocab = catalog.vocabulary
    names = sorted(vocab.targets) + list(draft.params)
    out: list[Ref] = []
    for spec in vocab.features.values():
        for args in itertools.product(names, repeat=len(spec.params)):
            out.append(Ref(spec.name, tuple(args)))
    out.append(Ref("counter"))
    children = [
        catalog[s.run.name]
        for s in draft.states
        if s.kind is StateKind.AUTOMATON and s.run is not None
    ]
    if children:
        out += [Ref("done"), Ref("failed"), Ref("child-counter")]
        flags = sorted({f for c in children for f in c.flags})
        out += [Ref("flag", (f,)) for f in flags]
    return out


def one_shot(catalog: Catalog, automaton: Automaton, state: str) -> bool:
    """Whether entering ``state`` is a one-shot event, which gets no default example.

    One-shot: flag states (they return to ``start`` at once), counter states, and states running
    a basic behavior declared one-shot.
    """
    s = automaton.state(state)
    if s.kind is StateKind.FLAG or s.one_shot_kind:
        return True
    if s.kind is StateKind.BEHAVIOR and s.run is not None:
        return catalog.vocabulary.behaviors[s.run.name].one_shot
    return False


def _used_columns(clf: TransitionClassifier, n_features: int) -> set[int]:
    """Columns a fitted classifier reads: a decision tree's split columns; all for the others."""
    tree = getattr(clf, "tree_", None)
    feature = getattr(tree, "feature", None)
    if feature is not None:
        return {int(j) for j in np.asarray(feature) if j >= 0}
    return set(range(n_features))


def _renders(a: Automaton, catalog: Catalog) -> dict[str, str]:
    learned = fit_transitions(catalog, a)
    names = list(a.state_names)
    return {s: clf.render(names) for s, clf in learned.items()}


def trim(automaton: Automaton, catalog: Catalog) -> TrimResult:
    """Remove the states and features the learned automaton never uses (dissertation 4.1).

    A state is kept if it is ``start``, a flag state (flags are what a parent reads), or named by
    an example. A feature is kept if a learned classifier reads it: a C4.5 tree reads the
    features it splits on, K-NN and SVM read all. C4.5 compares gains across the features it is
    offered, so dropping an unread feature could in principle change a tree; each candidate
    removal is therefore kept only if every state's learned rules stay exactly the same.
    Parameters nothing is bound to any more are removed too. The examples are kept whole.

    Args:
        automaton: the automaton with its examples.
        catalog: resolves what its states run.
    """
    used = {START} | {e.from_state for e in automaton.examples}
    used |= {e.to_state for e in automaton.examples}
    states = tuple(s for s in automaton.states if s.name in used or s.kind is StateKind.FLAG)
    removed_states = tuple(s.name for s in automaton.states if s not in states)
    bound = {arg for s in states if s.run for arg in s.run.args}

    def without_unbound(x: Automaton) -> Automaton:
        params = tuple(p for p in x.params if p in bound or any(p in f.args for f in x.features))
        return x if params == x.params else x.replace(params=params)

    a = without_unbound(automaton.replace(states=states))
    reference = _renders(a, catalog)
    read: set[int] = set()
    for clf in fit_transitions(catalog, a).values():
        read |= _used_columns(clf, len(a.features))
    candidate = a.replace(features=tuple(f for j, f in enumerate(a.features) if j in read))
    if _renders(candidate, catalog) != reference:
        # Fall back to removing unread features one at a time, keeping each removal only if
        # the rules stay the same.
        candidate = a
        for j, f in enumerate(a.features):
            if j not in read:
                trial = candidate.replace(features=tuple(g for g in candidate.features if g != f))
                if _renders(trial, catalog) == reference:
                    candidate = trial
    candidate = without_unbound(candidate)
    kept = {str(f) for f in candidate.features}
    return TrimResult(
        candidate,
        removed_states,
        tuple(str(f) for f in automaton.features if str(f) not in kept),
        tuple(p for p in automaton.params if p not in candidate.params),
    )


__all__ = ["TrimResult", "available_features", "one_shot", "trim"]

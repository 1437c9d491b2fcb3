"""apply_corrections: unlearning one state of an automaton, previewed and applied."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import DefinitionError, HitabError
from hitab.learn.fitting import fit_transitions
from hitab.learn.unlearning import Rule
from hitab.model import Automaton, Catalog, ClassifierSpec, Example, Ref, State, StateKind
from hitab.training.unlearn import apply_corrections

DIST, ENERGY = "distance-to(home)", "energy"


def ex(frm: str, to: str, d: float, e: float = 0.5) -> Example:
    return Example(frm, to, {DIST: d, ENERGY: e})


def automaton(kind: str = "knn", **params: object) -> Automaton:
    examples = [
        ex("start", "go", 9.0),
        ex("start", "go", 10.0),
        ex("start", "go", 12.0),
        ex("start", "rest", 1.0),
        ex("go", "rest", 1.5),  # another state's example: never touched
        ex("start", "rest", 2.0),
        ex("start", "rest", 7.9),  # the demonstrator's slip: far from home, yet "rest"
        ex("start", "rest", 3.0),
    ]
    return Automaton(
        "seek",
        (
            State("start", StateKind.START),
            State("go", StateKind.BEHAVIOR, Ref("goto", ("home",))),
            State("rest", StateKind.BEHAVIOR, Ref("rest")),
        ),
        (Ref.parse(DIST), Ref.parse(ENERGY)),
        examples=tuple(examples),
        classifier=ClassifierSpec(kind, dict(params)),
    )


def catalog(a: Automaton) -> Catalog:
    return Catalog(Testbed.VOCABULARY, [a])


CORRECTIONS = [ex("start", "go", 8.0)]


def test_preview_then_apply_removes_the_bad_example() -> None:
    a = automaton("knn", k=1)
    cat = catalog(a)
    before = fit_transitions(cat, a)["start"]
    assert before.predict(np.array([[8.0, 0.5]])).tolist() == [a.index("rest")]

    peek = apply_corrections(a, cat, "start", CORRECTIONS, preview=True)
    assert peek.preview
    assert peek.automaton is None
    assert peek.classifier is None
    assert [(r.index, r.example) for r in peek.removed] == [(6, a.examples[6])]
    assert peek.steps[0].rule is Rule.LONE_SIMILAR
    # The preview changed nothing.
    assert cat["seek"] is a
    assert len(a.examples) == 8

    done = apply_corrections(a, cat, "start", CORRECTIONS)
    assert done.removed == peek.removed
    assert done.removed_indices == (6,)
    assert done.automaton is not None
    new = done.automaton
    assert new.examples == (*a.examples[:6], a.examples[7], CORRECTIONS[0])
    assert new.examples[4] == ex("go", "rest", 1.5)
    cat.add(new, replace=True)
    after = fit_transitions(cat, new)["start"]
    assert after.predict(np.array([[8.0, 0.5]])).tolist() == [new.index("go")]
    # The result's classifier is the one the catalog learns for the corrected automaton.
    assert done.classifier is not None
    grid = np.column_stack([np.linspace(0, 15, 31), np.full(31, 0.5)])
    assert done.classifier.predict(grid).tolist() == after.predict(grid).tolist()


@pytest.mark.parametrize(("kind", "params"), [("c45", {}), ("svm", {"gamma": 5.0, "C": 10.0})])
def test_tree_and_svm_automata(kind: str, params: dict[str, object]) -> None:
    a = automaton(kind, **params)
    cat = catalog(a)
    result = apply_corrections(a, cat, "start", CORRECTIONS, method="metric")
    assert result.automaton is not None
    assert result.automaton.examples[-1] == CORRECTIONS[0]
    assert set(result.removed_indices) <= {0, 1, 2, 3, 5, 6, 7}
    assert 4 not in result.removed_indices


def test_nonmetric_needs_two_strikes() -> None:
    a = automaton("knn", k=1)
    cat = catalog(a)
    once = apply_corrections(a, cat, "start", CORRECTIONS, method="nonmetric")
    assert once.removed == ()
    assert once.steps[0].rule is Rule.PUNISHED
    twice = apply_corrections(
        a, cat, "start", [ex("start", "go", 7.95), ex("start", "go", 7.85)], method="nonmetric"
    )
    assert twice.removed_indices == (6,)
    # A larger alpha does not help a lone candidate: 1 - 1 = 0 is not below zero.
    full = apply_corrections(a, cat, "start", CORRECTIONS, method="nonmetric", alpha=1.0)
    assert full.removed == ()


def test_parameters_are_passed_on() -> None:
    a = automaton("knn", k=1)
    cat = catalog(a)
    # With gamma = 1 nothing is similar enough (cosine <= 1), so the slip stays.
    kept = apply_corrections(a, cat, "start", CORRECTIONS, gamma=1.0)
    assert kept.removed == ()
    assert kept.steps[0].rule is Rule.LONE_DISSIMILAR
    # mu = 0 leaves K-NN no candidate at all.
    none = apply_corrections(a, cat, "start", CORRECTIONS, mu=0)
    assert none.steps[0].rule is Rule.NO_CANDIDATES


def test_state_without_examples_just_gains_the_corrections() -> None:
    a = automaton("knn", k=1)
    cat = catalog(a)
    result = apply_corrections(a, cat, "rest", [ex("rest", "go", 9.0)])
    assert result.removed == ()
    assert result.automaton is not None
    assert result.automaton.examples[-1] == ex("rest", "go", 9.0)


def test_bad_requests_are_rejected() -> None:
    a = automaton("knn", k=1)
    cat = catalog(a)
    with pytest.raises(HitabError, match="unknown unlearning method"):
        apply_corrections(a, cat, "start", CORRECTIONS, method="forget")
    with pytest.raises(HitabError, match="unknown parameter"):
        apply_corrections(a, cat, "start", CORRECTIONS, method="nonmetric", gamma=0.5)
    with pytest.raises(DefinitionError, match="no state 'fly'"):
        apply_corrections(a, cat, "fly", CORRECTIONS)
    with pytest.raises(DefinitionError, match="leaves state 'go', expected 'start'"):
        apply_corrections(a, cat, "start", [ex("go", "rest", 1.0)])
    with pytest.raises(DefinitionError, match="unknown state 'fly'"):
        apply_corrections(a, cat, "start", [Example("start", "fly", {DIST: 1.0, ENERGY: 0.0})])
    with pytest.raises(DefinitionError, match="no value for 'energy'"):
        apply_corrections(a, cat, "start", [Example("start", "go", {DIST: 1.0})])


def test_corrections_through_the_training_session() -> None:
    """The session previews, then applies: the bad example is deleted, undoably."""
    from hitab.training.session import TrainingSession

    a = automaton("knn", k=1)
    session = TrainingSession(Testbed(1, 0), a)
    n = len(session.examples)
    peek = session.correct("start", CORRECTIONS, preview=True)
    assert [r.example for r in peek.removed] == [a.examples[6]]
    assert len(session.examples) == n
    session.correct("start", CORRECTIONS)
    live = [r.example for r in session.examples]
    assert a.examples[6] not in live
    assert CORRECTIONS[0] in live
    assert len(live) == n
    session.undo()  # the recorded corrective example
    session.undo()  # the deletion
    assert [r.example for r in session.examples] == list(a.examples)

"""Training sessions: examples on changes, defaults, keep-doing, undo, projection, trim, library."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import DefinitionError, HitabError
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import Automaton, Catalog, Example, State, StateKind
from hitab.model.refs import Ref
from hitab.runtime.program import Program
from hitab.training.library import Library
from hitab.training.session import Mode, TrainingSession
from hitab.training.storage import Database
from hitab.training.trim import available_features, trim

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG


def draft(name: str = "seek-rest") -> Automaton:
    return Automaton(
        name,
        (
            State("start", S),
            State("seek", B, Ref("goto", ("beacon",))),
            State("jump", B, Ref("jump")),
            State("rest", B, Ref("rest")),
            State("wander", B, Ref("wander")),
            State("count", StateKind.INCREMENT_COUNTER),
            State("done", F),
        ),
        (Ref("energy"), Ref("near", ("beacon",))),
    )


@pytest.fixture
def library() -> Library:
    return Library(Database(":memory:"), Testbed)


def session(library: Library, seed: int = 0, **kw: object) -> TrainingSession:
    return TrainingSession(Testbed(1, seed), draft(), library=library, **kw)  # type: ignore[arg-type]


def triples(s: TrainingSession) -> list[tuple[str, str, bool]]:
    return [(r.example.from_state, r.example.to_state, r.example.provided) for r in s.examples]


def test_change_records_transition_and_default(library: Library) -> None:
    s = session(library)
    before = s.features()
    ids = s.select("seek")
    assert len(ids) == 2
    assert triples(s) == [("start", "seek", True), ("seek", "seek", False)]
    assert dict(s.examples[0].example.values) == before == dict(s.examples[1].example.values)
    assert s.select("seek") == []  # no change, no example
    s.step()
    assert s.stack == ["seek"]
    assert s.counts.total == 2
    assert s.counts.provided == 1


@pytest.mark.parametrize("state", ["jump", "count", "done"])
def test_one_shot_states_get_no_default(library: Library, state: str) -> None:
    s = session(library)
    s.select(state)
    assert triples(s) == [("start", state, True)]


def test_flag_state_returns_to_start(library: Library) -> None:
    s = session(library)
    s.select("done")
    s.step()
    assert s.state == "start"


def test_keep_doing_is_a_provided_self_loop(library: Library) -> None:
    s = session(library)
    s.select("rest")
    for _ in range(3):
        s.step()
    i = s.keep_doing()
    last = s.examples[-1]
    assert last.id == i
    assert (last.example.from_state, last.example.to_state, last.example.provided) == (
        "rest",
        "rest",
        True,
    )
    assert s.counts.provided == 2
    assert s.counts.total == 3


def test_examples_are_acknowledged_in_the_database(library: Library) -> None:
    s = session(library)
    ids = s.select("seek")
    stored = {r.id: r.example for r in library.db.examples(s.id)}
    assert set(ids) <= set(stored)
    assert [stored[i] for i in ids] == [r.example for r in s.examples]


def test_delete_and_undo(library: Library) -> None:
    s = session(library)
    s.select("seek")
    s.step()
    s.select("rest")
    first = [r.id for r in s.examples]
    s.delete(first[0])
    assert first[0] not in [r.id for r in s.examples]
    assert first[0] not in {r.id for r in library.db.examples(s.id)}
    assert s.undo() == [first[0]]  # the deletion is undone
    assert [r.id for r in s.examples] == first
    undone = s.undo()  # the last selection (rest) and its default example go
    assert undone == first[2:]
    assert triples(s) == [("start", "seek", True), ("seek", "seek", False)]
    s.undo()
    assert s.examples == []
    with pytest.raises(HitabError, match="nothing to undo"):
        s.undo()
    with pytest.raises(HitabError, match="has no example 999"):
        s.delete(999)


def test_every_available_feature_is_recorded(library: Library) -> None:
    s = session(library)
    s.select("seek")
    keys = set(s.examples[0].example.values)
    assert {"energy", "near(beacon)"} < keys  # the selected ones, and more:
    for ref in ("distance-to(home)", "direction-to(beacon)", "zone", "heading", "counter"):
        assert ref in keys
    assert keys == {str(r) for r in s.feature_refs}


def test_selected_features_are_a_projection(library: Library) -> None:
    s = session(library)
    s.select("wander")
    for _ in range(5):
        s.step()
    s.select("rest")
    n = len(s.examples)
    s.set_features(["distance-to(home)", "zone"])
    assert len(s.examples) == n  # nothing demonstrated again
    assert [str(f) for f in s.automaton.features] == ["distance-to(home)", "zone"]
    X, _, _ = s.catalog.training_set(s.automaton, "wander")
    assert X.shape == (2, 2)
    with pytest.raises(DefinitionError, match="not available"):
        s.set_features(["altitude"])
    assert [str(f) for f in s.automaton.features] == ["distance-to(home)", "zone"]


def test_training_forces_testing_runs_the_learned_automaton(library: Library) -> None:
    s = session(library)
    s.select("rest")
    for _ in range(4):
        s.step()
        assert s.stack == ["rest"]
    s.mode = Mode.TESTING
    with pytest.raises(HitabError, match="needs training mode"):
        s.select("seek")
    s.mode = Mode.TRAINING
    s.select("seek")
    s.step()
    s.mode = "testing"
    for _ in range(3):
        s.step()  # seek's only examples say: keep seeking
        assert s.stack == ["seek"]
        assert s.proposal() == "seek"


def test_other_agents_run_the_learned_automaton_unless_held(library: Library) -> None:
    s = TrainingSession(Testbed(3, 0), draft(), library=library)
    s.select("rest")
    s.step()
    s.mode = "testing"
    s.mode = "training"
    hold = np.array([False, True, False])
    s.step(hold=hold)
    stacks = s.runtime.stacks()[:, 0]
    names = s.automaton.state_names
    assert [names[i] for i in stacks] == ["rest", "start", "rest"]
    s.set_trainee(2)
    assert s.state == "rest"
    with pytest.raises(HitabError, match="must be in"):
        s.set_trainee(3)


def test_restart_and_reset_world(library: Library) -> None:
    s = session(library)
    s.select("rest")
    s.step()
    s.restart()
    assert s.state == "start"
    assert s.stack == ["start"]
    s.reset_world(Testbed(1, 5))
    assert s.world.seed == 5
    from hitab.domains.servo.world import Servo

    with pytest.raises(HitabError, match="needs a 'testbed' world"):
        s.reset_world(Servo(1, 0))


def test_trim_removes_unused_states_and_features(library: Library) -> None:
    s = session(library)
    s.select("seek")
    for _ in range(3):
        s.step()
    s.select("jump")
    s.step()
    s.select("rest")
    s.set_features(["energy", "near(beacon)", "distance-to(home)", "zone"])
    result = trim(s.automaton, s.catalog)
    t = result.automaton
    assert set(result.states) == {"wander", "count"}
    assert "start" in t.state_names
    assert "done" in t.state_names
    assert t.examples == s.automaton.examples  # the examples are kept whole
    read = {str(f) for f in t.features}
    assert read
    assert read < {"energy", "near(beacon)", "distance-to(home)", "zone"}
    assert set(result.features) == {"energy", "near(beacon)", "distance-to(home)", "zone"} - read
    names = list(t.state_names)
    full = fit_transitions(s.catalog, s.automaton)
    for state, clf in fit_transitions(s.catalog, t).items():
        assert clf.render(names) == full[state].render(list(s.automaton.state_names))


def test_trim_keeps_what_knn_reads() -> None:
    vocab = Testbed.VOCABULARY
    a = draft().replace(
        classifier=__import__("hitab.model.automaton", fromlist=["x"]).ClassifierSpec("knn"),
        examples=(
            Example("start", "seek", {"energy": 0.5, "near(beacon)": 0.0}),
            Example("seek", "rest", {"energy": 0.2, "near(beacon)": 1.0}),
        ),
    )
    result = trim(a, Catalog(vocab))
    assert result.features == ()
    assert set(result.states) == {"jump", "wander", "count"}


def test_save_and_continue_from_the_library(library: Library) -> None:
    s = session(library)
    s.select("rest")
    s.step()
    saved = s.save()
    assert saved.version == 1
    assert library.get("seek-rest") == saved.automaton
    trimmed = TrainingSession.resume(Testbed(1, 1), library, "seek-rest")
    assert [r.example for r in trimmed.examples] == list(saved.automaton.examples)
    assert trimmed.automaton.state_names == saved.automaton.state_names == ("start", "rest", "done")
    again = TrainingSession.resume(Testbed(1, 1), library, "seek-rest", structure=draft())
    assert [r.example for r in again.examples] == list(saved.automaton.examples)
    again.select("seek")
    again.step()
    v2 = again.save()
    assert v2.version == 2
    assert len(v2.automaton.examples) == len(saved.automaton.examples) + 2
    assert library.get("seek-rest", 1) == saved.automaton
    assert library.db.session(again.id).base_version == 1
    assert again.save().version == 2  # nothing changed: no new version


def test_reopen_recovers_the_stored_examples(library: Library) -> None:
    s = session(library)
    s.select("seek")
    s.step()
    s.keep_doing()
    s.delete(s.examples[1].id)
    back = TrainingSession.reopen(Testbed(1, 3), library, s.id)
    assert back.id == s.id
    assert [r.id for r in back.examples] == [r.id for r in s.examples]
    back.select("rest")
    assert {r.id for r in library.db.examples(s.id)} == {r.id for r in back.examples}


def seek_x() -> Automaton:
    return Automaton(
        "seek-x",
        (
            State("start", S),
            State("go", B, Ref("goto", ("X",))),
            State("done", F),
        ),
        (Ref("near", ("X",)),),
        ("X",),
    )


def test_parameterised_automaton_is_bound_at_use(library: Library) -> None:
    s = TrainingSession(Testbed(1, 0), seek_x(), library=library, bindings={"X": "beacon"})
    v = s.features()
    assert v["near(X)"] == v["near(beacon)"]
    assert v["distance-to(X)"] == v["distance-to(beacon)"]
    s.select("go")
    s.step()
    saved = s.save()
    assert saved.automaton.params == ("X",)
    parent = Automaton(
        "patrol",
        (
            State("start", S),
            State("to-home", A, Ref("seek-x", ("home",))),
            State("to-beacon", A, Ref("seek-x", ("beacon",))),
        ),
        (Ref("done"),),
    )
    p = TrainingSession(Testbed(1, 0), parent, library=library)
    keys = set(p.features())
    assert {"done", "failed", "child-counter", "flag(done)"} <= keys
    p.select("to-home")
    p.step()
    assert p.stack == ["to-home", "go"]
    program = Program(p.automaton, p.catalog)
    assert {leaf.args for leaf in program.leaves} == {("home",), ("beacon",)}
    with pytest.raises(DefinitionError, match="must be bound to a target"):
        TrainingSession(Testbed(1, 0), seek_x(), library=library)


def test_child_flags_are_recorded(library: Library) -> None:
    child = seek_x().replace(
        examples=(
            Example("start", "done", {"near(X)": 0.0}),
            Example("start", "done", {"near(X)": 1.0}),
        )
    )
    library.save(child)
    parent = Automaton(
        "wait-done",
        (
            State("start", S),
            State("seek", A, Ref("seek-x", ("home",))),
            State("rest", B, Ref("rest")),
        ),
        (Ref("done"),),
    )
    p = TrainingSession(Testbed(1, 0), parent, library=library)
    p.select("seek")
    p.step()  # the child raises its flag at once
    assert p.features()["done"] == 1.0
    assert p.features()["flag(done)"] == 1.0
    assert [str(r) for r in available_features(p.catalog, parent)][-4:] == [
        "done",
        "failed",
        "child-counter",
        "flag(done)",
    ]


def test_trim_drops_parameters_nothing_is_bound_to() -> None:
    a = Automaton(
        "idle-x",
        (State("start", S), State("go", B, Ref("goto", ("X",))), State("rest", B, Ref("rest"))),
        (Ref("near", ("X",)), Ref("energy")),
        ("X",),
        (
            Example("start", "rest", {"near(X)": 0.0, "energy": 0.2}),
            Example("rest", "rest", {"near(X)": 0.0, "energy": 0.2}, provided=False),
        ),
    )
    result = trim(a, Catalog(Testbed.VOCABULARY))
    assert result.states == ("go",)
    assert set(result.features) == {"near(X)", "energy"}
    assert result.params == ("X",)
    assert result.automaton.params == ()
    Library(Database(), Testbed).save(result.automaton)  # it checks without the parameter

"""Model construction rejects bad definitions, each with its own message."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import DefinitionError, HitabError
from hitab.learn.fitting import classifier_for, fit_transitions
from hitab.model import (
    Automaton,
    Catalog,
    ClassifierSpec,
    Domain,
    Example,
    FeatureSpec,
    Ref,
    State,
    StateKind,
    Vocabulary,
)
from hitab.runtime import Program

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG
VOCAB = Testbed.VOCABULARY


def start() -> State:
    return State("start", S)


def goto_home() -> Automaton:
    return Automaton(
        "go-home",
        (start(), State("go", B, Ref("goto", ("home",))), State("done", F)),
        (Ref("near", ("home",)),),
    )


def seek() -> Automaton:
    return Automaton(
        "seek",
        (start(), State("go", B, Ref("goto", ("X",))), State("done", F)),
        (Ref("near", ("X",)),),
        ("X",),
    )


def catalog() -> Catalog:
    return Catalog(VOCAB, [goto_home(), seek()])


def check(a: Automaton) -> None:
    catalog().check(a)


def uses(*states: State, features: tuple[Ref, ...] = (), params: tuple[str, ...] = ()) -> Automaton:
    return Automaton("top", (start(), *states), features, params)


def _mutual_recursion() -> None:
    cat = Catalog(VOCAB)
    a = Automaton("ping", (start(), State("go", B, Ref("forward"))))
    cat.add(a)
    b = Automaton("pong", (start(), State("p", A, Ref("ping"))))
    cat.add(b)
    # Redefine ping to run pong: ping -> pong -> ping.
    cat.add(Automaton("ping", (start(), State("q", A, Ref("pong")))), replace=True)


def _cycle_in_batch() -> None:
    Catalog(
        VOCAB,
        [
            Automaton("a", (start(), State("x", A, Ref("x")))),  # runs the cycle, not in it
            Automaton("x", (start(), State("y", A, Ref("y")))),
            Automaton("y", (start(), State("x", A, Ref("x")))),
        ],
    )


BAD: list[tuple[str, Callable[[], object], str]] = [
    ("recursion: direct", lambda: check(uses(State("me", A, Ref("top")))), "runs itself"),
    ("recursion: through the library", _mutual_recursion, "recursion: ping -> pong -> ping"),
    ("recursion: among new automata", _cycle_in_batch, "contain each other: x -> y -> x"),
    (
        "unknown behavior",
        lambda: check(uses(State("x", B, Ref("fly")))),
        "unknown behavior or automaton 'fly'",
    ),
    (
        "behavior/automaton kind mismatch",
        lambda: check(uses(State("x", A, Ref("forward")))),
        "is a behavior, but the state is declared as an automaton",
    ),
    ("unknown feature", lambda: check(uses(features=(Ref("altitude"),))), "unknown feature"),
    (
        "unknown target",
        lambda: check(uses(State("x", B, Ref("goto", ("moon",))))),
        "neither a target of the world nor a parameter",
    ),
    (
        "too many arguments",
        lambda: check(uses(State("x", B, Ref("forward", ("home",))))),
        "has 1 argument(s), expected 0",
    ),
    (
        "too few arguments",
        lambda: check(uses(State("x", B, Ref("goto")))),
        "has 0 argument(s), expected 1: goto(X)",
    ),
    (
        "unbound automaton parameter",
        lambda: check(uses(State("x", A, Ref("seek")))),
        "expected 1: seek(X)",
    ),
    (
        "feature arity",
        lambda: check(uses(features=(Ref("distance-to"),))),
        "expected 1: distance-to(X)",
    ),
    (
        "parameter named like a target",
        lambda: check(uses(State("x", B, Ref("goto", ("home",))), params=("home",))),
        "has the name of a world target",
    ),
    (
        "unused parameter",
        lambda: check(uses(State("x", B, Ref("forward")), params=("Y",))),
        "declared but nothing is bound to it",
    ),
    (
        "duplicate state names",
        lambda: Automaton(
            "a", (start(), State("x", B, Ref("forward")), State("x", B, Ref("rest")))
        ),
        "duplicate state name 'x'",
    ),
    (
        "no start state",
        lambda: Automaton("a", (State("x", B, Ref("forward")),)),
        "has no 'start' state",
    ),
    ("start misnamed", lambda: State("begin", S), "must be named 'start'"),
    (
        "reserved start name",
        lambda: State("start", B, Ref("forward")),
        "reserved for the start state",
    ),
    ("behavior state without run", lambda: State("x", B), "must say what it runs"),
    ("flag state with run", lambda: State("done", F, Ref("forward")), "cannot run forward"),
    ("unknown state kind", lambda: State("x", "teleport"), "unknown kind 'teleport'"),  # type: ignore[arg-type]
    ("invalid state name", lambda: State("9lives", B, Ref("forward")), "is not a valid name"),
    ("malformed reference", lambda: Ref.parse("goto(home"), "malformed reference"),
    ("empty argument list", lambda: Ref.parse("goto()"), "empty argument list"),
    (
        "duplicate features",
        lambda: Automaton("a", (start(),), (Ref("energy"), Ref("energy"))),
        "listed twice",
    ),
    (
        "duplicate parameters",
        lambda: Automaton("a", (start(),), (), ("X", "X")),
        "duplicate parameter names",
    ),
    (
        "flag of no child",
        lambda: check(uses(State("g", A, Ref("go-home")), features=(Ref("flag", ("lost",)),))),
        "no child automaton has a flag state 'lost'",
    ),
    (
        "child feature without children",
        lambda: check(uses(State("x", B, Ref("forward")), features=(Ref("done"),))),
        "no state runs an automaton",
    ),
    (
        "built-in with arguments",
        lambda: check(uses(features=(Ref("counter", ("home",)),))),
        "takes no arguments",
    ),
    (
        "example names an unknown state",
        lambda: Automaton("a", (start(),), (), (), (Example("start", "nowhere", {}),)),
        "unknown state 'nowhere'",
    ),
    (
        "example leaves a flag state",
        lambda: Automaton(
            "a", (start(), State("done", F)), (), (), (Example("done", "start", {}),)
        ),
        "starts in flag state",
    ),
    (
        "example with NaN",
        lambda: Automaton(
            "a",
            (start(),),
            (Ref("energy"),),
            (),
            (Example("start", "start", {"energy": math.nan}),),
        ),
        "non-finite",
    ),
    (
        "example lacks a feature",
        lambda: fit_transitions(
            catalog(),
            Automaton(
                "a",
                (start(), State("x", B, Ref("rest"))),
                (Ref("energy"),),
                (),
                (Example("start", "x", {}),),
            ),
        ),
        "has no value for feature 'energy'",
    ),
    (
        "unknown classifier",
        lambda: classifier_for(ClassifierSpec("perceptron")),
        "unknown classifier type 'perceptron'",
    ),
    (
        "bad hyperparameter",
        lambda: classifier_for(ClassifierSpec("knn", {"kk": 3})),
        "bad hyperparameters",
    ),
    ("NaN bound", lambda: Domain.continuous(math.nan, 1.0), "must be finite"),
    ("inverted bounds", lambda: Domain.continuous(2.0, 1.0), "low < high"),
    ("zero period", lambda: Domain.toroidal(0.0), "finite positive period"),
    ("one category", lambda: Domain.categorical(["only"]), "at least 2 values"),
    ("repeated categories", lambda: Domain.categorical(["a", "a"]), "must be distinct"),
    ("unknown feature kind", lambda: Domain("fuzzy"), "unknown feature kind 'fuzzy'"),  # type: ignore[arg-type]
    (
        "period on a continuous feature",
        lambda: Domain("continuous", low=0.0, high=1.0, period=2.0),
        "only toroidal features take a period",
    ),
    (
        "world feature shadows a built-in",
        lambda: Vocabulary.build(
            [FeatureSpec("done", Domain.boolean(), lambda w, i, a: i * 0.0)], [], []
        ),
        "shadows a built-in",
    ),
    (
        "automaton named like a behavior",
        lambda: catalog().add(Automaton("forward", (start(),))),
        "already a basic behavior",
    ),
    (
        "duplicate library name",
        lambda: catalog().add(goto_home()),
        "already has an automaton 'go-home'",
    ),
    (
        "root bound to unknown target",
        lambda: Program(Ref("seek", ("moon",)), catalog()),
        "unknown target 'moon'",
    ),
    ("root parameters unbound", lambda: Program("seek", catalog()), "takes 1 parameter(s)"),
]


@pytest.mark.parametrize(("case", "make", "message"), BAD, ids=[b[0] for b in BAD])
def test_bad_definition_is_rejected(case: str, make: Callable[[], object], message: str) -> None:
    with pytest.raises(HitabError) as info:
        make()
    assert message in str(info.value), f"{case}: got {info.value!s}"


def test_messages_are_distinct() -> None:
    messages = []
    for _, make, _ in BAD:
        with pytest.raises(HitabError) as info:
            make()
        messages.append(str(info.value))
    assert len(set(messages)) == len(messages)
    assert len(BAD) >= 15


def test_good_definitions_pass() -> None:
    cat = catalog()
    top = uses(
        State("home", A, Ref("go-home")),
        State("beacon", A, Ref("seek", ("beacon",))),
        State("param", A, Ref("seek", ("P",))),
        State("count", StateKind.INCREMENT_COUNTER),
        features=(
            Ref("done"),
            Ref("flag", ("done",)),
            Ref("counter"),
            Ref("child-counter"),
            Ref("distance-to", ("P",)),
        ),
        params=("P",),
    )
    cat.add(top)
    program = Program(Ref("top", ("home",)), cat)
    assert program.depth == 2
    seek_nodes = [n for n in program.nodes if n.automaton.name == "seek"]
    assert sorted(n.bindings["X"] for n in seek_nodes) == ["beacon", "home"]


def test_errors_are_value_errors() -> None:
    assert issubclass(DefinitionError, ValueError)

"""Hostile definitions are refused at stated limits, and checking a large one is linear work."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import DefinitionError, FormatError
from hitab.learn.fitting import fit_transitions
from hitab.learn.render import describe
from hitab.model import automaton as automaton_module
from hitab.model.automaton import (
    MAX_EXAMPLES,
    MAX_FEATURES,
    MAX_NESTING,
    MAX_PARAMS,
    MAX_STATES,
    MAX_VALUES,
    Automaton,
    Catalog,
    Example,
    State,
    StateKind,
)
from hitab.model.document import (
    MAX_AUTOMATA,
    automaton_from_dict,
    loads,
    parse,
    parse_json,
)
from hitab.model.refs import MAX_REF_LENGTH, Ref, check_name
from hitab.testing import chain_document

S, B, A = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON
VOCAB = Testbed.VOCABULARY


@pytest.mark.parametrize(
    "make",
    [
        lambda: check_name("go\n", "state name"),
        lambda: State("go\n", B, Ref("rest")),
        lambda: Automaton("patrol\n", (State("start", S),)),
        lambda: Automaton("patrol", (State("start", S),), params=("X\n",)),
        lambda: Ref("goto", ("home\n",)),
    ],
    ids=["check_name", "state", "automaton", "parameter", "argument"],
)
def test_a_name_with_a_trailing_newline_is_refused(make: Callable[[], object]) -> None:
    with pytest.raises(DefinitionError, match="is not a valid name"):
        make()


def test_references_are_parsed_in_linear_time_and_capped() -> None:
    # Long enough that the old pattern took seconds to backtrack over the spaces (cubic).
    with pytest.raises(DefinitionError, match=f"the limit is {MAX_REF_LENGTH}"):
        Ref.parse("goto(" + " " * 2_000 + "home")
    assert Ref.parse(" goto ( home , X ) ") == Ref("goto", ("home", "X"))
    assert Ref.parse("rest\n") == Ref("rest")
    for bad in ("goto(home", "goto)", "goto(a(b))", "goto(home)x", "1goto", "goto(" + " " * 900):
        with pytest.raises(DefinitionError, match="malformed reference"):
            Ref.parse(bad)
    with pytest.raises(DefinitionError, match="empty argument list"):
        Ref.parse("goto( )")


def _states(n: int) -> tuple[State, ...]:
    return (State("start", S), *(State(f"s{i}", B, Ref("rest")) for i in range(n - 1)))


COUNTS: list[tuple[str, Callable[[], object], str]] = [
    (
        "states",
        lambda: Automaton("a", _states(MAX_STATES + 1)),
        f"automaton 'a': {MAX_STATES + 1} states, the limit is {MAX_STATES}",
    ),
    (
        "features",
        lambda: Automaton(
            "a", _states(1), tuple(Ref("flag", (f"f{i}",)) for i in range(MAX_FEATURES + 1))
        ),
        f"{MAX_FEATURES + 1} features, the limit is {MAX_FEATURES}",
    ),
    (
        "parameters",
        lambda: Automaton("a", _states(1), params=tuple(f"P{i}" for i in range(MAX_PARAMS + 1))),
        f"{MAX_PARAMS + 1} parameters, the limit is {MAX_PARAMS}",
    ),
    (
        "examples",
        lambda: Automaton("a", _states(1), examples=(Example("start", "start", {}),) * 200_001),
        f"{MAX_EXAMPLES + 1} examples, the limit is {MAX_EXAMPLES}",
    ),
    (
        "values",
        lambda: Automaton(
            "a",
            _states(1),
            examples=(Example("start", "start", {f"v{i}": 0.0 for i in range(MAX_VALUES + 1)}),),
        ),
        f"example 0: {MAX_VALUES + 1} feature values, the limit is {MAX_VALUES}",
    ),
]


@pytest.mark.parametrize(("what", "make", "message"), COUNTS, ids=[c[0] for c in COUNTS])
def test_counts_are_capped_with_their_own_message(
    what: str, make: Callable[[], object], message: str
) -> None:
    with pytest.raises(DefinitionError) as info:
        make()
    assert message in str(info.value)


def test_nesting_is_capped() -> None:
    parse(chain_document(MAX_NESTING), VOCAB)
    with pytest.raises(DefinitionError, match=f"nested {MAX_NESTING + 1} deep, the limit is"):
        parse(chain_document(MAX_NESTING + 1), VOCAB)
    # A chain of 1,000 (which overflowed the stack in Catalog.dependencies) is refused too.
    with pytest.raises(DefinitionError, match="the limit is 32"):
        parse(loads(json.dumps(chain_document(1_000))), VOCAB)


def test_automata_per_document_are_capped() -> None:
    doc = chain_document(1)
    doc["automata"] = [dict(doc["automata"][0], name=f"b{i}") for i in range(MAX_AUTOMATA + 1)]
    with pytest.raises(FormatError, match=f"holds {MAX_AUTOMATA + 1} automata, the limit is"):
        parse(doc, VOCAB)


def test_dependencies_of_a_chain_deeper_than_the_recursion_limit(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(automaton_module, "MAX_NESTING", 10_000, raising=False)
    catalog = Catalog(VOCAB)
    prev = Automaton("a0", (State("start", S), State("s", B, Ref("rest"))))
    catalog.add(prev)
    for i in range(1, 1_500):
        prev = catalog.add(Automaton(f"a{i}", (State("start", S), State("s", A, Ref(f"a{i - 1}")))))
    assert [a.name for a in catalog.dependencies(prev)] == [f"a{i}" for i in range(1_499)]


def test_dependencies_are_in_dependency_order_once_each() -> None:
    leaf = Automaton("leaf", (State("start", S), State("s", B, Ref("rest"))))
    mid = Automaton(
        "mid", (State("start", S), State("x", A, Ref("leaf")), State("y", A, Ref("leaf")))
    )
    other = Automaton("other", (State("start", S), State("s", B, Ref("rest"))))
    top = Automaton(
        "top",
        (
            State("start", S),
            State("m", A, Ref("mid")),
            State("o", A, Ref("other")),
            State("l", A, Ref("leaf")),
        ),
    )
    catalog = Catalog(VOCAB, [leaf, mid, other, top])
    assert [a.name for a in catalog.dependencies(top)] == ["leaf", "mid", "other"]
    assert catalog.nesting("top") == 3


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"x": ' + "9" * 401 + "}", "has 401 digits, the limit is 18"),
        ('{"x": -' + "9" * 19 + "}", "has 19 digits"),
        ('{"a": {"b": 1, "b": 2}}', "duplicate key 'b'"),
    ],
)
def test_json_numbers_and_keys(text: str, message: str) -> None:
    with pytest.raises(FormatError, match=message):
        parse_json(text)
    assert parse_json('{"x": -999999999999999999}') == {"x": -999_999_999_999_999_999}


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda d: d.update(
                examples=[{"from": "start", "to": "start", "values": {"v": 10**401}}]
            ),
            "value of 'v' is beyond the range of a float",
        ),
        (
            lambda d: d.update(classifier={"type": "svm", "params": {"C": 10**401}}),
            "classifier parameter 'C' is beyond the range of a float",
        ),
        (
            lambda d: d.update(classifier={"type": "svm", "params": {"C": float("nan")}}),
            "classifier parameter 'C' is not finite",
        ),
    ],
)
def test_absurd_numbers_in_data_not_read_from_text(
    edit: Callable[[dict[str, Any]], None], message: str
) -> None:
    """Documents handed over as data (the trainer's import message) skip the text limits."""
    d: dict[str, Any] = {"name": "a", "states": [{"name": "start", "kind": "start"}]}
    edit(d)
    with pytest.raises(FormatError, match=message):
        automaton_from_dict(d)


class CountingName(str):
    """A state name that counts how often it is compared."""

    compared = 0

    def __eq__(self, other: object) -> bool:
        CountingName.compared += 1
        return str.__eq__(self, other)

    __hash__ = str.__hash__


def test_learning_and_describing_compare_state_names_a_linear_number_of_times() -> None:
    """``hitab check`` and ``show`` grew with the square of the state count: each state
    rebuilt the name list and scanned every example."""
    n = 400
    states = _states(n)
    names = [s.name for s in states]
    examples = tuple(
        Example(CountingName(names[i]), CountingName(names[(i + 1) % n]), {}) for i in range(n)
    )
    a = Automaton("wide", states, examples=examples)
    catalog = Catalog(VOCAB, [a])
    CountingName.compared = 0
    fit_transitions(catalog, a)
    describe(a, catalog)
    assert CountingName.compared < 20 * n, f"{CountingName.compared} comparisons for {n} states"

"""The hitab.automaton/1 document: round trips, and clear errors on malformed input."""

from __future__ import annotations

import copy
import json
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.learn import check_spec
from hitab.model.document import FORMAT, dumps, loads, parse, to_document
from hitab.testing import random_library

VOCAB = Testbed.VOCABULARY


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31 - 1), depth=st.integers(1, 3))
def test_json_round_trip_is_exact(seed: int, depth: int) -> None:
    case = random_library(VOCAB, seed, depth=depth)
    doc = to_document(case.root, case.catalog, "testbed")
    text = dumps(doc)
    main, catalog = parse(loads(text), VOCAB)
    assert main == case.root
    for dep in case.catalog.dependencies(case.root):
        assert catalog[dep.name] == dep
    assert dumps(to_document(main, catalog, "testbed")) == text


def good_doc() -> dict[str, Any]:
    case = random_library(VOCAB, 7, depth=2)
    return to_document(case.root, case.catalog, "testbed")


def mutate(path: list[Any], value: Any) -> dict[str, Any]:
    doc = copy.deepcopy(good_doc())
    target = doc
    for key in path[:-1]:
        target = target[key]
    if value is _DELETE:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return doc


_DELETE = object()

BAD_DOCS = [
    (
        "wrong version",
        lambda: mutate(["format"], "hitab.automaton/9"),
        "unsupported format version",
    ),
    ("not hitab", lambda: mutate(["format"], "something/1"), "not a hitab automaton document"),
    ("missing main", lambda: mutate(["main"], _DELETE), "missing key 'main'"),
    ("unknown top key", lambda: {**good_doc(), "extra": 1}, "unknown key 'extra'"),
    ("main not defined", lambda: mutate(["main"], "ghost"), "'ghost' is not among its automata"),
    (
        "unknown behavior",
        lambda: mutate(["automata", 0, "states", 1, "run"], "teleport"),
        "unknown behavior or automaton 'teleport'",
    ),
    (
        "bad state kind",
        lambda: mutate(["automata", 0, "states", 0, "kind"], "begin"),
        "needs 'run'",
    ),
    (
        "states not a list",
        lambda: mutate(["automata", 0, "states"], {"a": 1}),
        "states must be an array",
    ),
    (
        "example value is a string",
        lambda: mutate(
            ["automata", 0, "examples"],
            [{"from": "start", "to": "start", "values": {"energy": "high"}}],
        ),
        "must be a number",
    ),
    (
        "example missing to",
        lambda: mutate(["automata", 0, "examples"], [{"from": "start", "values": {}}]),
        "missing key 'to'",
    ),
    (
        "unknown classifier",
        lambda: mutate(["automata", 0, "classifier"], {"type": "magic"}),
        "unknown classifier type 'magic'",
    ),
    ("world mismatch", lambda: mutate(["world"], 3), "world must be a string"),
]


@pytest.mark.parametrize(("case", "make", "message"), BAD_DOCS, ids=[b[0] for b in BAD_DOCS])
def test_malformed_document_rejected(case: str, make: Any, message: str) -> None:
    with pytest.raises(HitabError) as info:
        parse(loads(json.dumps(make())), VOCAB, check_spec=check_spec)
    assert message in str(info.value), f"{case}: {info.value}"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[1, 2]", "must be a JSON object"),
        ("{not json", "not valid JSON"),
        ('{"format": NaN}', "NaN is not allowed"),
        ("[" * 100 + "]" * 100, "nested deeper"),
        (b"\xff\xfe", "not UTF-8"),
    ],
)
def test_hostile_text_rejected(text: str | bytes, message: str) -> None:
    with pytest.raises(HitabError, match=message):
        loads(text)


def test_document_is_versioned_and_readable() -> None:
    text = dumps(good_doc())
    assert json.loads(text)["format"] == FORMAT
    assert "\n  " in text  # indented, one item per line: diffable

"""Importing rejects malformed and hostile documents with a message naming the problem.

Every document goes through :meth:`Library.import_text`, the path ``hitab import`` takes, into a
library that already holds automata (so recursion *through the library* can be tried), and a
rejected document must leave the library as it was.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from typing import Any

import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Example, State, StateKind
from hitab.model.document import MAX_DOCUMENT_BYTES, dumps
from hitab.model.refs import Ref
from hitab.testing import chain_document
from hitab.training.library import Library
from hitab.training.storage import Database

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG

CHILD = Automaton(
    "fetch",
    (State("start", S), State("go", B, Ref("goto", ("X",))), State("done", F)),
    (Ref("near", ("X",)), Ref("zone")),
    ("X",),
    (
        Example("start", "go", {"near(X)": 0.0, "zone": 1.0}),
        Example("go", "go", {"near(X)": 0.0, "zone": 2.0}, provided=False),
        Example("go", "done", {"near(X)": 1.0, "zone": 0.0}),
    ),
)
MAIN = Automaton(
    "errand",
    (
        State("start", S),
        State("fetch-home", A, Ref("fetch", ("home",))),
        State("rest", B, Ref("rest")),
    ),
    (Ref("done"), Ref("energy")),
    (),
    (
        Example("start", "fetch-home", {"done": 0.0, "energy": 0.9}),
        Example("fetch-home", "rest", {"done": 1.0, "energy": 0.4}),
    ),
)
OUTER = Automaton(
    "outer",
    (State("start", S), State("run", A, Ref("fetch", ("beacon",)))),
    (Ref("done"),),
)


def library() -> Library:
    lib = Library(Database(":memory:"), Testbed)
    for a in (CHILD, MAIN, OUTER):
        lib.save(a)
    return lib


GOOD = json.loads(library().export_text("errand"))  # automata: [fetch, errand]


def doc(edit: Callable[[dict[str, Any]], object] | None = None) -> str:
    d = copy.deepcopy(GOOD)
    if edit is not None:
        edit(d)
    return json.dumps(d)


def fetch(d: dict[str, Any]) -> dict[str, Any]:
    return d["automata"][0]  # type: ignore[no-any-return]


def errand(d: dict[str, Any]) -> dict[str, Any]:
    return d["automata"][1]  # type: ignore[no-any-return]


def setitem(target: Callable[[dict[str, Any]], Any], key: Any, value: Any) -> Callable:
    def edit(d: dict[str, Any]) -> None:
        target(d)[key] = value

    return edit


def ident(d: dict[str, Any]) -> dict[str, Any]:
    return d


HOSTILE: list[tuple[str, Callable[[], str | bytes], str]] = [
    (
        "wrong format version",
        lambda: doc(setitem(ident, "format", "hitab.automaton/2")),
        "unsupported format version 'hitab.automaton/2'",
    ),
    (
        "not a hitab document",
        lambda: doc(setitem(ident, "format", "graph/1")),
        "not a hitab automaton document",
    ),
    (
        "unknown behavior",
        lambda: doc(lambda d: errand(d)["states"][2].update(run="teleport")),
        "unknown behavior or automaton 'teleport'",
    ),
    (
        "unknown feature",
        lambda: doc(lambda d: errand(d)["features"].append("altitude")),
        "feature 'altitude': unknown feature",
    ),
    (
        "unknown target",
        lambda: doc(lambda d: errand(d)["states"][1].update(run="fetch(moon)")),
        "argument 'moon' of fetch(moon) is neither a target of the world",
    ),
    (
        "recursion inside the document",
        lambda: doc(lambda d: fetch(d)["states"].append({"name": "loop", "run": "errand"})),
        "recursion",
    ),
    (
        "recursion through the library",
        # 'outer' (in the library) runs 'fetch'; the new 'fetch' would run 'outer'.
        lambda: doc(lambda d: fetch(d)["states"].append({"name": "loop", "run": "outer"})),
        "recursion",
    ),
    (
        "an automaton running itself",
        lambda: doc(lambda d: errand(d)["states"].append({"name": "again", "run": "errand"})),
        "recursion: 'errand' runs itself",
    ),
    (
        "unbound behavior parameter",
        lambda: doc(lambda d: fetch(d)["states"][1].update(run="goto")),
        "goto has 0 argument(s), expected 1: goto(X)",
    ),
    (
        "unbound automaton parameter",
        lambda: doc(lambda d: errand(d)["states"][1].update(run="fetch")),
        "fetch has 0 argument(s), expected 1: fetch(X)",
    ),
    (
        "parameter nothing is bound to",
        lambda: doc(lambda d: errand(d)["params"].append("P")),
        "parameter 'P' is declared but nothing is bound to it",
    ),
    (
        "states of the wrong type",
        lambda: doc(setitem(errand, "states", {"start": "start"})),
        "states must be an array, got an object",
    ),
    (
        "a value of the wrong type",
        lambda: doc(lambda d: errand(d)["examples"][0]["values"].update(energy="high")),
        "value of 'energy' must be a number, got a string",
    ),
    (
        "a boolean for a number",
        lambda: doc(lambda d: errand(d)["examples"][0]["values"].update(energy=True)),
        "value of 'energy' must be a number, got a boolean",
    ),
    ("NaN", lambda: doc().replace("0.9", "NaN", 1), "JSON constant NaN is not allowed"),
    (
        "Infinity",
        lambda: doc().replace("0.9", "-Infinity", 1),
        "JSON constant -Infinity is not allowed",
    ),
    ("a number that overflows", lambda: doc().replace("0.9", "1e999", 1), "is not finite"),
    ("oversized", lambda: " " * (MAX_DOCUMENT_BYTES + 1), "the limit is 33554432"),
    (
        "deeply nested",
        lambda: doc(setitem(ident, "extra", json.loads("[" * 40 + "]" * 40))),
        "nested deeper than 12 levels",
    ),
    (
        "an integer too long to convert",
        lambda: doc().replace("0.9", "9" * 5000, 1),
        "has 5000 digits, the limit is 18",
    ),
    (
        "duplicate keys",
        lambda: doc().replace('"format"', '"format": "hitab.automaton/1", "format"', 1),
        "duplicate key 'format'",
    ),
    (
        "example to an unknown state",
        lambda: doc(lambda d: errand(d)["examples"][0].update(to="nowhere")),
        "example 0 goes to unknown state 'nowhere'",
    ),
    (
        "example leaving a flag state",
        lambda: doc(lambda d: fetch(d)["examples"][0].update({"from": "done"})),
        "starts in flag state 'done'",
    ),
    (
        "categorical value out of range",
        lambda: doc(lambda d: fetch(d)["examples"][0]["values"].update(zone=7.0)),
        "cannot learn transitions of state 'start': feature 'zone' got value",
    ),
    (
        "a selected feature without values",
        lambda: doc(lambda d: errand(d)["features"].append("heading")),
        "has no value for feature 'heading'",
    ),
    (
        "hyperparameter of the wrong type",
        lambda: doc(
            setitem(errand, "classifier", {"type": "c45", "params": {"min_samples_leaf": "2"}})
        ),
        "min_samples_leaf must be an integer >= 1, got '2'",
    ),
    (
        "unknown hyperparameter",
        lambda: doc(setitem(errand, "classifier", {"type": "knn", "params": {"depth": 3}})),
        "bad hyperparameters for classifier 'knn'",
    ),
    (
        "unknown classifier",
        lambda: doc(setitem(errand, "classifier", {"type": "oracle"})),
        "unknown classifier type 'oracle'",
    ),
    (
        "unknown key",
        lambda: doc(lambda d: errand(d)["states"][0].update(colour="red")),
        "unknown key 'colour'",
    ),
    (
        "an invalid name",
        lambda: doc(lambda d: errand(d)["states"][2].update(name="take a rest!")),
        "is not a valid name",
    ),
    (
        "a flag no child has",
        lambda: doc(lambda d: errand(d)["features"].append("flag(lost)")),
        "no child automaton has a flag state 'lost'",
    ),
    (
        "another world",
        lambda: doc(setitem(ident, "world", "servo")),
        "document is for world 'servo', expected 'testbed'",
    ),
    ("not UTF-8", lambda: b'{"format": "\xff\xfe"}', "not UTF-8"),
    ("not an object", lambda: "[1, 2, 3]", "must be a JSON object, got list"),
    (
        "main not among the automata",
        lambda: doc(setitem(ident, "main", "ghost")),
        "main automaton 'ghost' is not among its automata",
    ),
    (
        "provided is not a boolean",
        lambda: doc(lambda d: errand(d)["examples"][0].update(provided="no")),
        "provided must be a boolean, got a string",
    ),
    (
        "an integer of 401 digits",
        lambda: doc().replace("0.9", "9" * 401, 1),
        "has 401 digits, the limit is 18",
    ),
    (
        "a chain of 1,000 automata",
        lambda: json.dumps(chain_document(1_000)),
        "nested 33 deep, the limit is 32",
    ),
    (
        "a state name ending in a newline",
        lambda: doc(lambda d: errand(d)["states"][2].update(name="rest\n")),
        "'rest\\n' is not a valid name",
    ),
    (
        "too many states",
        lambda: doc(
            lambda d: errand(d)["states"].extend(
                {"name": f"r{i}", "run": "rest"} for i in range(1_000)
            )
        ),
        "1003 states, the limit is 1000",
    ),
    (
        "an automaton named like a basic behavior",
        lambda: doc(lambda d: (errand(d).update(name="rest"), d.update(main="rest"))),
        "'rest' is both a basic behavior and an automaton",
    ),
]


def test_there_are_at_least_twenty() -> None:
    assert len(HOSTILE) >= 20
    assert len({name for name, _, _ in HOSTILE}) == len(HOSTILE)


def test_the_unmodified_document_imports() -> None:
    lib = library()
    done = lib.import_text(doc())
    assert [(d.name, d.stored) for d in done] == [("fetch", False), ("errand", False)]
    changed = doc(lambda d: errand(d)["examples"].pop())
    assert [(d.name, d.version) for d in lib.import_text(changed)] == [("fetch", 1), ("errand", 2)]


@pytest.mark.parametrize(("name", "make", "message"), HOSTILE, ids=[h[0] for h in HOSTILE])
def test_hostile_document_is_rejected(
    name: str, make: Callable[[], str | bytes], message: str
) -> None:
    lib = library()
    before = [(r.name, r.version) for r in lib.db.latest()]
    with pytest.raises(HitabError) as info:
        lib.import_text(make())
    assert message in str(info.value), f"{name}: {info.value}"
    assert [(r.name, r.version) for r in lib.db.latest()] == before
    assert dumps(lib.export("errand")) == dumps(GOOD)

"""The ``hitab.automaton/1`` document: automata as versioned, diffable JSON-able data.

A document holds one main automaton and every library automaton it uses::

    {
      "format": "hitab.automaton/1",
      "world": "testbed",
      "main": "patrol",
      "automata": [
        {
          "name": "patrol",
          "params": [],
          "states": [
            {"name": "start", "kind": "start"},
            {"name": "go-home", "run": "goto(home)"},
            {"name": "done", "kind": "flag"}
          ],
          "features": ["distance-to(home)"],
          "classifier": {"type": "c45", "params": {}},
          "examples": [
            {"from": "start", "to": "go-home", "values": {"distance-to(home)": 7.5}}
          ]
        }
      ]
    }

A state either has a ``kind`` (``start``, ``flag``, ``increment-counter``, ``reset-counter``) or
``run``s a reference to a basic behavior or an automaton (the kind is then inferred from the
name). Examples keep the values of every
feature that was recorded, keyed by reference text; the classifiers are rebuilt from them on load.
A default example (recorded automatically after a change of state) carries ``"provided": false``.

Loading checks the structure strictly (unknown keys, wrong types, NaN, sizes) and then every
reference through :class:`~hitab.model.automaton.Catalog`; every failure is a
:class:`~hitab.errors.FormatError` or :class:`~hitab.errors.DefinitionError` naming the problem.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from collections.abc import Callable, Mapping
from typing import Any

from hitab.errors import DefinitionError, FormatError, HitabError
from hitab.model.automaton import (
    MAX_EXAMPLES,
    MAX_STATES,
    MAX_VALUES,
    Automaton,
    Catalog,
    ClassifierSpec,
    Example,
    State,
    StateKind,
    Vocabulary,
    check_count,
)
from hitab.model.refs import Ref

FORMAT = "hitab.automaton/1"
"""The format tag of the current document version."""

MAX_DOCUMENT_BYTES = 32 * 1024 * 1024
"""Largest document text."""
MAX_DEPTH = 12
"""Deepest nesting of JSON arrays and objects in a document."""
MAX_AUTOMATA = 1_000
"""Most automata in one document."""
MAX_INT_DIGITS = 18
"""Longest integer literal (below 2**63); larger values are written as floats (``1e30``)."""

_SPECIAL_KINDS = {
    StateKind.START.value,
    StateKind.FLAG.value,
    StateKind.INCREMENT_COUNTER.value,
    StateKind.RESET_COUNTER.value,
}


def automaton_to_dict(a: Automaton) -> dict[str, Any]:
    """One automaton as JSON-able data (the entries of a document's ``automata`` list)."""
    states: list[dict[str, Any]] = []
    for s in a.states:
        if s.run is None:
            states.append({"name": s.name, "kind": s.kind.value})
        else:
            states.append({"name": s.name, "run": str(s.run)})
    return {
        "name": a.name,
        "params": list(a.params),
        "states": states,
        "features": [str(f) for f in a.features],
        "classifier": {"type": a.classifier.type, "params": dict(a.classifier.params)},
        "examples": [_example_to_dict(e) for e in a.examples],
    }


def _example_to_dict(e: Example) -> dict[str, Any]:
    d: dict[str, Any] = {
        "from": e.from_state,
        "to": e.to_state,
        "values": dict(sorted(e.values.items())),
    }
    if not e.provided:
        d["provided"] = False  # written only for default examples, so older documents are unchanged
    return d


def to_document(main: Automaton, catalog: Catalog, world: str) -> dict[str, Any]:
    """A document holding ``main`` and every library automaton it uses (dependencies first)."""
    deps = list(catalog.dependencies(main))
    return {
        "format": FORMAT,
        "world": world,
        "main": main.name,
        "automata": [automaton_to_dict(a) for a in [*deps, main]],
    }


def dumps(doc: Mapping[str, Any]) -> str:
    """Serialise a document as stable, diffable JSON text (sorted keys where order is free)."""
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def _reject_constant(name: str) -> float:
    raise FormatError(f"JSON constant {name} is not allowed (values must be finite numbers)")


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise FormatError(f"duplicate key {k[:60]!r} in a JSON object")
        out[k] = v
    return out


def _bounded_int(text: str) -> int:
    digits = len(text.lstrip("-"))
    if digits > MAX_INT_DIGITS:
        raise FormatError(
            f"integer {text[:20]}... has {digits} digits, the limit is {MAX_INT_DIGITS} "
            "(write a large value as a float, e.g. 1e30)"
        )
    return int(text)


def parse_json(text: str, *, max_depth: int = MAX_DEPTH) -> Any:
    """Parse JSON text strictly: no NaN or infinity, no duplicate keys (JSON parsers disagree
    on which one wins), no integer longer than :data:`MAX_INT_DIGITS` digits, no nesting
    deeper than ``max_depth``.

    Raises:
        FormatError: the message says which rule the text breaks, or where it is not JSON.
    """
    depth = 0
    in_string = escape = False
    for ch in text:
        if in_string:
            if escape:
                escape = False
            elif ch == "\\":
                escape = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > max_depth:
                raise FormatError(f"the JSON is nested deeper than {max_depth} levels")
        elif ch in "]}":
            depth -= 1
    try:
        return json.loads(
            text,
            parse_constant=_reject_constant,
            parse_int=_bounded_int,
            object_pairs_hook=_unique_keys,
        )
    except json.JSONDecodeError as e:
        raise FormatError(f"not valid JSON: {e.msg} at line {e.lineno}, column {e.colno}") from None
    except FormatError:
        raise
    except (ValueError, RecursionError) as e:
        raise FormatError(f"not a valid JSON document: {e}") from None


def loads(text: str | bytes) -> dict[str, Any]:
    """Parse document text with the limits of :func:`parse_json` and :data:`MAX_DOCUMENT_BYTES`
    (the structure: :func:`parse`)."""
    if isinstance(text, bytes):
        if len(text) > MAX_DOCUMENT_BYTES:
            raise FormatError(f"document is {len(text)} bytes, the limit is {MAX_DOCUMENT_BYTES}")
        try:
            text = text.decode("utf-8")
        except UnicodeDecodeError as e:
            raise FormatError(f"document is not UTF-8: {e}") from None
    if len(text) > MAX_DOCUMENT_BYTES:
        raise FormatError(f"document is {len(text)} characters, the limit is {MAX_DOCUMENT_BYTES}")
    doc = parse_json(text)
    if not isinstance(doc, dict):
        raise FormatError(f"a document must be a JSON object, got {type(doc).__name__}")
    return doc


def _expect(value: Any, typ: type | tuple[type, ...], where: str) -> Any:
    if not isinstance(value, typ) or (typ is not bool and isinstance(value, bool)):
        names = typ.__name__ if isinstance(typ, type) else " or ".join(t.__name__ for t in typ)
        got = "null" if value is None else type(value).__name__
        raise FormatError(f"{where} must be {_json_name(names)}, got {_json_name(got)}")
    return value


def _json_name(py: str) -> str:
    table = {
        "dict": "an object",
        "list": "an array",
        "str": "a string",
        "int": "an integer",
        "float": "a number",
        "bool": "a boolean",
        "int or float": "a number",
    }
    return table.get(py, py)


def _keys(d: Mapping[str, Any], allowed: set[str], required: set[str], where: str) -> None:
    extra = sorted(set(d) - allowed)
    if extra:
        raise FormatError(
            f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(sorted(allowed))})"
        )
    missing = sorted(required - set(d))
    if missing:
        raise FormatError(f"{where}: missing key {missing[0]!r}")


def automaton_from_dict(
    d: Any, where: str = "automaton", *, check_spec: SpecCheck | None = None
) -> Automaton:
    """Build one automaton from its data, checking the structure (not the references).

    ``check_spec`` checks the classifier spec too (see :data:`SpecCheck`).
    """
    _expect(d, dict, where)
    _keys(
        d,
        {"name", "params", "states", "features", "classifier", "examples"},
        {"name", "states"},
        where,
    )
    name = _expect(d["name"], str, f"{where}.name")
    where = f"automaton {name!r}"
    params = _expect(d.get("params", []), list, f"{where}: params")
    for p in params:
        _expect(p, str, f"{where}: each parameter")
    states: list[State] = []
    raw_states = _expect(d["states"], list, f"{where}: states")
    # Counted before building anything: a hostile document may hold a million of them.
    check_count(len(raw_states), MAX_STATES, "states", where)
    for i, s in enumerate(raw_states):
        sw = f"{where}, state {i}"
        _expect(s, dict, sw)
        _keys(s, {"name", "kind", "run"}, {"name"}, sw)
        sname = _expect(s["name"], str, f"{sw}: name")
        sw = f"{where}, state {sname!r}"
        if "run" in s:
            run = Ref.parse(_expect(s["run"], str, f"{sw}: run"))
            if "kind" in s:
                raise FormatError(f"{sw}: a state that runs something takes no 'kind'")
            # Whether 'run' names a behavior or an automaton is settled against the catalog in
            # parse(); until then it is recorded as a behavior.
            states.append(State(sname, StateKind.BEHAVIOR, run))
        else:
            kind = s.get("kind")
            if kind not in _SPECIAL_KINDS:
                raise FormatError(
                    f"{sw}: needs 'run' (a behavior or automaton) or a 'kind' among "
                    f"{', '.join(sorted(_SPECIAL_KINDS))}, got kind {kind!r}"
                )
            states.append(State(sname, StateKind(kind)))
    features = [
        Ref.parse(_expect(f, str, f"{where}: each feature"))
        for f in _expect(d.get("features", []), list, f"{where}: features")
    ]
    clf = _expect(d.get("classifier", {"type": "c45"}), dict, f"{where}: classifier")
    _keys(clf, {"type", "params"}, {"type"}, f"{where}: classifier")
    hyper = _expect(clf.get("params", {}), dict, f"{where}: classifier params")
    for k, v in hyper.items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            _finite(v, f"{where}: classifier parameter {k!r}")
    spec = ClassifierSpec(_expect(clf["type"], str, f"{where}: classifier type"), hyper)
    _probe(spec, where, check_spec)
    examples: list[Example] = []
    raw_examples = _expect(d.get("examples", []), list, f"{where}: examples")
    check_count(len(raw_examples), MAX_EXAMPLES, "examples", where)
    for i, e in enumerate(raw_examples):
        ew = f"{where}, example {i}"
        _expect(e, dict, ew)
        _keys(e, {"from", "to", "values", "provided"}, {"from", "to", "values"}, ew)
        provided = _expect(e.get("provided", True), bool, f"{ew}: provided")
        values = _expect(e["values"], dict, f"{ew}: values")
        check_count(len(values), MAX_VALUES, "feature values", ew)
        examples.append(
            Example(
                _expect(e["from"], str, f"{ew}: from"),
                _expect(e["to"], str, f"{ew}: to"),
                {str(k): _finite(v, f"{ew}: value of {k!r}") for k, v in values.items()},
                provided,
            )
        )
    return Automaton(name, tuple(states), tuple(features), tuple(params), tuple(examples), spec)


def _finite(value: Any, where: str) -> float:
    _expect(value, (int, float), where)
    try:
        out = float(value)
    except OverflowError:  # an integer beyond float range (documents not read by loads)
        raise FormatError(f"{where} is beyond the range of a float") from None
    if not math.isfinite(out):
        raise FormatError(f"{where} is not finite")
    return out


SpecCheck = Callable[[ClassifierSpec], None]
"""Checks a classifier spec (type known, hyperparameters valid), raising ``HitabError`` if not:
:func:`hitab.learn.check_spec`. The model cannot check specs itself: the classifiers live
in the layer above it."""


def _probe(spec: ClassifierSpec, where: str, check: SpecCheck | None) -> None:
    """Reject unknown classifier types and bad hyperparameters now, with a clear message."""
    if check is None:
        return
    try:
        check(spec)
    except HitabError as e:
        raise FormatError(f"{where}: {e}") from None


def world_of(doc: Any) -> str:
    """Check a document's header (format version, keys) and return the name of its world."""
    _expect(doc, dict, "document")
    fmt = doc.get("format")
    if fmt != FORMAT:
        if isinstance(fmt, str) and fmt.startswith("hitab.automaton/"):
            raise FormatError(f"unsupported format version {fmt!r}, this hitab reads {FORMAT!r}")
        raise FormatError(f"not a hitab automaton document: format is {fmt!r}, expected {FORMAT!r}")
    _keys(
        doc,
        {"format", "world", "main", "automata"},
        {"format", "world", "main", "automata"},
        "document",
    )
    return str(_expect(doc["world"], str, "document: world"))


def parse(
    doc: Any,
    vocabulary: Vocabulary,
    library: Catalog | None = None,
    world: str | None = None,
    *,
    replace: bool = False,
    check_spec: SpecCheck | None = None,
) -> tuple[Automaton, Catalog]:
    """Check a document and return its main automaton and a catalog holding its automata.

    Args:
        doc: the parsed JSON document.
        vocabulary: the vocabulary of the document's world.
        library: automata already known (the document's automata are added to a copy of it).
        world: the expected world name; None accepts any.
        replace: a document automaton named like a library automaton replaces it (a new
            version), and every library automaton is checked again against the replacement, so
            recursion through the library is found; without it, that is an error.
        check_spec: checks every classifier spec (see :data:`SpecCheck`); the loaders
            of :mod:`hitab.training` and the CLI pass :func:`hitab.learn.check_spec`.

    Raises:
        FormatError: malformed structure or wrong format version.
        DefinitionError: a reference that does not resolve, recursion, bad bindings.
    """
    wname = world_of(doc)
    if world is not None and wname != world:
        raise FormatError(f"document is for world {wname!r}, expected {world!r}")
    main = _expect(doc["main"], str, "document: main")
    raw = _expect(doc["automata"], list, "document: automata")
    if len(raw) > MAX_AUTOMATA:
        raise FormatError(f"document holds {len(raw)} automata, the limit is {MAX_AUTOMATA}")
    automata = [
        automaton_from_dict(a, f"automata[{i}]", check_spec=check_spec) for i, a in enumerate(raw)
    ]
    names = [a.name for a in automata]
    dup = sorted(n for n, k in Counter(names).items() if k > 1)
    if dup:
        raise FormatError(f"document defines automaton {dup[0]!r} twice")
    if main not in names:
        raise FormatError(f"document's main automaton {main!r} is not among its automata")
    base = dict(library.automata) if library is not None else {}
    known = set(base) | set(names)
    fixed = []
    for a in automata:
        states = []
        for s in a.states:
            if s.run is not None:
                kind = StateKind.AUTOMATON if s.run.name in known else StateKind.BEHAVIOR
                if s.run.name in known and s.run.name in vocabulary.behaviors:
                    raise DefinitionError(
                        f"automaton {a.name!r}, state {s.name!r}: {s.run.name!r} is both a basic "
                        "behavior and an automaton"
                    )
                s = State(s.name, kind, s.run)
            states.append(s)
        fixed.append(a.replace(states=tuple(states)))
    if replace:
        catalog = Catalog(vocabulary)
        catalog.add_all([*(a for n, a in base.items() if n not in names), *fixed])
        return catalog[main], catalog
    for a in fixed:
        if a.name in base:
            raise DefinitionError(f"automaton {a.name!r} is already in the library")
    catalog = Catalog(vocabulary, base.values())
    catalog.add_all(fixed)
    return catalog[main], catalog

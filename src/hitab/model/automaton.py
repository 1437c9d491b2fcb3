"""Hierarchical finite-state automata: states, examples, and their validation.

An :class:`Automaton` is the tuple ``<S, B, F, T>`` of the dissertation (section 4.1): its states
(``start``, behaviour states, automaton states, flag states and the two counter states), the
features its transitions may read, optional free parameters, and the examples its transition
classifiers are learned from. The examples are the source of truth; the classifiers are derived
from them by :func:`hitab.learn.fit_transitions`.

An automaton names its behaviors and sub-automata; a :class:`Catalog` (a world's
:class:`Vocabulary` plus a library of automata) resolves those names. :meth:`Catalog.check`
rejects every ill-formed definition with a :class:`~hitab.errors.DefinitionError` whose message
names the automaton, the state or feature, and the problem.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from functools import cached_property
from types import MappingProxyType
from typing import Any

import numpy as np

from hitab.errors import DefinitionError
from hitab.model.behaviors import BasicBehavior, TargetSpec
from hitab.model.features import BOOLEAN, Column, Domain, FeatureSpec
from hitab.model.refs import Ref, check_name

START = "start"
"""Name of the start state every automaton has."""

# Limits: far above what training produces (the trainer's form offers 64 states and 64
# features), low enough that checking and learning a hostile definition stays quick.
MAX_STATES = 1_000
"""Most states of one automaton."""
MAX_FEATURES = 1_000
"""Most selected features of one automaton."""
MAX_PARAMS = 64
"""Most free parameters of one automaton."""
MAX_EXAMPLES = 200_000
"""Most examples of one automaton."""
MAX_VALUES = 10_000
"""Most recorded feature values in one example."""
MAX_NESTING = 32
"""Most automata nested inside one another (an automaton that runs no automaton is at 1)."""


def check_count(n: int, limit: int, what: str, where: str) -> None:
    """Refuse ``n`` items of ``what`` beyond ``limit``, naming ``where``.

    Raises:
        DefinitionError: ``n > limit``.
    """
    if n > limit:
        raise DefinitionError(f"{where}: {n} {what}, the limit is {limit}")


class StateKind(StrEnum):
    """What a state does when it is the current state."""

    START = "start"
    """Idles until a transition fires. Every automaton has exactly one, named ``start``."""
    BEHAVIOR = "behavior"
    """Runs a basic behavior of the world."""
    AUTOMATON = "automaton"
    """Runs another automaton from the library (a fresh instance on each entry)."""
    FLAG = "flag"
    """Raises the flag of the same name on this instance and returns to ``start`` at once."""
    INCREMENT_COUNTER = "increment-counter"
    """Adds one to this instance's counter on entry (one-shot)."""
    RESET_COUNTER = "reset-counter"
    """Sets this instance's counter to zero on entry (one-shot)."""


COUNTER_KINDS = (StateKind.INCREMENT_COUNTER, StateKind.RESET_COUNTER)


def _a(word: str) -> str:
    """``word`` with its indefinite article, for messages ("an automaton", "a flag")."""
    return f"{'an' if word and word[0] in 'aeiou' else 'a'} {word}"


@dataclass(frozen=True)
class State:
    """One state of an automaton.

    Args:
        name: unique within the automaton.
        kind: what the state does.
        run: for behavior and automaton states, what runs, with its parameter bindings.
    """

    name: str
    kind: StateKind
    run: Ref | None = None

    def __post_init__(self) -> None:
        check_name(self.name, "state name")
        raw: object = self.kind  # files and callers may pass the kind's text
        if not isinstance(raw, StateKind):
            try:
                object.__setattr__(self, "kind", StateKind(str(raw)))
            except ValueError:
                kinds = ", ".join(k.value for k in StateKind)
                raise DefinitionError(
                    f"state {self.name!r} has unknown kind {self.kind!r}, expected one of: {kinds}"
                ) from None
        needs_run = self.kind in (StateKind.BEHAVIOR, StateKind.AUTOMATON)
        if needs_run and self.run is None:
            raise DefinitionError(f"state {self.name!r} ({self.kind.value}) must say what it runs")
        if not needs_run and self.run is not None:
            raise DefinitionError(
                f"state {self.name!r} is {_a(self.kind.value)} state and cannot run {self.run}"
            )
        if self.kind is StateKind.START and self.name != START:
            raise DefinitionError(f"the start state must be named 'start', got {self.name!r}")
        if self.kind is not StateKind.START and self.name == START:
            raise DefinitionError("the name 'start' is reserved for the start state")

    @property
    def one_shot_kind(self) -> bool:
        """True for counter states (flag states return to start at once)."""
        return self.kind in COUNTER_KINDS


@dataclass(frozen=True)
class Example:
    """A demonstration example ``<S_t, f_t, S_t+1>``.

    Args:
        from_state: the state the agent was in.
        to_state: the state the demonstrator chose.
        values: the value of every feature available to the trainee, keyed by its reference text
            (``"distance-to(home)"``). The automaton's selected features are a projection of it.
        provided: True if the demonstrator gave this example (a change of state or an explicit
            "keep doing this"); False for the default example recorded automatically after a
            change (Table 4.3 of the dissertation counts both kinds).
    """

    from_state: str
    to_state: str
    values: Mapping[str, float] = field(hash=False)
    provided: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", MappingProxyType(dict(self.values)))
        if not isinstance(self.provided, bool):
            raise DefinitionError(f"provided must be a boolean, got {self.provided!r}")


@dataclass(frozen=True)
class ClassifierSpec:
    """Which classifier learns the transitions, and its hyperparameters.

    Args:
        type: registry name (``"c45"``, ``"knn"``, ``"svm"``).
        params: keyword hyperparameters.
    """

    type: str = "c45"
    params: Mapping[str, Any] = field(default_factory=dict, hash=False)


BUILTIN_FEATURES = ("done", "failed", "counter", "child-counter")
"""Built-in features every automaton may read, besides ``flag(name)``."""

COUNTER_DOMAIN = Domain.continuous(0.0, 10.0)
"""Domain of ``counter`` and ``child-counter``; the bounds are for scaling, counts may exceed 10."""


def builtin_domain(ref: Ref) -> Domain | None:
    """Domain of a built-in feature reference, or None if ``ref`` is not built in."""
    if ref.name in ("done", "failed") and not ref.args:
        return BOOLEAN
    if ref.name == "flag" and len(ref.args) == 1:
        return BOOLEAN
    if ref.name in ("counter", "child-counter") and not ref.args:
        return COUNTER_DOMAIN
    return None


def builtin_flag(ref: Ref) -> str | None:
    """The child flag a built-in feature reads (``done``, ``failed`` or ``flag(x)``), else None."""
    if ref.name in ("done", "failed") and not ref.args:
        return ref.name
    if ref.name == "flag" and len(ref.args) == 1:
        return ref.args[0]
    return None


@dataclass(frozen=True)
class Automaton:
    """A hierarchical finite-state automaton (a Moore machine).

    Local consistency (names, duplicates, the start state, examples naming real states) is checked
    here; references to the world and the library are checked by :meth:`Catalog.check`.

    Args:
        name: the automaton's name in the library.
        states: its states; must include ``State("start", StateKind.START)``.
        features: the features its transitions read.
        params: free parameters; behaviors and features inside may be bound to them.
        examples: the training examples.
        classifier: which classifier learns each state's transitions.
    """

    name: str
    states: tuple[State, ...]
    features: tuple[Ref, ...] = ()
    params: tuple[str, ...] = ()
    examples: tuple[Example, ...] = ()
    classifier: ClassifierSpec = field(default_factory=ClassifierSpec)

    def __post_init__(self) -> None:
        check_name(self.name, "automaton name")
        for attr in ("states", "features", "params", "examples"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        object.__setattr__(self, "features", tuple(Ref.parse(f) for f in self.features))
        where = f"automaton {self.name!r}"
        check_count(len(self.states), MAX_STATES, "states", where)
        check_count(len(self.features), MAX_FEATURES, "features", where)
        check_count(len(self.params), MAX_PARAMS, "parameters", where)
        check_count(len(self.examples), MAX_EXAMPLES, "examples", where)
        seen: set[str] = set()
        for s in self.states:
            if not isinstance(s, State):
                raise DefinitionError(f"{where}: states must be State objects, got {s!r}")
            if s.name in seen:
                raise DefinitionError(f"{where}: duplicate state name {s.name!r}")
            seen.add(s.name)
        if START not in seen:
            raise DefinitionError(f"{where}: has no 'start' state")
        for p in self.params:
            check_name(p, f"{where}: parameter name")
        if len(set(self.params)) != len(self.params):
            raise DefinitionError(f"{where}: duplicate parameter names in {list(self.params)}")
        dup = {t for t, n in Counter(str(f) for f in self.features).items() if n > 1}
        if dup:
            raise DefinitionError(f"{where}: feature {sorted(dup)[0]!r} is listed twice")
        kinds = {s.name: s.kind for s in self.states}
        for i, ex in enumerate(self.examples):
            if not isinstance(ex, Example):
                raise DefinitionError(f"{where}: example {i} is not an Example: {ex!r}")
            for end, name in (("from", ex.from_state), ("to", ex.to_state)):
                if name not in kinds:
                    raise DefinitionError(f"{where}: example {i} goes {end} unknown state {name!r}")
            check_count(len(ex.values), MAX_VALUES, "feature values", f"{where}: example {i}")
            if kinds[ex.from_state] is StateKind.FLAG:
                raise DefinitionError(
                    f"{where}: example {i} starts in flag state {ex.from_state!r}, but a flag "
                    "state returns to 'start' at once and never makes a transition"
                )
            for key, v in ex.values.items():
                if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                    raise DefinitionError(
                        f"{where}: example {i} has a non-finite or non-numeric value {v!r} "
                        f"for feature {key!r}"
                    )

    # Cached on the (frozen) automaton: rebuilt per state, they made checking and learning an
    # automaton quadratic in its number of states.
    @cached_property
    def state_names(self) -> tuple[str, ...]:
        """State names in definition order (their index is the state's label)."""
        return tuple(s.name for s in self.states)

    # Plain dicts (never handed out), so that an automaton still pickles.
    @cached_property
    def _state_index(self) -> dict[str, int]:
        return {name: i for i, name in enumerate(self.state_names)}

    @cached_property
    def _rows_from(self) -> dict[str, tuple[int, ...]]:
        rows: dict[str, list[int]] = {}
        for i, ex in enumerate(self.examples):
            rows.setdefault(ex.from_state, []).append(i)
        return {k: tuple(v) for k, v in rows.items()}

    def state(self, name: str) -> State:
        """The state called ``name``."""
        return self.states[self.index(name)]

    def index(self, name: str) -> int:
        """The index (classifier label) of state ``name``."""
        i = self._state_index.get(name)
        if i is None:
            raise DefinitionError(f"automaton {self.name!r} has no state {name!r}")
        return i

    def examples_from(self, state: str) -> tuple[int, ...]:
        """Indices in :attr:`examples` of the examples leaving ``state``, in order."""
        return self._rows_from.get(state, ())

    @property
    def flags(self) -> tuple[str, ...]:
        """Names of this automaton's flag states, in definition order."""
        return tuple(s.name for s in self.states if s.kind is StateKind.FLAG)

    def replace(self, **changes: Any) -> Automaton:
        """A copy with some fields changed (validated again)."""
        d: dict[str, Any] = {
            "name": self.name,
            "states": self.states,
            "features": self.features,
            "params": self.params,
            "examples": self.examples,
            "classifier": self.classifier,
        }
        d.update(changes)
        return Automaton(**d)


@dataclass(frozen=True)
class Vocabulary:
    """What a world offers automata: features, basic behaviors and targets, by name."""

    features: Mapping[str, FeatureSpec]
    behaviors: Mapping[str, BasicBehavior]
    targets: Mapping[str, TargetSpec]

    def __post_init__(self) -> None:
        for kind, table in (
            ("feature", self.features),
            ("behavior", self.behaviors),
            ("target", self.targets),
        ):
            for key, item in table.items():
                check_name(key, f"{kind} name")
                if item.name != key:
                    raise DefinitionError(f"{kind} registered as {key!r} is named {item.name!r}")
        for name in self.features:
            if name in BUILTIN_FEATURES or name == "flag":
                raise DefinitionError(f"world feature {name!r} shadows a built-in feature")

    @classmethod
    def build(
        cls,
        features: Iterable[FeatureSpec],
        behaviors: Iterable[BasicBehavior],
        targets: Iterable[TargetSpec],
    ) -> Vocabulary:
        """Index lists of specs by name, rejecting duplicates."""

        def index(kind: str, items: Iterable[Any]) -> dict[str, Any]:
            out: dict[str, Any] = {}
            for it in items:
                if it.name in out:
                    raise DefinitionError(f"duplicate {kind} name {it.name!r}")
                out[it.name] = it
            return out

        return cls(
            index("feature", features), index("behavior", behaviors), index("target", targets)
        )


def _cycle(pending: Mapping[str, Automaton]) -> str:
    """One cycle among automata that each run another of ``pending``, as ``a -> b -> a``.

    Every automaton of ``pending`` runs at least one other automaton of ``pending`` (that is
    why none could be added), so following such a state from any of them must come back.
    """

    def next_of(name: str) -> str:
        return min(
            s.run.name
            for s in pending[name].states
            if s.run is not None
            and s.kind is StateKind.AUTOMATON
            and s.run.name in pending
            and s.run.name != name
        )

    path = [min(pending)]
    while path.count(path[-1]) < 2:
        path.append(next_of(path[-1]))
    return " -> ".join(path[path.index(path[-1]) :])


def _suggest(name: str, options: Iterable[str]) -> str:
    import difflib

    close = difflib.get_close_matches(name, list(options), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


class Catalog:
    """A world's vocabulary plus a library of automata: everything a reference can name.

    Args:
        vocabulary: the world's features, behaviors and targets.
        automata: library automata, checked as they are added (dependencies first).
    """

    def __init__(self, vocabulary: Vocabulary, automata: Iterable[Automaton] = ()) -> None:
        self.vocabulary = vocabulary
        self._automata: dict[str, Automaton] = {}
        self._nesting: dict[str, int] = {}
        self.memo: dict[tuple[Any, ...], Any] = {}
        """Data derived from automata (e.g. their fitted transitions, :mod:`hitab.learn`), keyed
        by tuples whose second item is the automaton's name; replacing an automaton drops
        them."""
        self.add_all(automata)

    @property
    def automata(self) -> Mapping[str, Automaton]:
        """The library, by name."""
        return MappingProxyType(self._automata)

    def __contains__(self, name: object) -> bool:
        return name in self._automata

    def __getitem__(self, name: str) -> Automaton:
        try:
            return self._automata[name]
        except KeyError:
            raise DefinitionError(
                f"no automaton {name!r} in the library{_suggest(name, self._automata)}"
            ) from None

    def add(self, automaton: Automaton, *, replace: bool = False) -> Automaton:
        """Check ``automaton`` against the catalog and add it to the library."""
        if automaton.name in self._automata and not replace:
            raise DefinitionError(f"the library already has an automaton {automaton.name!r}")
        if automaton.name in self.vocabulary.behaviors:
            raise DefinitionError(
                f"automaton name {automaton.name!r} is already a basic behavior of the world"
            )
        self.check(automaton)
        if automaton.name in self._automata:
            self._nesting.clear()  # the automata running the old version may nest differently
        self._automata[automaton.name] = automaton
        self.memo = {k: v for k, v in self.memo.items() if k[1] != automaton.name}
        return automaton

    def add_all(self, automata: Iterable[Automaton]) -> None:
        """Add several automata in any order, resolving dependencies among them."""
        pending = {a.name: a for a in automata}
        # Each automaton's children, found once (not once per pass over every state).
        runs = {
            a.name: {
                s.run.name
                for s in a.states
                if s.kind is StateKind.AUTOMATON and s.run is not None and s.run.name != a.name
            }
            for a in pending.values()
        }
        while pending:
            ready = [a for a in pending.values() if runs[a.name].isdisjoint(pending)]
            if not ready:
                raise DefinitionError(
                    f"recursion: these automata contain each other: {_cycle(pending)}"
                )
            for a in ready:
                self.add(a)
                del pending[a.name]

    def resolve_run(self, ref: Ref) -> StateKind:
        """Whether ``ref`` names a library automaton or a basic behavior."""
        in_lib = ref.name in self._automata
        in_world = ref.name in self.vocabulary.behaviors
        if in_lib and in_world:
            raise DefinitionError(f"{ref.name!r} is both a basic behavior and a library automaton")
        if in_lib:
            return StateKind.AUTOMATON
        if in_world:
            return StateKind.BEHAVIOR
        options = [*self._automata, *self.vocabulary.behaviors]
        raise DefinitionError(
            f"unknown behavior or automaton {ref.name!r}{_suggest(ref.name, options)}"
        )

    def params_of(self, ref: Ref, kind: StateKind) -> tuple[str, ...]:
        """The parameter names of what ``ref`` runs."""
        if kind is StateKind.AUTOMATON:
            return self._automata[ref.name].params
        return self.vocabulary.behaviors[ref.name].params

    def _check_bindings(self, where: str, ref: Ref, params: Sequence[str], a: Automaton) -> None:
        if len(ref.args) != len(params):
            want = f"{ref.name}({', '.join(params)})" if params else ref.name
            raise DefinitionError(
                f"{where}: {ref} has {len(ref.args)} argument(s), expected {len(params)}: {want}"
            )
        targets = self.vocabulary.targets
        for arg in ref.args:
            if arg in a.params:
                continue
            if arg not in targets:
                raise DefinitionError(
                    f"{where}: argument {arg!r} of {ref} is neither a target of the world nor a "
                    f"parameter of {a.name!r}{_suggest(arg, [*targets, *a.params])}"
                )

    def feature_domain(self, ref: Ref, a: Automaton) -> Domain:
        """The domain of feature ``ref`` as read by automaton ``a`` (checked)."""
        where = f"automaton {a.name!r}, feature {str(ref)!r}"
        dom = builtin_domain(ref)
        if dom is not None:
            return dom
        if ref.name in BUILTIN_FEATURES or ref.name == "flag":
            arity = "exactly one argument" if ref.name == "flag" else "no arguments"
            raise DefinitionError(f"{where}: the built-in feature {ref.name!r} takes {arity}")
        spec = self.vocabulary.features.get(ref.name)
        if spec is None:
            options = [*self.vocabulary.features, *BUILTIN_FEATURES]
            raise DefinitionError(f"{where}: unknown feature{_suggest(ref.name, options)}")
        self._check_bindings(where, ref, spec.params, a)
        return spec.domain

    def check(self, a: Automaton) -> None:
        """Check every reference of ``a``; raise :class:`DefinitionError` on the first problem."""
        if not isinstance(a, Automaton):
            raise DefinitionError(f"expected an Automaton, got {type(a).__name__}")
        targets = self.vocabulary.targets
        for p in a.params:
            if p in targets:
                raise DefinitionError(
                    f"automaton {a.name!r}: parameter {p!r} has the name of a world target, so "
                    "bindings to it would be ambiguous"
                )
        children: dict[str, Automaton] = {}
        for s in a.states:
            if s.run is None:
                continue
            where = f"automaton {a.name!r}, state {s.name!r}"
            if s.run.name == a.name:
                raise DefinitionError(f"{where}: recursion: {a.name!r} runs itself")
            kind = self.resolve_run(s.run)
            if kind is not s.kind:
                raise DefinitionError(
                    f"{where}: {s.run.name!r} is {_a(kind.value)}, but the state is declared as "
                    f"{_a(s.kind.value)} state"
                )
            if kind is StateKind.AUTOMATON and s.run.name not in children:
                child = self._automata[s.run.name]
                path = self._path_to(child.name, a.name)
                if path is not None:
                    chain = " -> ".join([a.name, *path])
                    raise DefinitionError(f"{where}: recursion: {chain}")
                children[child.name] = child
            self._check_bindings(where, s.run, self.params_of(s.run, kind), a)
        nesting = 1 + max((self.nesting(c) for c in children), default=0)
        if nesting > MAX_NESTING:
            raise DefinitionError(
                f"automaton {a.name!r}: automata nested {nesting} deep, the limit is {MAX_NESTING}"
            )
        child_flags = {f for c in children.values() for f in c.flags}
        for f in a.features:
            self.feature_domain(f, a)
            where = f"automaton {a.name!r}, feature {str(f)!r}"
            flag = builtin_flag(f)
            if (flag is not None or f.name == "child-counter") and not children:
                raise DefinitionError(
                    f"{where}: reads the current child automaton, but no state runs an automaton"
                )
            if f.name == "flag" and flag not in child_flags:
                raise DefinitionError(
                    f"{where}: no child automaton has a flag state {flag!r} "
                    f"(child flags: {sorted(child_flags) or 'none'})"
                )
        used = {arg for s in a.states if s.run for arg in s.run.args}
        used |= {arg for f in a.features for arg in f.args if f.name != "flag"}
        for p in a.params:
            if p not in used:
                raise DefinitionError(
                    f"automaton {a.name!r}: parameter {p!r} is declared but nothing is bound to it"
                )
        self.columns(a)

    def nesting(self, name: str) -> int:
        """How deep library automaton ``name`` nests: 1 if it runs no automaton, else one more
        than the deepest automaton it runs."""
        memo = self._nesting
        # Depth first without recursion (a hostile library may be deep); the stack is the path
        # from ``name``, one child pushed at a time.
        stack: list[tuple[str, list[str]]] = []

        def push(n: str) -> None:
            if any(n == m for m, _ in stack):
                raise DefinitionError(f"recursion: {n!r} runs an automaton that runs it")
            kids = {
                s.run.name
                for s in self[n].states
                if s.kind is StateKind.AUTOMATON and s.run is not None
            }
            stack.append((n, sorted(kids)))

        if name not in memo:
            push(name)
        while stack:
            top, kids = stack[-1]
            todo = next((k for k in kids if k not in memo), None)
            if todo is not None:
                push(todo)
                continue
            memo[top] = 1 + max((memo[k] for k in kids), default=0)
            stack.pop()
        return memo[name]

    def _path_to(self, start: str, goal: str) -> list[str] | None:
        """Chain of library automata from ``start`` that reaches ``goal``, if any."""
        stack: list[tuple[str, list[str]]] = [(start, [start])]
        seen: set[str] = set()
        while stack:
            name, path = stack.pop()
            if name == goal:
                return path
            if name in seen or name not in self._automata:
                continue
            seen.add(name)
            for s in self._automata[name].states:
                if s.kind is StateKind.AUTOMATON and s.run is not None:
                    stack.append((s.run.name, [*path, s.run.name]))
        return None

    def columns(self, a: Automaton) -> list[Column]:
        """The classifier columns of ``a``: one per selected feature, in order."""
        return [Column(str(f), self.feature_domain(f, a)) for f in a.features]

    def training_set(self, a: Automaton, state: str) -> tuple[np.ndarray, np.ndarray, list[int]]:
        """The examples leaving ``state``, projected onto ``a``'s features.

        Returns:
            ``(X, y, rows)``: X of shape (n, n_features), y of shape (n,) holding to-state indices,
            and the indices of those examples in ``a.examples``.
        """
        keys = [str(f) for f in a.features]
        rows = list(a.examples_from(state))
        X = np.empty((len(rows), len(keys)))
        for r, i in enumerate(rows):
            values = a.examples[i].values
            for j, k in enumerate(keys):
                if k not in values:
                    raise DefinitionError(
                        f"automaton {a.name!r}: example {i} has no value for feature {k!r}"
                    )
                X[r, j] = values[k]
        y = np.array([a.index(a.examples[i].to_state) for i in rows], dtype=np.intp)
        return X, y, rows

    def dependencies(self, a: Automaton) -> Iterator[Automaton]:
        """Every library automaton ``a`` uses, directly or not, dependencies first, once each."""
        seen: set[str] = set()
        # Depth first with an explicit stack (a chain of automata may be deeper than Python's
        # recursion limit): each entry is an automaton whose states are being visited, which
        # is yielded once they all are (``None`` for ``a`` itself).
        stack: list[tuple[Automaton | None, Iterator[State]]] = [(None, iter(a.states))]
        while stack:
            for s in stack[-1][1]:
                if s.kind is StateKind.AUTOMATON and s.run is not None and s.run.name not in seen:
                    seen.add(s.run.name)
                    child = self[s.run.name]
                    stack.append((child, iter(child.states)))
                    break
            else:
                done, _ = stack.pop()
                if done is not None:
                    yield done

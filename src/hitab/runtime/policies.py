"""Scripts: one rule that serves both as a scripted teacher and as a hand-coded baseline.

A :class:`Script` pairs an automaton's draft (its states and selected features) with the rule a
demonstrator follows: ``rule(state, features) -> Decision``, vectorised over rows, or a fixed
next-state distribution (``mix``) for random behaviors such as a random walk. The same script is
used two ways:

- as a **teacher** (:class:`ScriptTeacher`): it drives a training session one step at a time,
  so the trained automaton is learned from examples recorded on the teacher's state changes;
- as a **hand-coded behavior** (:func:`install_hand_coded`): the rule replaces the learned
  classifiers of a running program, so the very policy the teacher followed runs exactly, without
  training error. Comparing the two measures what training costs (or gains).

The rule must read only the draft's selected features, so that the hand-coded version sees what
the trained one sees.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hitab.errors import DefinitionError, HitabError
from hitab.model.automaton import Automaton, StateKind
from hitab.model.features import FloatArray, IntArray
from hitab.runtime.base import Runtime

Features = Mapping[str, FloatArray]
"""Feature columns by reference text, each an array of shape (n,)."""
BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class Decision:
    """Next states by cases: per row, the first case whose condition holds, else ``default``.

    Args:
        cases: ``(condition, state)`` pairs; a condition is a boolean array of shape (n,) (or a
            plain bool for every row).
        default: the state where no case holds.
    """

    cases: Sequence[tuple[BoolArray | bool, str]]
    default: str


RuleFn = Callable[[str, Features], Decision]
"""``rule(state, features) -> Decision``: the next state of rows that are in ``state``."""
CompiledRule = Callable[[int, FloatArray], int]
"""``compiled(state, x) -> next state``: a rule for one row, by state index (a Numba kernel)."""


def signed_angle(angle: ArrayLike) -> FloatArray:
    """A toroidal angle (radians, any value) as one in (-pi, pi]: what a rule compares with a
    turning threshold when it reads a bearing feature of period 2 pi."""
    a = np.asarray(angle, dtype=np.float64) % (2 * math.pi)
    return np.asarray(np.where(a > math.pi, a - 2 * math.pi, a), dtype=np.float64)


@dataclass(frozen=True)
class Script:
    """A scripted demonstrator of one automaton (see the module docstring).

    Args:
        draft: the automaton's structure: states, selected features, parameters.
        rule: the deterministic rule; exactly one of ``rule`` and ``mix`` is given.
        mix: next-state probabilities, the same from every state (a random walk).
        keep_every: as a teacher, add an explicit "keep doing this" example every this many
            steps spent in one state (None: never).
        stateless: the rule ignores its ``state`` argument (a ``mix`` always does). Hand-coded,
            such a script gives every state of a node one shared classifier, which the
            vectorised runtime calls once for all of the node's agents.
        compiled: the rule compiled (:func:`hitab.runtime.jit.kernel`), for the compiled
            backend: ``compiled(state, x) -> next state``, with state indices of the draft and
            ``x`` one feature row (array of shape (n_features,), in the draft's feature order).
            It must choose exactly as ``rule`` does (``hitab.domains.check_scripts`` checks it).
            A mix needs none: the compiled backend draws from it itself.
    """

    draft: Automaton
    rule: RuleFn | None = None
    mix: Mapping[str, float] | None = field(default=None, hash=False)
    keep_every: int | None = None
    stateless: bool = False
    compiled: CompiledRule | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if (self.rule is None) == (self.mix is None):
            raise DefinitionError(
                f"script of {self.draft.name!r}: give exactly one of rule and mix"
            )
        if self.mix is not None:
            for name, p in self.mix.items():
                self.draft.state(name)
                if p < 0:
                    raise DefinitionError(f"script of {self.draft.name!r}: negative p for {name}")
            if not np.isclose(sum(self.mix.values()), 1.0):
                raise DefinitionError(
                    f"script of {self.draft.name!r}: mix sums to {sum(self.mix.values())}, "
                    "expected 1"
                )

    @property
    def name(self) -> str:
        """The automaton's name."""
        return self.draft.name

    @cached_property
    def _index(self) -> dict[str, int]:
        return {s: i for i, s in enumerate(self.draft.state_names)}

    @cached_property
    def cumulative(self) -> FloatArray:
        """A mix's cumulative next-state probabilities in state order, the last one infinite."""
        if self.mix is None:
            raise DefinitionError(f"script of {self.name!r} has a rule, not a mix")
        p = np.zeros(len(self.draft.states))
        for name, q in self.mix.items():
            p[self._index[name]] = q
        cum = np.cumsum(p)
        cum[-1] = np.inf  # as a classifier's choose: guards against rounding
        return cum

    def decide(self, state: str, features: Features, n: int) -> IntArray:
        """Next-state indices of ``n`` rows in ``state`` under the rule: shape (n,)."""
        if self.rule is None:
            raise DefinitionError(f"script of {self.name!r} has a mix, not a rule")
        try:
            decision = self.rule(state, features)
        except KeyError as e:
            raise DefinitionError(
                f"script of {self.name!r} reads feature {e.args[0]!r}, which the draft does not "
                f"select (selected: {', '.join(str(f) for f in self.draft.features) or 'none'})"
            ) from None
        index = self._index
        try:
            cases = decision.cases
            last = cases[-1][0] if cases else None
            if isinstance(last, np.ndarray) and last.shape == (n,):
                # The last case and the default in one call (no np.full first).
                chosen = np.where(last, index[cases[-1][1]], index[decision.default])
                cases = cases[:-1]
            else:
                chosen = np.full(n, index[decision.default], dtype=np.intp)
            for cond, to in reversed(cases):  # earlier cases win
                chosen = np.where(cond, index[to], chosen)
        except KeyError as e:
            raise DefinitionError(
                f"script of {self.name!r} chose unknown state {e.args[0]!r}"
            ) from None
        return chosen

    def proba(self, state: str, features: Features, n: int) -> FloatArray:
        """Next-state probabilities of ``n`` rows in ``state``: shape (n, number of states)."""
        out = np.zeros((n, len(self.draft.states)))
        if self.mix is not None:
            for name, p in self.mix.items():
                out[:, self._index[name]] = p
            return out
        out[np.arange(n), self.decide(state, features, n)] = 1.0
        return out

    def choose(self, state: str, values: Mapping[str, float], rng: np.random.Generator) -> str:
        """The state the demonstrator picks now for one trainee (``values``: feature values)."""
        row = {k: np.array([v]) for k, v in values.items()}
        p = self.proba(state, row, 1)[0]
        pick = int(np.argmax(p)) if self.mix is None else int(rng.choice(len(p), p=p))
        return self.draft.state_names[pick]


class HandCoded:
    """The transition function of one state, written by hand as a :class:`Script` rule.

    A :class:`~hitab.runtime.program.Policy`, not a classifier: it never learns from examples
    and is never saved in a document (a rule is code); the runtimes only ask it to choose.

    Args:
        script: the script whose rule decides.
        state: the state whose transitions this is.
        columns: the names of the feature columns it is given, in order (the draft's features,
            as reference text).
    """

    def __init__(self, script: Script, state: str, columns: Sequence[str]) -> None:
        self.script = script
        self.state = state
        self.columns = tuple(columns)

    @property
    def ignores_u(self) -> bool:
        """A rule is deterministic; a mix draws with ``u``."""
        return self.script.mix is None

    def choose(self, X: FloatArray, u: FloatArray) -> IntArray:
        """The rule's decision per row; for a mix, the first state whose cumulative probability
        exceeds ``u`` (as a learned classifier draws from its class probabilities).

        Raises:
            HitabError: ``X`` or ``u`` has the wrong shape.
        """
        script = self.script
        X = np.asarray(X, dtype=np.float64)
        u = np.asarray(u, dtype=np.float64)
        n = X.shape[0]
        if X.ndim != 2 or X.shape[1] != len(self.columns):
            raise HitabError(f"X must have shape (n, {len(self.columns)}), got {X.shape}")
        if u.shape != (n,):
            raise HitabError(f"u must have shape ({n},), got {u.shape}")
        if script.mix is None:
            XT = X.T  # column views; cheaper than iterating X.T
            return script.decide(self.state, {c: XT[j] for j, c in enumerate(self.columns)}, n)
        return np.searchsorted(script.cumulative, u, side="right").astype(np.intp)

    def render(self, class_names: Sequence[str] | None = None) -> str:
        """One line saying what decides (a rule is code: there are no rules to print)."""
        return f"hand-coded rule of {self.script.name} in {self.state}"

    def __repr__(self) -> str:
        return f"HandCoded({self.script.name!r}, state={self.state!r})"


def install_hand_coded(runtimes: Iterable[Runtime], scripts: Iterable[Script]) -> int:
    """Replace the transitions of every node running a scripted automaton by its script's rule.

    Every non-flag state of such a node gets a :class:`HandCoded` classifier; the node's own
    automaton must have the script draft's states and features. Both runtimes read a node's
    classifiers at every step, so this takes effect at the next step.

    Args:
        runtimes: the runtimes (e.g. every level of a hierarchy).
        scripts: the scripts, matched to automata by name.

    Returns:
        the number of nodes changed.

    Raises:
        DefinitionError: a node's automaton differs from its script's draft.
    """
    by_name = {s.name: s for s in scripts}
    changed = 0
    for rt in runtimes:
        for node in rt.program.nodes:
            script = by_name.get(node.automaton.name)
            if script is None:
                continue
            a = node.automaton
            if a.states != script.draft.states or a.features != script.draft.features:
                raise DefinitionError(
                    f"automaton {a.name!r} runs states {list(a.state_names)} with features "
                    f"{[str(f) for f in a.features]}, expected its script's "
                    f"{list(script.draft.state_names)} with "
                    f"{[str(f) for f in script.draft.features]}"
                )
            columns = [str(f) for f in a.features]
            shared = None
            if script.stateless or script.mix is not None:
                shared = HandCoded(script, "start", columns)
            node.classifiers = tuple(
                None
                if s.kind is StateKind.FLAG
                else shared
                if shared is not None
                else HandCoded(script, s.name, columns)
                for s in a.states
            )
            changed += 1
            rt.program.changed()
    return changed

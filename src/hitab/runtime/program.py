"""Compiling an automaton into a flat program of nodes, grounded and learned.

Because recursion is forbidden, the instances an agent can ever have form a finite tree: the root
automaton, and one *node* per automaton state of every node, down to the leaves. Compiling grounds
every parameter binding (``Goto(X)`` inside ``Patrol(home)`` becomes ``Goto(home)``), fits each
automaton's classifiers once, and numbers the nodes in pre-order so the vectorised runtime can keep
one row of state per node and per agent.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from hitab.errors import DefinitionError, FeatureValueError
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import Automaton, Catalog, StateKind, builtin_flag
from hitab.model.behaviors import BasicBehavior
from hitab.model.features import FeatureKind, FeatureSpec, FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import World

KIND_CODES = {k: i for i, k in enumerate(StateKind)}
"""Integer code of each state kind, for array lookups."""
_FLAG_CODE = KIND_CODES[StateKind.FLAG]
_TOROIDAL = FeatureKind.TOROIDAL
_SPECIAL_CODES = [
    KIND_CODES[k] for k in (StateKind.FLAG, StateKind.INCREMENT_COUNTER, StateKind.RESET_COUNTER)
]


class Policy(Protocol):
    """What the runtimes need of a state's transition function: a choice per row.

    Learned classifiers (:class:`hitab.learn.TransitionClassifier`) and hand-coded rules
    (:class:`hitab.runtime.policies.HandCoded`) both are policies; nothing else about them is
    used while running.
    """

    @property
    def ignores_u(self) -> bool:
        """Whether :meth:`choose` is a function of ``X`` alone (the runtime may then skip a node
        whose agents, states and features did not change)."""
        ...

    def choose(self, X: FloatArray, u: FloatArray) -> IntArray:
        """The next state of each row, array of shape (n,).

        Args:
            X: array of shape (n, n_features), the state's feature rows.
            u: array of shape (n,), uniforms in [0, 1): the source of every random choice, so
                that a row decided alone or in a batch gets the same answer.
        """
        ...


@dataclass(frozen=True)
class GroundFeature:
    """A feature column of one node with every parameter bound to a target.

    Exactly one of ``spec`` (a world feature) and ``builtin`` (``"flag"``, ``"counter"`` or
    ``"child-counter"``) is set; ``flag`` names the child flag a flag column reads.
    """

    text: str
    spec: FeatureSpec | None = None
    args: tuple[str, ...] = ()
    builtin: str | None = None
    flag: str | None = None

    @property
    def key(self) -> tuple[str, tuple[str, ...]]:
        """What identifies the grounded feature's values: its name and bound targets."""
        return (self.spec.name if self.spec is not None else self.text, self.args)

    def evaluate(self, world: World, idx: IntArray) -> FloatArray:
        """Evaluate a world feature for agents ``idx``; shape (len(idx),)."""
        if self.spec is None:
            raise DefinitionError(f"{self.text!r} is built in; the runtime computes it")
        spec = self.spec
        out = np.asarray(spec.fn(world, idx, self.args), dtype=np.float64)
        if out.shape != (len(idx),):
            raise DefinitionError(
                f"feature {self.text!r} returned shape {out.shape}, expected ({len(idx)},)"
            )
        # Only toroidal values change (normalise leaves the others as they are): skip the call.
        return spec.domain.normalise(out) if spec.domain.kind is _TOROIDAL else out

    def check(self, values: FloatArray, node: Node, agents: IntArray, states: IntArray) -> None:
        """Refuse values outside the feature's domain, as learning does (design section 5).

        Args:
            values: array of shape (n,), the feature's values for ``agents``.
            node: the node whose states read them.
            agents: array of shape (n,), the agents.
            states: array of shape (n,), each agent's current state in ``node``.

        Raises:
            FeatureValueError: a value is NaN or infinite, a boolean other than 0 or 1, or a
                category that is not an index of its values; the first such row is named.
        """
        if self.spec is None:
            return  # built-in columns are counts and flags: valid by construction
        ok = self.spec.domain.contains(values)
        if np.count_nonzero(ok) < ok.size:  # cheaper than ok.all()
            raise self.error(node, int(agents[i := int(np.argmin(ok))]), int(states[i]), values[i])

    def error(self, node: Node, agent: int, state: int, value: float) -> FeatureValueError:
        """The error for ``value`` read by ``agent`` in state index ``state`` of ``node``."""
        spec = self.spec
        if spec is None:
            raise DefinitionError(f"{self.text!r} is built in; its values are always valid")
        d = spec.domain
        if d.kind is FeatureKind.BOOLEAN:
            expected = "0 or 1"
        elif d.kind is FeatureKind.CATEGORICAL:
            expected = f"a category index in [0, {d.n_values})"
        else:  # continuous and toroidal values need only be finite (angles are wrapped)
            expected = "a finite number"
        a = node.automaton
        return FeatureValueError(
            self.text, a.name, a.states[state].name, agent, float(value), expected
        )


@dataclass(frozen=True)
class Leaf:
    """A basic behavior at one place in the tree, with grounded arguments."""

    behavior: BasicBehavior
    args: tuple[str, ...]
    node: int
    state: int


@dataclass
class Node:
    """One automaton instance slot in the compiled tree."""

    index: int
    automaton: Automaton
    depth: int
    parent: int
    parent_state: int
    bindings: Mapping[str, str]
    kinds: IntArray
    start: int
    classifiers: tuple[Policy | None, ...]
    features: list[GroundFeature]
    flags: tuple[str, ...]
    children: dict[int, int] = field(default_factory=dict)
    leaves: dict[int, int] = field(default_factory=dict)
    _memo_of: object = field(default=None, init=False, repr=False, compare=False)
    _memo: tuple[bool, bool, Policy | None] = field(
        default=(False, False, None), init=False, repr=False, compare=False
    )

    def _summary(self) -> tuple[bool, bool, Policy | None]:
        """(has_classifiers, deterministic, shared_classifier), for the current classifiers.

        Remembered for the current :attr:`classifiers` tuple: training and hand-coding replace
        the whole tuple (its items cannot be assigned), which makes this recompute.
        """
        if self._memo_of is not self.classifiers:
            cs = self.classifiers
            held = [c for c, k in zip(cs, self.kinds, strict=True) if k != _FLAG_CODE]
            first = held[0] if held else None
            shared = first if first is not None and all(c is first for c in held) else None
            self._memo = (
                any(c is not None for c in cs),
                all(c is None or c.ignores_u for c in cs),
                shared,
            )
            self._memo_of = cs
        return self._memo

    @property
    def has_classifiers(self) -> bool:
        """Whether any state has a classifier (otherwise the node never changes by itself)."""
        return self._summary()[0]

    @property
    def deterministic(self) -> bool:
        """Whether every classifier's choice depends on the features alone (``ignores_u``)."""
        return self._summary()[1]

    @property
    def shared_classifier(self) -> Policy | None:
        """The one classifier of every state an agent can be in (all but flag states), if any.

        An agent never stays in a flag state, so such a node decides all its agents with one
        call, whatever their states (e.g. a stateless hand-coded rule, or a mix).
        """
        return self._summary()[2]

    @cached_property
    def leaf_of(self) -> IntArray:
        """Leaf id of each state, -1 for states that run no basic behavior."""
        out = np.full(len(self.kinds), -1, dtype=np.intp)
        for s, lid in self.leaves.items():
            out[s] = lid
        return out

    @cached_property
    def has_special(self) -> bool:
        """Whether the automaton has flag or counter states (states never change in place)."""
        return bool(self.is_special.any())

    @cached_property
    def is_special(self) -> NDArray[np.bool_]:
        """Per state: whether it is a flag or counter state."""
        return np.isin(self.kinds, _SPECIAL_CODES)


def ground(ref: Ref, bindings: Mapping[str, str]) -> tuple[str, ...]:
    """Replace parameter names in ``ref.args`` by the targets they are bound to."""
    return tuple(bindings.get(a, a) for a in ref.args)


class Program:
    """A compiled automaton: nodes in pre-order, leaves, and the maximum depth.

    Args:
        root: the automaton to run, or a reference such as ``Ref("patrol", ("home",))`` to a
            library automaton with its parameters bound to targets.
        catalog: the world vocabulary and library that resolve every name.
    """

    def __init__(self, root: Automaton | Ref | str, catalog: Catalog) -> None:
        self.catalog = catalog
        args: tuple[str, ...] = ()
        if isinstance(root, Automaton):
            catalog.check(root)
            automaton = root
        else:
            ref = Ref.parse(root)
            automaton, args = catalog[ref.name], ref.args
        if len(args) != len(automaton.params):
            raise DefinitionError(
                f"automaton {automaton.name!r} takes {len(automaton.params)} parameter(s) "
                f"{list(automaton.params)}, got {len(args)}"
            )
        for a in args:
            if a not in catalog.vocabulary.targets:
                raise DefinitionError(f"cannot bind {automaton.name!r} to unknown target {a!r}")
        self.root = automaton
        self.nodes: list[Node] = []
        self.leaves: list[Leaf] = []
        self._learned: dict[int, dict[str, Policy]] = {}
        self._add(automaton, dict(zip(automaton.params, args, strict=True)), 0, -1, -1)
        self.depth = 1 + max(n.depth for n in self.nodes)
        self.max_flags = max((len(n.flags) for n in self.nodes), default=0)
        self.version = 0
        """Raised by :meth:`changed`: the compiled backend lays the program out again."""

    def changed(self) -> None:
        """Say that nodes' classifiers or features were replaced (training, hand-coding)."""
        self.version += 1

    def _classifiers(self, a: Automaton) -> dict[str, Policy]:
        key = id(a)
        if key not in self._learned:
            self._learned[key] = dict(fit_transitions(self.catalog, a))
        return self._learned[key]

    def _add(
        self, a: Automaton, bindings: dict[str, str], depth: int, parent: int, parent_state: int
    ) -> int:
        learned = self._classifiers(a)
        vocab = self.catalog.vocabulary
        feats: list[GroundFeature] = []
        for f in a.features:
            flag = builtin_flag(f)
            text = str(f)
            if flag is not None:
                feats.append(GroundFeature(text, builtin="flag", flag=flag))
            elif f.name in ("counter", "child-counter"):
                feats.append(GroundFeature(text, builtin=f.name))
            else:
                feats.append(GroundFeature(text, vocab.features[f.name], ground(f, bindings)))
        node = Node(
            index=len(self.nodes),
            automaton=a,
            depth=depth,
            parent=parent,
            parent_state=parent_state,
            bindings=bindings,
            kinds=np.array([KIND_CODES[s.kind] for s in a.states], dtype=np.intp),
            start=a.index("start"),
            classifiers=tuple(learned.get(s.name) for s in a.states),
            features=feats,
            flags=a.flags,
        )
        self.nodes.append(node)
        for si, s in enumerate(a.states):
            if s.run is None:
                continue
            args = ground(s.run, bindings)
            if s.kind is StateKind.AUTOMATON:
                child = self.catalog[s.run.name]
                node.children[si] = self._add(
                    child, dict(zip(child.params, args, strict=True)), depth + 1, node.index, si
                )
            else:
                node.leaves[si] = len(self.leaves)
                self.leaves.append(Leaf(vocab.behaviors[s.run.name], args, node.index, si))
        return node.index

    def describe(self, stack: Sequence[int]) -> list[str]:
        """State names of one agent's stack (state indices per depth, -1 padded)."""
        names: list[str] = []
        node = self.nodes[0]
        for s in stack:
            if s < 0:
                break
            names.append(node.automaton.states[s].name)
            if s in node.children:
                node = self.nodes[node.children[s]]
        return names

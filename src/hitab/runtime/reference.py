"""The reference interpreter: one agent at a time, one automaton instance object per level.

It follows design section 3 literally and shares nothing with the vectorised runtime but the
compiled program's grounding and classifiers: each agent owns a chain of :class:`Instance`
objects; on a transition the old state's behavior is stopped (a child instance is discarded and its
running behavior stopped), the new state's behavior is started (a child automaton gets a fresh
instance), and the hooks are queued to run after every agent has decided. It is the correctness
oracle of the vectorised runtime (same seed, same trajectory) and the baseline of its speed ratio.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog, StateKind
from hitab.model.features import FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime.base import Runtime
from hitab.runtime.program import Leaf, Node


@dataclass
class Instance:
    """One running automaton of one agent."""

    node: Node
    state: int
    counter: int = 0
    flags: set[str] = field(default_factory=set)
    child: Instance | None = None

    def leaf(self, program_leaves: list[Leaf]) -> Leaf | None:
        """The basic behavior this instance (or its active descendant) is performing."""
        if self.child is not None:
            return self.child.leaf(program_leaves)
        lid = self.node.leaves.get(self.state)
        return None if lid is None else program_leaves[lid]


class ReferenceInterpreter(Runtime):
    """Steps agents one by one (see the module docstring)."""

    def __init__(
        self, world: World, root: Automaton | Ref | str, catalog: Catalog | None = None
    ) -> None:
        super().__init__(world, root, catalog)
        root_node = self.program.nodes[0]
        self.roots = [Instance(root_node, root_node.start) for _ in range(self.n_agents)]
        # Per agent: (hook, leaf) pairs queued during decide, and whether the leaf was entered.
        self._queue: list[list[tuple[str, Leaf]]] = [[] for _ in range(self.n_agents)]

    def _fresh(self, node: Node) -> Instance:
        return Instance(node, node.start)

    def _feature_row(self, inst: Instance, agent: int) -> FloatArray:
        idx = np.array([agent])
        row = np.empty((1, len(inst.node.features)))
        for j, f in enumerate(inst.node.features):
            if f.spec is not None:
                values = f.evaluate(self.world, idx)
                f.check(values, inst.node, idx, np.array([inst.state]))
                row[0, j] = values[0]
            elif f.builtin == "counter":
                row[0, j] = inst.counter
            elif f.builtin == "child-counter":
                row[0, j] = inst.child.counter if inst.child is not None else 0.0
            else:
                row[0, j] = float(inst.child is not None and f.flag in inst.child.flags)
        return row

    def _decide_one(
        self,
        agent: int,
        inst: Instance,
        u: FloatArray,
        out: list[tuple[int, int, int, int]],
        forced: int = -1,
    ) -> None:
        node = inst.node
        a = node.automaton
        queue = self._queue[agent]
        clf = node.classifiers[inst.state]
        new = inst.state
        if clf is not None:
            X = self._feature_row(inst, agent)
            new = int(clf.choose(X, u[agent, node.depth : node.depth + 1])[0])
        if forced >= 0:
            new = forced
        if new != inst.state:
            out.append((agent, node.depth, inst.state, new))
            old_leaf = inst.leaf(self.program.leaves)
            if old_leaf is not None:
                queue.append(("stop", old_leaf))
            inst.child = None
            kind = a.states[new].kind
            if kind is StateKind.FLAG:
                inst.flags.add(a.states[new].name)
                new = node.start
            elif kind is StateKind.INCREMENT_COUNTER:
                inst.counter += 1
            elif kind is StateKind.RESET_COUNTER:
                inst.counter = 0
            inst.state = new
            if new in node.children:
                inst.child = self._fresh(self.program.nodes[node.children[new]])
            elif new in node.leaves:
                queue.append(("start", self.program.leaves[node.leaves[new]]))
        if inst.child is not None:
            self._decide_one(agent, inst.child, u, out)

    def _decide(self, u: FloatArray, forced: IntArray | None) -> IntArray:
        out: list[tuple[int, int, int, int]] = []
        for agent in range(self.n_agents):
            self._queue[agent] = []
            f = -1 if forced is None else int(forced[agent])
            self._decide_one(agent, self.roots[agent], u, out, f)
        return np.array(out, dtype=np.intp).reshape(-1, 4)

    def _act(self) -> None:
        world = self.world
        for agent in range(self.n_agents):
            idx = np.array([agent])
            entered = False
            for hook, lf in self._queue[agent]:
                if hook == "stop":
                    lf.behavior.stop(world, idx, lf.args)
                else:
                    lf.behavior.start(world, idx, lf.args)
                    entered = True
            leaf = self.roots[agent].leaf(self.program.leaves)
            if leaf is not None and (entered or not leaf.behavior.one_shot):
                leaf.behavior.step(world, idx, leaf.args)

    def child_flag(self, flag: str) -> NDArray[np.bool_]:
        return np.array(
            [r.child is not None and flag in r.child.flags for r in self.roots], dtype=bool
        )

    def root_counters(self) -> IntArray:
        return np.array([r.counter for r in self.roots], dtype=np.int64)

    def child_counters(self) -> IntArray:
        return np.array(
            [r.child.counter if r.child is not None else 0 for r in self.roots], dtype=np.int64
        )

    def restart_agents(self, agents: IntArray) -> None:
        root = self.program.nodes[0]
        for agent in sorted({int(a) for a in np.asarray(agents).ravel()}):
            if not 0 <= agent < self.n_agents:
                raise HitabError(f"agents must be in [0, {self.n_agents}), got {agent}")
            leaf = self.roots[agent].leaf(self.program.leaves)
            if leaf is not None:
                leaf.behavior.stop(self.world, np.array([agent]), leaf.args)
            self.roots[agent] = Instance(root, root.start)
            self._queue[agent] = []

    def stacks(self) -> IntArray:
        out = np.full((self.n_agents, self.program.depth), -1, dtype=np.intp)
        for agent, inst in enumerate(self.roots):
            d: Instance | None = inst
            while d is not None:
                out[agent, d.node.depth] = d.state
                d = d.child
        return out

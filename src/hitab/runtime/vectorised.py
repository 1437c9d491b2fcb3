"""The vectorised runtime: every agent stepped together, one classifier call per group.

State is kept as arrays with one row per compiled node and one column per agent: the current
state index, the counter and the raised flags. A step walks the nodes in pre-order (parents before
children); at each node it takes the agents for which the node is active, evaluates the node's
features for them in one call per feature, and, for each state that has a classifier, classifies
the agents in that state in one batch. Behaviors are then applied to the index set of each leaf.
The only Python loops are over nodes, states and leaves, never over agents.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog, StateKind
from hitab.model.features import FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime.backend import resolve_backend
from hitab.runtime.base import Runtime
from hitab.runtime.program import KIND_CODES, Node, Policy

if TYPE_CHECKING:
    from hitab.runtime.compiled import CompiledEngine

_FLAG = KIND_CODES[StateKind.FLAG]
_INC = KIND_CODES[StateKind.INCREMENT_COUNTER]
_RESET = KIND_CODES[StateKind.RESET_COUNTER]
_EMPTY = np.zeros(0, dtype=np.intp)
_NEVER = np.zeros(0, dtype=np.intp)  # "no index array yet": never a node's (empty ones skip)


def _groups(values: IntArray, n: int) -> list[tuple[int, IntArray]]:
    """Positions of each value present in ``values`` (ints in ``[0, n)``), ascending.

    A mask per value present when there are a few of them, else one stable argsort: the
    groups come out in value order, each listing its positions in increasing order.
    """
    if values.size == 0:
        return []
    counts = np.bincount(values, minlength=n)
    present = counts.nonzero()[0]
    if present.size == 1:
        return [(int(present[0]), np.arange(values.size))]
    if present.size <= 4:  # a mask per value: cheaper than a sort for a few values
        return [(v, (values == v).nonzero()[0]) for v in present.tolist()]
    order = values.argsort(kind="stable")
    ends = counts.cumsum().tolist()  # Python ints: cheaper to slice with than numpy scalars
    sizes = counts.tolist()
    return [(v, order[ends[v] - sizes[v] : ends[v]]) for v in present.tolist()]


def _classify(
    todo: list[tuple[IntArray, Policy]], X: FloatArray, u: FloatArray, new: IntArray
) -> IntArray:
    """Next states of a node's agents: ``todo`` pairs each state's rows with its classifier.

    ``X`` and ``u`` are the node's feature rows and uniforms; ``new`` (current states, a copy)
    is updated for the rows in ``todo`` or replaced when one call decides every row.
    """
    first = todo[0][1]
    if (
        len(todo) > 1
        and all(c is first for _, c in todo)
        and sum(g.size for g, _ in todo) == len(new)
    ):
        # The states the agents are in share one classifier (nodes where every state does
        # never get here: Node.shared_classifier): one call; rows are decided independently.
        return np.array(first.choose(X, u), dtype=np.intp)
    for g, clf in todo:
        if g.size == len(new):  # the node's agents are all in this state
            return np.array(clf.choose(X, u), dtype=np.intp)
        new[g] = clf.choose(X.take(g, axis=0), u[g])  # take: cheaper than X[g]
    return new


class VectorisedRuntime(Runtime):
    """Steps all agents of a world at once (see the module docstring).

    Args:
        world: the world; its agents all run the automaton.
        root: the automaton, or a reference to a library automaton with bound parameters.
        catalog: resolves names; defaults to the world's vocabulary with an empty library.
        backend: ``"numba"`` (compiled: :mod:`hitab.runtime.compiled`, with numpy for the
            parts that have no compiled form), ``"numpy"`` (this module's loop alone), or
            None for the default (:func:`hitab.runtime.backend.resolve_backend`). Both give
            the same trajectories.
    """

    def __init__(
        self,
        world: World,
        root: Automaton | Ref | str,
        catalog: Catalog | None = None,
        *,
        backend: str | None = None,
    ) -> None:
        super().__init__(world, root, catalog)
        self.backend = resolve_backend(backend)
        """The backend asked for: ``"numba"`` or ``"numpy"``."""
        p = self.program
        n_nodes, n = len(p.nodes), self.n_agents
        self.state = np.zeros((n_nodes, n), dtype=np.intp)
        for node in p.nodes:
            self.state[node.index] = node.start
        self.counter = np.zeros((n_nodes, n), dtype=np.int64)
        self.flags = np.zeros((n_nodes, n, max(p.max_flags, 1)), dtype=bool)
        self.leaf = np.full(n, -1, dtype=np.intp)
        self.prev_leaf = np.full(n, -1, dtype=np.intp)
        self._active: list[IntArray] = [_EMPTY] * n_nodes
        self._all = np.arange(n)
        self._active[0] = self._all
        self._feature_cache: dict[
            tuple[str, tuple[str, ...]], tuple[FloatArray, NDArray[np.bool_]]
        ] = {}
        self._child_flags: dict[str, NDArray[np.bool_]] = {}
        # Per node: the index array it ran on last step and the groups of its agents' states
        # after that step (None: not computed); leaf groups reused while no leaf changes. The
        # arrays above are written only by this class.
        self._seen_idx: list[IntArray] = [_NEVER] * n_nodes
        self._seen_groups: list[list[tuple[int, IntArray]] | None] = [None] * n_nodes
        # Per node: (classifiers, features) of the last step if its classifiers are all
        # deterministic and none of its agents changed state then; else None.
        self._settled: list[tuple[object, FloatArray] | None] = [None] * n_nodes
        self._leaf_groups: list[tuple[int, IntArray]] | None = None
        # Entries and exits are grouped only if some behavior has a start or stop hook.
        self._hooks_used = any(lf.behavior.has_hooks for lf in p.leaves)
        # World features read by one node only are evaluated straight into its matrix: a node
        # runs at most once a step, so caching them would only cost. (After replace_root
        # changes the root's features this may be out of date: values are right either way.)
        readers: dict[tuple[str, tuple[str, ...]], int] = {}
        for node in p.nodes:
            for key in {f.key for f in node.features if f.spec is not None}:
                readers[key] = readers.get(key, 0) + 1
        self._shared = {key for key, n in readers.items() if n > 1}
        self._child_luts: dict[tuple[int, str | None], IntArray] = {}
        self._flag_slot = [{f: i for i, f in enumerate(node.flags)} for node in p.nodes]
        self._flag_index = [
            np.cumsum(node.kinds == _FLAG) - 1 for node in p.nodes
        ]  # state index -> flag slot
        self._engine: CompiledEngine | None = None
        if self.backend == "numba":
            from hitab.runtime.compiled import CompiledEngine  # imports Numba: only if used

            self._engine = CompiledEngine(self)

    @property
    def compiled(self) -> bool:
        """Whether the compiled step runs (the numba backend, with some compiled part, once its
        kernels are ready: see :func:`hitab.runtime.backend.compile_mode`)."""
        return self._engine is not None and self._engine.active

    def wait_compiled(self) -> bool:
        """Wait until the compiled step's kernels are ready; whether it runs compiled then."""
        if self._engine is not None:
            self._engine.wait()
        return self.compiled

    def _features(self, node: Node, idx: IntArray, cur: IntArray) -> FloatArray:
        X = np.empty((len(idx), len(node.features)))
        cache = self._feature_cache
        for j, f in enumerate(node.features):
            if f.spec is not None and f.key not in self._shared:
                X[:, j] = values = f.evaluate(self.world, idx)
                f.check(values, node, idx, cur)
            elif f.spec is not None:
                # A world feature is evaluated at most once per step and agent, for the agents
                # that need it: decisions do not change the world, and features are elementwise
                # (check_world verifies that a row alone equals the row in a batch), so every
                # node reads the same values, and rows nobody needs are never computed (which
                # measured faster than evaluating all agents at the first read).
                entry = cache.get(f.key)
                if entry is None:
                    values = np.empty(self.n_agents)
                    values[idx] = fresh = f.evaluate(self.world, idx)
                    f.check(fresh, node, idx, cur)
                    have = np.zeros(self.n_agents, dtype=bool)
                    have[idx] = True
                    cache[f.key] = (values, have)
                else:
                    values, have = entry
                    present = have.take(idx)
                    if np.count_nonzero(present) < present.size:  # cheaper than .all()
                        missing = idx[~present]
                        values[missing] = fresh = f.evaluate(self.world, missing)
                        f.check(fresh, node, missing, cur[~present])
                        have[missing] = True
                X[:, j] = values.take(idx)
            elif f.builtin == "counter":
                X[:, j] = self.counter[node.index].take(idx)
            else:
                flag = None if f.builtin == "child-counter" else f.flag or ""
                got, at = self._child_values(node, flag, cur, idx)
                X[:, j] = np.where(at >= 0, got, 0)
        return X

    def _child_values(
        self, node: Node, flag: str | None, cur: IntArray, idx: IntArray
    ) -> tuple[NDArray[np.generic], IntArray]:
        """Agents ``idx``'s child counter (``flag`` None) or child flag under ``node``, in one
        gather, and where they come from (-1: the agent's state ``cur`` runs no child, or a
        child without that flag; its value is then meaningless and reads as 0 or False).

        A table per node and column holds, per state, the flat offset of the child's value for
        agent 0; agent i's value sits i counters or i flag rows further on.
        """
        at = self._child_lut(node, flag).take(cur)
        if flag is None:
            return self.counter.reshape(-1).take(np.maximum(at, 0) + idx), at
        width = self.flags.shape[2]
        return self.flags.reshape(-1).take(np.maximum(at, 0) + idx * width), at

    def _child_lut(self, node: Node, flag: str | None) -> IntArray:
        """The table of :meth:`_child_values`: per state of ``node``, the flat offset of the
        child's counter (``flag`` None) or flag for agent 0, -1 where there is none."""
        key = (node.index, flag)
        lut = self._child_luts.get(key)
        n, width = self.flags.shape[1], self.flags.shape[2]
        if lut is None:
            lut = np.full(len(node.kinds), -1, dtype=np.intp)
            for s, k in node.children.items():
                if flag is None:
                    lut[s] = k * n
                elif (slot := self._flag_slot[k].get(flag)) is not None:
                    lut[s] = k * n * width + slot
            self._child_luts[key] = lut
        return lut

    def child_flag_table(self, flag: str) -> IntArray:
        """Where :meth:`child_flag` reads ``flag``, for compiled statistics: per root state,
        the offset of the flag of agent 0 in ``flags.ravel()`` (agent ``i``'s is ``i *
        flags.shape[2]`` further on), -1 where the root's state has no such flag."""
        return self._child_lut(self.program.nodes[0], flag)

    def _decide(self, u: FloatArray, forced: IntArray | None) -> IntArray:
        if self._engine is not None:
            done = self._engine.decide(u, forced)
            if done is not None:
                return done
        p = self.program
        self.leaf[:] = -1
        self._feature_cache = {}
        self._child_flags.clear()
        out: list[IntArray] = []
        keep = self.keep_transitions
        active = self._active
        for i in range(1, len(p.nodes)):
            active[i] = _EMPTY
        seen_idx, seen_groups = self._seen_idx, self._seen_groups
        settled = self._settled
        memo_x: FloatArray | None = None
        for node in p.nodes:
            idx = active[node.index]
            if idx.size == 0:
                continue
            ni = node.index
            n_states = len(node.kinds)
            cur = self.state[ni][idx]  # row view, then a 1-d take: cheaper
            new = cur.copy()
            # The same index array as last step means the same agents, whose states nobody has
            # touched since (only this node writes them, and resets come with a new array):
            # last step's groups of states still hold.
            reused = idx is seen_idx[ni]
            groups = seen_groups[ni] if reused else None
            if node.has_classifiers:
                # One classifier for every state: one call, and no need to group the states.
                shared = node.shared_classifier
                todo = None
                if shared is None:
                    if groups is None:
                        groups = _groups(cur, n_states)
                    todo = [(g, c) for s, g in groups if (c := node.classifiers[s]) is not None]
                if shared is not None or todo:
                    X = self._features(node, idx, cur)
                    memo = settled[ni]
                    # Last step these agents were in these states, saw these features and
                    # stayed: deterministic classifiers keep them there again.
                    unchanged = (
                        reused
                        and memo is not None
                        and memo[0] is node.classifiers
                        and memo[1].shape == X.shape
                        and np.count_nonzero(memo[1] != X) == 0
                    )
                    if not unchanged:
                        ui = u[:, node.depth][idx]
                        if shared is not None:
                            new = np.array(shared.choose(X, ui), dtype=np.intp)
                        elif todo:
                            new = _classify(todo, X, ui, new)
                    if node.deterministic and not (forced is not None and ni == 0):
                        memo_x = X
            if forced is not None and ni == 0:
                new = np.where(forced >= 0, forced, new)
            changed = new != cur
            ch = changed.nonzero()[0]
            settled[ni] = (node.classifiers, memo_x) if memo_x is not None and not ch.size else None
            memo_x = None
            if ch.size:
                agents, to = idx[ch], new[ch]
                if keep:
                    rows = np.empty((ch.size, 4), dtype=np.intp)
                    rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3] = agents, node.depth, cur[ch], to
                    out.append(rows)
                if node.has_special and np.count_nonzero(node.is_special[to]):
                    kinds = node.kinds[to]
                    fl = kinds == _FLAG
                    if np.count_nonzero(fl):
                        self.flags[ni][agents[fl], self._flag_index[ni][to[fl]]] = True
                        new[ch[fl]] = node.start
                    inc = kinds == _INC
                    if np.count_nonzero(inc):
                        self.counter[ni][agents[inc]] += 1
                    rst = kinds == _RESET
                    if np.count_nonzero(rst):
                        self.counter[ni][agents[rst]] = 0
                self.state[ni][idx] = new
                groups = None  # states moved
            if node.leaves:
                # Agents in a child's state get -1 here and their leaf when the child runs.
                self.leaf[idx] = node.leaf_of[new]
            if node.children:
                if groups is None:
                    groups = _groups(new, n_states)
                same = reused and not ch.size  # every child keeps last step's agents
                for s, g in groups:
                    k = node.children.get(s)
                    if k is None:
                        continue
                    if same:
                        active[k] = seen_idx[k]
                        continue
                    sub = idx[g]
                    fresh = sub[changed[g]] if ch.size else _EMPTY
                    if fresh.size:
                        self.state[k][fresh] = p.nodes[k].start
                        self.counter[k][fresh] = 0
                        self.flags[k][fresh] = False
                    active[k] = sub
            seen_idx[ni], seen_groups[ni] = idx, groups
        if not out:
            return np.zeros((0, 4), dtype=np.intp)
        return np.concatenate(out)

    def _act(self) -> None:
        if self._engine is not None and self._engine.active:
            self._engine.act()
            return
        leaves = self.program.leaves
        world = self.world
        leaf, prev = self.leaf, self.prev_leaf
        n_leaves = len(leaves)
        changed = leaf != prev
        any_changed = bool(np.count_nonzero(changed))
        # Leaf ids shifted by one so that "no leaf" (-1) is group 0 and can be skipped.
        if any_changed and self._hooks_used:
            ch = changed.nonzero()[0]
            for lid, g in _groups(prev[ch] + 1, n_leaves + 1):
                if lid:
                    lf = leaves[lid - 1]
                    lf.behavior.stop(world, ch[g], lf.args)
            for lid, g in _groups(leaf[ch] + 1, n_leaves + 1):
                if lid:
                    lf = leaves[lid - 1]
                    lf.behavior.start(world, ch[g], lf.args)
        if any_changed or self._leaf_groups is None:
            self._leaf_groups = _groups(leaf + 1, n_leaves + 1)
        for lid, idx in self._leaf_groups:
            if not lid:
                continue
            lf = leaves[lid - 1]
            if lf.behavior.one_shot:
                idx = idx[changed[idx]]
                if not idx.size:
                    continue
            lf.behavior.step(world, idx, lf.args)
        self.prev_leaf[:] = leaf  # in place: the compiled backend shares the array

    def child_flag(self, flag: str) -> NDArray[np.bool_]:
        # Controllers read the same flags many times between two decisions of this runtime;
        # the values only change in _decide, which empties the cache. Read-only copies.
        cached = self._child_flags.get(flag)
        if cached is not None:
            return cached
        # One gather over the root's states (which never change, replace_root included).
        got, at = self._child_values(self.program.nodes[0], flag, self.state[0], self._all)
        out: NDArray[np.bool_] = np.logical_and(got, at >= 0)
        out.flags.writeable = False
        self._child_flags[flag] = out
        return out

    def root_counters(self) -> IntArray:
        out: IntArray = self.counter[0].copy()
        return out

    def child_counters(self) -> IntArray:
        got, at = self._child_values(self.program.nodes[0], None, self.state[0], self._all)
        return np.asarray(np.where(at >= 0, got, 0), dtype=np.int64)

    def restart_agents(self, agents: IntArray) -> None:
        idx = np.unique(np.asarray(agents, dtype=np.intp))
        if idx.size == 0:
            return
        if idx[0] < 0 or idx[-1] >= self.n_agents:
            raise HitabError(f"agents must be in [0, {self.n_agents}), got {idx.tolist()[:5]}")
        leaves = self.program.leaves
        for lid, g in _groups(self.prev_leaf[idx] + 1, len(leaves) + 1):
            if lid:
                lf = leaves[lid - 1]
                lf.behavior.stop(self.world, idx[g], lf.args)
        self.prev_leaf[idx] = -1
        compiled = self.compiled
        for node in self.program.nodes:
            k = node.index
            self.state[k][idx] = node.start
            self.counter[k][idx] = 0
            self.flags[k][idx] = False
            if k and not compiled:  # the root keeps every agent; children lose the restarted
                self._active[k] = np.setdiff1d(self._active[k], idx, assume_unique=True)
        if self._engine is not None and compiled:
            self._engine.restarted()
        self._forget()

    def _forget(self) -> None:
        """States changed outside the numpy loop: nothing remembered about last step holds."""
        n_nodes = len(self.program.nodes)
        self._seen_idx = [_NEVER] * n_nodes
        self._seen_groups = [None] * n_nodes
        self._settled = [None] * n_nodes
        self._leaf_groups = None
        self._child_flags.clear()

    def _rebuild_active(self) -> None:
        """Every node's agents from the states (the compiled backend stepped until now)."""
        self._active[1:] = [_EMPTY] * (len(self.program.nodes) - 1)
        self._walk(self.program.nodes[0], self._all)
        self._forget()

    def _walk(self, node: Node, idx: IntArray) -> None:
        cur = self.state[node.index][idx]
        for s, k in node.children.items():
            sub = idx[cur == s]
            self._active[k] = sub
            if sub.size:
                self._walk(self.program.nodes[k], sub)

    def stacks(self) -> IntArray:
        if self.compiled and self._engine is not None:
            return self._engine.stacks()
        p = self.program
        out = np.full((self.n_agents, p.depth), -1, dtype=np.intp)
        for node in p.nodes:
            idx = self._active[node.index]
            if idx.size:
                out[idx, node.depth] = self.state[node.index][idx]
        return out

"""The compiled step: one call decides every node of a runtime and performs the behaviors.

This module is the source of the kernel modules :mod:`hitab.runtime.codegen` writes, one per set
of compiled forms (a world's features, behaviors and targets, the hand-coded rules): each is this
file's text followed by four dispatchers, :func:`features`, :func:`behave`, :func:`target` and
:func:`rule`, which replace the four below and call the world's kernels by code. Numba resolves
those calls when it compiles a generated module, so each world's kernels are called directly (and
may be inlined), and each generated module is cached on disk like any other. It is written by
hand in the subset of Python that Numba compiles; it is never run from this module itself.

What :func:`run` does is :class:`hitab.runtime.vectorised.VectorisedRuntime`'s step: nodes in
pre-order, each with its agents (``S.act``, ascending), its feature rows, one choice per agent
from its state's policy and uniform, the transition's effects (flags, counters, fresh child
instances), then every leaf's ``stop``, ``start`` and ``step`` hooks for the agents that left,
entered or perform it. A node with a part only Python has (a feature or a policy without a
compiled form) is handed back: :func:`run` returns its index after computing its compiled
columns, Python fills in the rest (:mod:`hitab.runtime.compiled`) and calls :func:`run` again to
go on from that node. Leaves without compiled forms are left to Python too.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hitab.runtime.jit import kernel
from hitab.runtime.kernels import (
    C45,
    CHILD_COUNTER,
    CHILD_FLAG,
    COUNTER,
    FLAG,
    INC,
    KNN,
    MIX,
    RESET,
    RULE,
    TOROIDAL,
    WORLD,
    c45_choose,
    contains,
    knn_choose,
    mix_choose,
    normalise,
)

DONE, BAD_VALUE = -1, -2
"""What :func:`run` returns besides the index of a node Python must complete."""


@kernel
def features(code: int, w: Any, idx: Any, args: Any, out: Any) -> None:
    """The compiled feature ``code`` for agents ``idx`` (generated per set of forms)."""
    raise RuntimeError("only a generated kernel module computes features")


@kernel
def behave(code: int, w: Any, idx: Any, args: Any, pos: Any) -> None:
    """The compiled behavior hook ``code`` for agents ``idx`` (generated per set of forms)."""
    raise RuntimeError("only a generated kernel module performs behaviors")


@kernel
def target(code: int, w: Any, idx: Any, out: Any) -> None:
    """Positions of compiled target ``code`` for agents ``idx`` (generated per set of forms)."""
    raise RuntimeError("only a generated kernel module resolves targets")


@kernel
def rule(code: int, state: int, x: Any) -> int:
    """The state compiled rule ``code`` chooses in ``state`` for row ``x`` (generated)."""
    raise RuntimeError("only a generated kernel module runs rules")


@kernel
def _columns(T: Any, S: Any, B: Any, w: Any, k: int, idx: Any, cnt: int) -> bool:
    """Node ``k``'s compiled and built-in feature columns into ``B.X``; False on a bad value
    (where it is in ``B.info[1:4]``). Python columns are left for Python."""
    foff, soff = T.node_foff[k], T.node_soff[k]
    for j in range(T.node_nfeat[k]):
        col = foff + j
        src = T.col_src[col]
        if src == WORLD:
            out = B.col[:cnt]
            a0 = T.col_aoff[col]
            features(T.col_code[col], w, idx, T.args[a0 : a0 + T.col_an[col]], out)
            kind, nv, period = T.col_kind[col], T.col_nv[col], T.col_period[col]
            for r in range(cnt):
                v = out[r]
                if kind == TOROIDAL:
                    v = normalise(period, v)
                if not contains(kind, nv, v):
                    B.info[1], B.info[2], B.info[3] = k, r, j
                    B.X[r, j] = out[r]
                    return False
                B.X[r, j] = v
        elif src == COUNTER:
            for r in range(cnt):
                B.X[r, j] = S.counter[k, idx[r]]
        elif src in (CHILD_COUNTER, CHILD_FLAG):
            for r in range(cnt):
                a = idx[r]
                c = T.st_child[soff + B.cur[r]]
                v = 0.0
                if c >= 0 and src == CHILD_COUNTER:
                    v = S.counter[c, a]
                elif c >= 0:
                    slot = T.flag_slot[c, T.col_code[col]]
                    if slot >= 0 and S.flags[c, a, slot]:
                        v = 1.0
                B.X[r, j] = v
    return True


@kernel
def _choose(T: Any, B: Any, p: int, r: int, nf: int, u: float, dist: Any, votes: Any) -> int:
    """The state policy ``p`` chooses for row ``r`` of ``B.X``."""
    kind = T.pol_kind[p]
    x = B.X[r]
    if kind == C45:
        return c45_choose(T, p, x, u)
    if kind == KNN:
        return knn_choose(T, p, x, nf, u, dist, votes)
    if kind == RULE:
        return rule(T.pol[p, 0], T.pol[p, 1], x[:nf])
    if kind == MIX:
        return mix_choose(T, T.pol[p, 0], T.pol[p, 1], -1, u)
    return int(B.newst[r])  # a Python policy: Python chose already


@kernel
def _decide(
    T: Any, S: Any, B: Any, u: Any, forced: Any, k: int, idx: Any, cnt: int, keep: bool
) -> None:
    """Next states of node ``k``'s agents, the transitions' effects, the children's agents."""
    soff, d, start, nf = T.node_soff[k], T.node_depth[k], T.node_start[k], T.node_nfeat[k]
    dist = np.empty(T.ky.size + 1)
    votes = np.empty(T.classes.size + 1)
    for r in range(cnt):
        a = idx[r]
        s = B.cur[r]
        new = s
        p = T.st_policy[soff + s]
        if p >= 0:
            new = _choose(T, B, p, r, nf, u[a, d], dist, votes)
        if k == 0 and forced[a] >= 0:
            new = forced[a]
        if new != s:
            if keep:
                t = B.info[0]
                B.trans[t, 0], B.trans[t, 1], B.trans[t, 2], B.trans[t, 3] = a, d, s, new
                B.info[0] = t + 1
            kind = T.st_kind[soff + new]
            if kind == FLAG:
                S.flags[k, a, T.st_flag[soff + new]] = True
                new = start
            elif kind == INC:
                S.counter[k, a] += 1
            elif kind == RESET:
                S.counter[k, a] = 0
            S.state[k, a] = new
            c = T.st_child[soff + new]
            if c >= 0:  # a fresh instance of the child automaton
                S.state[c, a] = T.node_start[c]
                S.counter[c, a] = 0
                S.flags[c, a, :] = False
        lf = T.st_leaf[soff + new]
        if lf >= 0:
            S.leaf[a] = lf
        c = T.st_child[soff + new]
        if c >= 0:
            S.act[c, S.act_n[c]] = a
            S.act_n[c] += 1


@kernel
def _group(T: Any, B: Any, leaf: Any, take: Any, starts: Any) -> None:
    """Agents ``a`` with ``take[a]`` into ``B.order``, grouped by ``leaf[a]`` (ascending within
    a group); group ``l`` is ``B.order[starts[l]:starts[l + 1]]``."""
    starts[:] = 0
    for a in range(leaf.size):
        if take[a]:
            starts[leaf[a] + 1] += 1
    for g in range(1, starts.size):
        starts[g] += starts[g - 1]
    fill = starts[:-1].copy()
    for a in range(leaf.size):
        if take[a]:
            B.order[fill[leaf[a]]] = a
            fill[leaf[a]] += 1


@kernel
def _hooks(T: Any, B: Any, w: Any, codes: Any, starts: Any) -> None:
    """Call hook ``codes[l]`` (if compiled) for each group of :func:`_group`."""
    for lf in range(codes.size):
        lo, hi = starts[lf], starts[lf + 1]
        if hi == lo or codes[lf] < 0:
            continue
        idx = B.order[lo:hi]
        a0 = T.leaf_aoff[lf]
        pos = B.pos[: hi - lo]
        if T.leaf_target[lf] >= 0:
            target(T.leaf_target[lf], w, idx, pos)
        behave(codes[lf], w, idx, T.args[a0 : a0 + T.leaf_an[lf]], pos)


@kernel
def _act(T: Any, S: Any, B: Any, w: Any) -> None:
    """Every compiled leaf's hooks: ``stop`` for the agents that left it, ``start`` for those
    that entered, ``step`` for those performing it (one-shot: on entry only)."""
    n = S.leaf.size
    starts = np.empty(T.leaf_step.size + 1, np.int64)
    moved = np.empty(n, np.bool_)
    take = np.empty(n, np.bool_)
    for a in range(n):
        S.prev_copy[a] = S.prev_leaf[a]
        moved[a] = S.leaf[a] != S.prev_leaf[a]
    for a in range(n):
        take[a] = moved[a] and S.prev_leaf[a] >= 0
    _group(T, B, S.prev_leaf, take, starts)
    _hooks(T, B, w, T.leaf_stop, starts)
    for a in range(n):
        take[a] = moved[a] and S.leaf[a] >= 0
    _group(T, B, S.leaf, take, starts)
    _hooks(T, B, w, T.leaf_start, starts)
    for a in range(n):
        lf = S.leaf[a]
        take[a] = lf >= 0 and (moved[a] or not T.leaf_oneshot[lf])
    _group(T, B, S.leaf, take, starts)
    _hooks(T, B, w, T.leaf_step, starts)
    for a in range(n):
        S.prev_leaf[a] = S.leaf[a]


@kernel
def run(T: Any, S: Any, B: Any, u: Any, forced: Any, w: Any, entry: int, keep: bool) -> int:
    """Decide from node ``entry`` on, then act; see the module docstring.

    Args:
        T: the program's tables.
        S: the runtime's arrays.
        B: scratch space; after a return of a node's index, ``B.X`` holds its compiled columns
            and ``B.cur`` its agents' states.
        u: array of shape (n_agents, depth), this step's transition uniforms.
        forced: array of shape (n_agents,), the root states forced (-1: the policy decides).
        w: the world's compiled state.
        entry: 0 to start the step; ``k + 1`` to go on with node ``k``, which Python has
            completed (its Python columns in ``B.X``, its Python policies' choices in
            ``B.newst``).
        keep: whether to record the transitions.

    Returns:
        :data:`DONE`; :data:`BAD_VALUE` (a feature value outside its domain, where in
        ``B.info``); or the index of a node for Python to complete.
    """
    n = S.state.shape[1]
    first = 0
    if entry == 0:
        B.info[0] = 0
        S.leaf[:] = -1
        S.act_n[:] = 0
        S.act_n[0] = n
        for a in range(n):
            S.act[0, a] = a
    else:
        first = entry - 1
    for k in range(first, S.act_n.size):
        cnt = S.act_n[k]
        if cnt == 0:
            continue
        idx = S.act[k, :cnt]
        if k != first or entry == 0:
            soff = T.node_soff[k]
            decides = False
            for r in range(cnt):
                B.cur[r] = S.state[k, idx[r]]
                decides = decides or T.st_policy[soff + B.cur[r]] >= 0
            if decides:
                if not _columns(T, S, B, w, k, idx, cnt):
                    return BAD_VALUE
                if T.node_python[k]:
                    return k
        _decide(T, S, B, u, forced, k, idx, cnt, keep)
    _act(T, S, B, w)
    return DONE

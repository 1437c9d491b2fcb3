"""The compiled step: one call decides every node of a runtime and performs the behaviors.

This module is the source of the kernel modules :mod:`hitab.runtime.codegen` writes, one per set
of compiled forms (a world's features, behaviors and targets, the policies' kernels): each is
this file's text followed by four dispatchers, :func:`features`, :func:`behave`, :func:`target`
and :func:`choose`, which replace the four below and call the kernels by code. Numba resolves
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
go on from that node. Leaves without compiled forms are left to Python too: then :func:`run`
performs no hooks, and Python calls :func:`act` for each phase (``stop``, ``start``, ``step``)
before performing its own leaves' hooks of that phase, so that each agent's old behavior is
stopped before its new one starts and steps whichever of them is compiled (the dissertation's
line 930).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hitab.runtime.jit import kernel
from hitab.runtime.kernels import (
    CHILD_COUNTER,
    CHILD_FLAG,
    COUNTER,
    FLAG,
    INC,
    RESET,
    TOROIDAL,
    WORLD,
    borrow,
    contains,
    normalise,
    state_and_buffers,
    tables,
)

DONE, BAD_VALUE = -1, -2
"""What :func:`run` returns besides the index of a node Python must complete."""
STOP, START, STEP = 0, 1, 2
"""The phases of the hooks (:func:`act`), in the order they run."""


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
def choose(code: int, ints: Any, floats: Any, X: Any, row: int, u: float, scratch: Any) -> int:
    """The state policy kernel ``code`` chooses for row ``X[row]``, given the policy's own
    ``ints`` and ``floats`` (generated per set of forms; :mod:`hitab.runtime.forms`)."""
    raise RuntimeError("only a generated kernel module runs policies")


@kernel
def named(w: Any) -> Any:
    """The world's compiled state as its named tuple again, every array in it borrowed
    (generated per state's type): it is passed as a plain tuple, which Numba's dispatcher
    types far faster."""
    raise RuntimeError("only a generated kernel module rebuilds the world's state")


@kernel
def _columns(T: Any, S: Any, B: Any, w: Any, k: int, idx: Any, cnt: int) -> bool:
    """Node ``k``'s compiled and built-in feature columns into ``B.X``; False on a bad value
    (where it is in ``B.info[1:4]``). Python columns are left for Python."""
    # Arrays are taken out of the named tuples once, outside the loops.
    X, cur, col_out, counter, flags = B.X, B.cur, B.col, S.counter, S.flags
    st_child, flag_slot, all_args = T.st_child, T.flag_slot, T.args
    col_src, col_code, col_aoff, col_an = T.col_src, T.col_code, T.col_aoff, T.col_an
    col_kind, col_nv, col_period = T.col_kind, T.col_nv, T.col_period
    foff, soff = T.node_foff[k], T.node_soff[k]
    for j in range(T.node_nfeat[k]):
        col = foff + j
        src = col_src[col]
        if src == WORLD:
            out = col_out[:cnt]
            a0 = col_aoff[col]
            features(col_code[col], w, idx, all_args[a0 : a0 + col_an[col]], out)
            kind, nv, period = col_kind[col], col_nv[col], col_period[col]
            for r in range(cnt):
                v = out[r]
                if kind == TOROIDAL:
                    v = normalise(period, v)
                if not contains(kind, nv, v):
                    B.info[1], B.info[2], B.info[3] = k, r, j
                    X[r, j] = out[r]
                    return False
                X[r, j] = v
        elif src == COUNTER:
            for r in range(cnt):
                X[r, j] = counter[k, idx[r]]
        elif src in (CHILD_COUNTER, CHILD_FLAG):
            fid = col_code[col]
            for r in range(cnt):
                a = idx[r]
                c = st_child[soff + cur[r]]
                v = 0.0
                if c >= 0 and src == CHILD_COUNTER:
                    v = counter[c, a]
                elif c >= 0:
                    slot = flag_slot[c, fid]
                    if slot >= 0 and flags[c, a, slot]:
                        v = 1.0
                X[r, j] = v
    return True


@kernel
def _decide(
    T: Any, S: Any, B: Any, u: Any, forced: Any, k: int, idx: Any, cnt: int, keep: bool,
    scratch: Any,
) -> None:  # fmt: skip
    """Next states of node ``k``'s agents, the transitions' effects, the children's agents
    (``scratch``: the policies', as long as the longest any needs)."""
    # Arrays are taken out of the named tuples once (see _columns).
    st_policy, st_kind, st_flag, st_child, st_leaf = (
        T.st_policy, T.st_kind, T.st_flag, T.st_child, T.st_leaf
    )  # fmt: skip
    pol, pol_ints, pol_floats, node_start = T.pol, T.pol_ints, T.pol_floats, T.node_start
    state, counter, flags, leaf, act, act_n = S.state, S.counter, S.flags, S.leaf, S.act, S.act_n
    X, cur, newst, trans, info = B.X, B.cur, B.newst, B.trans, B.info
    soff, d, start = T.node_soff[k], T.node_depth[k], node_start[k]
    for r in range(cnt):
        a = idx[r]
        s = cur[r]
        new = s
        p = st_policy[soff + s]
        if p >= 0:
            if pol[p, 0] >= 0:
                ints = pol_ints[pol[p, 1] : pol[p, 2]]
                floats = pol_floats[pol[p, 3] : pol[p, 4]]
                new = choose(pol[p, 0], ints, floats, X, r, u[a, d], scratch)
            else:
                new = newst[r]  # a Python policy: Python chose already
        if k == 0 and forced[a] >= 0:
            new = forced[a]
        if new != s:
            if keep:
                t = info[0]
                trans[t, 0], trans[t, 1], trans[t, 2], trans[t, 3] = a, d, s, new
                info[0] = t + 1
            kind = st_kind[soff + new]
            if kind == FLAG:
                flags[k, a, st_flag[soff + new]] = True
                new = start
            elif kind == INC:
                counter[k, a] += 1
            elif kind == RESET:
                counter[k, a] = 0
            state[k, a] = new
            c = st_child[soff + new]
            if c >= 0:  # a fresh instance of the child automaton
                state[c, a] = node_start[c]
                counter[c, a] = 0
                for f in range(flags.shape[2]):
                    flags[c, a, f] = False
        lf = st_leaf[soff + new]
        if lf >= 0:
            leaf[a] = lf
        c = st_child[soff + new]
        if c >= 0:
            act[c, act_n[c]] = a
            act_n[c] += 1


@kernel
def _group(B: Any, leaf: Any, take: Any, starts: Any) -> None:
    """Agents ``a`` with ``take[a]`` into ``B.order``, grouped by ``leaf[a]`` (ascending within
    a group); group ``l`` is ``B.order[starts[l]:starts[l + 1]]``."""
    order = B.order
    starts[:] = 0
    for a in range(leaf.size):
        if take[a]:
            starts[leaf[a] + 1] += 1
    for g in range(1, starts.size):
        starts[g] += starts[g - 1]
    fill = starts[:-1].copy()
    for a in range(leaf.size):
        if take[a]:
            order[fill[leaf[a]]] = a
            fill[leaf[a]] += 1


@kernel
def _hooks(T: Any, B: Any, w: Any, codes: Any, starts: Any) -> None:
    """Call hook ``codes[l]`` (if compiled) for each group of :func:`_group`."""
    order, pos_all, all_args = B.order, B.pos, T.args
    leaf_aoff, leaf_an, leaf_target = T.leaf_aoff, T.leaf_an, T.leaf_target
    for lf in range(codes.size):
        lo, hi = starts[lf], starts[lf + 1]
        if hi == lo or codes[lf] < 0:
            continue
        idx = order[lo:hi]
        a0 = leaf_aoff[lf]
        pos = pos_all[: hi - lo]
        if leaf_target[lf] >= 0:
            target(leaf_target[lf], w, idx, pos)
        behave(codes[lf], w, idx, all_args[a0 : a0 + leaf_an[lf]], pos)


@kernel
def _act(T: Any, S: Any, B: Any, w: Any, phase: int) -> None:
    """One phase of every compiled leaf's hooks: :data:`STOP` for the agents that left it
    (after saving the leaves before this step in ``S.prev_copy``), :data:`START` for those that
    entered it, :data:`STEP` for those performing it (one-shot: on entry only; then the leaves
    become the previous ones)."""
    leaf, prev, prev_copy, oneshot = S.leaf, S.prev_leaf, S.prev_copy, T.leaf_oneshot
    n = leaf.size
    starts = np.empty(T.leaf_step.size + 1, np.int64)
    take = np.empty(n, np.bool_)
    if phase == STOP:
        for a in range(n):
            prev_copy[a] = prev[a]
            take[a] = leaf[a] != prev[a] and prev[a] >= 0
        _group(B, prev, take, starts)
        _hooks(T, B, w, T.leaf_stop, starts)
        return
    for a in range(n):
        moved = leaf[a] != prev_copy[a]
        if phase == START:
            take[a] = moved and leaf[a] >= 0
        else:
            take[a] = leaf[a] >= 0 and (moved or not oneshot[leaf[a]])
    _group(B, leaf, take, starts)
    _hooks(T, B, w, T.leaf_start if phase == START else T.leaf_step, starts)
    if phase == STEP:
        for a in range(n):
            prev[a] = leaf[a]


@kernel
def act(
    ti: Any, tf: Any, th: Any, si: Any, sf: Any, sh: Any, flags: Any, wt: Any, phase: int
) -> None:
    """One phase of the compiled leaves' hooks (:func:`_act`), for a program with leaves that
    Python performs: Python calls it before its own hooks of the same phase, so that every
    agent's old behavior is stopped before any new one starts or steps, compiled or not."""
    ti, tf, th, si, sf, sh = borrow(ti), borrow(tf), borrow(th), borrow(si), borrow(sf), borrow(sh)
    T = tables(ti, tf, th)
    S, B = state_and_buffers(si, sf, sh, borrow(flags))
    _act(T, S, B, named(wt), phase)


@kernel
def run(
    ti: Any, tf: Any, th: Any, si: Any, sf: Any, sh: Any, flags: Any, u: Any, forced: Any,
    wt: Any, entry: int, keep: bool, acts: bool,
) -> int:  # fmt: skip
    """Decide from node ``entry`` on, then act (if ``acts``); see the module docstring.

    Arguments come packed (:class:`~hitab.runtime.kernels.Block`, plain tuples): Numba's
    dispatcher costs about a tenth of a microsecond per array and far more per named tuple.
    Every array is borrowed (:func:`~hitab.runtime.kernels.borrow`) before anything else.

    Args:
        ti: the program's tables (:data:`~hitab.runtime.kernels.Tables`) as a block, with
            ``tf`` and ``th``.
        si: the runtime's arrays and scratch space (:data:`~hitab.runtime.kernels.State`,
            :data:`~hitab.runtime.kernels.Buffers`) as a block, with ``sf``, ``sh`` and the
            flags. After a return of a node's index, the buffers' ``X`` holds its compiled
            columns and ``cur`` its agents' states.
        u: array of shape (n_agents, depth), this step's transition uniforms.
        forced: array of shape (n_agents,), the root states forced (-1: the policy decides).
        wt: the world's compiled state, flattened to plain tuples.
        entry: 0 to start the step; ``k + 1`` to go on with node ``k``, which Python has
            completed (its Python columns in ``X``, its Python policies' choices in
            ``newst``).
        keep: whether to record the transitions.
        acts: whether to perform the leaves' hooks too: False when some leaf is Python's,
            whose hooks must run between the compiled ones, phase by phase (:func:`act`).

    Returns:
        :data:`DONE`; :data:`BAD_VALUE` (a feature value outside its domain, where in the
        buffers' ``info``); or the index of a node for Python to complete.
    """
    ti, tf, th, si, sf, sh = borrow(ti), borrow(tf), borrow(th), borrow(si), borrow(sf), borrow(sh)
    flags, u, forced = borrow(flags), borrow(u), borrow(forced)
    T = tables(ti, tf, th)
    S, B = state_and_buffers(si, sf, sh, flags)
    w = named(wt)
    state, act, act_n, cur, st_policy = S.state, S.act, S.act_n, B.cur, T.st_policy
    node_soff, node_python = T.node_soff, T.node_python
    n = state.shape[1]
    first = 0
    if entry == 0:
        B.info[0] = 0
        S.leaf[:] = -1
        act_n[:] = 0
        act_n[0] = n
        for a in range(n):
            act[0, a] = a
    else:
        first = entry - 1
    scratch = np.empty(max(T.pol_scratch[0], 1))  # the policies', for every node
    for k in range(first, act_n.size):
        cnt = act_n[k]
        if cnt == 0:
            continue
        idx = act[k, :cnt]
        if k != first or entry == 0:
            soff = node_soff[k]
            decides = False
            for r in range(cnt):
                cur[r] = state[k, idx[r]]
                decides = decides or st_policy[soff + cur[r]] >= 0
            if decides:
                if not _columns(T, S, B, w, k, idx, cnt):
                    return BAD_VALUE
                if node_python[k]:
                    return k
        _decide(T, S, B, u, forced, k, idx, cnt, keep, scratch)
    if acts:
        for phase in (STOP, START, STEP):
            _act(T, S, B, w, phase)
    return DONE

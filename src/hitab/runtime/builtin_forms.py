"""The compiled forms of the built-in policies: C4.5, K-NN, hand-coded mixes and rules.

Each is registered through :func:`hitab.runtime.forms.register_policy_form`, as a user's own
classifier would be: a layout, the fitted policy as integers and floats, and a kernel that
redoes, for one row, exactly the arithmetic of the policy's ``choose``, so that both backends
give the same bits: :func:`c45_choose` is :meth:`hitab.learn.c45.C45.choose`,
:func:`knn_choose` :meth:`hitab.learn.knn.KNN.choose`, :func:`mix_choose` a hand-coded mix's
:meth:`~hitab.runtime.policies.HandCoded.choose`; a hand-coded rule's kernel is its script's own
compiled rule (:attr:`~hitab.runtime.policies.Script.compiled`). ``tests/runtime/
test_policy_forms.py`` checks each against its numpy form on the same rows and uniforms
(:func:`hitab.runtime.forms.check_policy_form`). The SVM has no compiled form: it runs in
Python inside the compiled step.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hitab.learn._tree import SplitKind, in_arc
from hitab.learn.c45 import C45
from hitab.learn.knn import KNN
from hitab.runtime.forms import Call, Layout, register_policy_form
from hitab.runtime.jit import kernel, shared
from hitab.runtime.kernels import CONTINUOUS, DOMAIN_KINDS, TOROIDAL
from hitab.runtime.policies import HandCoded

shared(in_arc)

THRESHOLD, ARC = int(SplitKind.THRESHOLD), int(SplitKind.ARC)
"""C4.5 split kinds (:class:`~hitab.learn.c45.SplitKind`); anything else is a discrete split."""


@kernel
def draw(cum: Any, at: int, n: int, u: float) -> int:
    """The first index ``c`` whose cumulative probability ``cum[at + c]`` exceeds ``u`` (the
    last of the ``n`` is taken whatever it holds: it stands for infinity)."""
    c = 0
    while c < n - 1 and not cum[at + c] > u:
        c += 1
    return c


def _c45(p: C45) -> Layout:
    """A C4.5 tree: ints ``n_classes, n_nodes``, the classes, then per node its split column
    (-1 at leaves), split kind and first child; floats per node its threshold or arc start,
    its arc end, then its cumulative class distribution as :meth:`C45.choose` draws from it
    (:meth:`C45.leaf_cumulative`, so the ``sampling`` rule is in it)."""
    t = p.tree_
    ints = [p.classes_.size, t.n_nodes, *p.classes_.tolist()]
    ints += [*t.feature.tolist(), *t.kind.tolist(), *t.first_child.tolist()]
    floats = [*t.lo.tolist(), *t.hi.tolist(), *p.leaf_cumulative().ravel().tolist()]
    return Layout(c45_choose, ints, floats)


@kernel
def c45_choose(ints: Any, floats: Any, X: Any, row: int, u: float, scratch: Any) -> int:
    """The state a C4.5 tree (laid out by ``_c45``) draws for row ``X[row]`` with uniform ``u``."""
    n_cls, n = ints[0], ints[1]
    feat, kind, first = 2 + n_cls, 2 + n_cls + n, 2 + n_cls + 2 * n
    node = 0
    while ints[feat + node] >= 0:
        v = X[row, ints[feat + node]]
        k = ints[kind + node]
        if k == THRESHOLD:
            node = ints[first + node] + (1 if v > floats[node] else 0)
        elif k == ARC:
            node = ints[first + node] + (0 if in_arc(v, floats[node], floats[n + node]) else 1)
        else:
            node = ints[first + node] + int(np.floor(v + 0.5))
    return int(ints[2 + draw(floats, 2 * n + node * n_cls, n_cls, u)])


def _knn(p: KNN) -> Layout:
    """K-NN: ints ``n_train, n_features, k, n_classes``, 1 for majority sampling, the classes,
    each column's kind (:data:`~hitab.runtime.kernels.DOMAIN_KINDS`) and each example's class
    index; floats each column's low end, width and period, then the examples row by row.
    Scratch: a distance per example, a vote per class."""
    kinds, low, width, period = [], [], [], []
    for c in p.columns_:
        d = c.domain
        kinds.append(DOMAIN_KINDS[d.kind])
        lo, hi = float(d.low or 0.0), float(d.high or 1.0)
        low.append(lo)
        width.append(hi - lo)
        period.append(float(d.period or 1.0))
    n_train, nf = p.X_.shape
    ints = [n_train, nf, int(p.k), p.classes_.size, int(p.sampling == "majority")]
    ints += [*p.classes_.tolist(), *kinds, *p.y_.tolist()]
    floats = [*low, *width, *period, *p.X_.ravel().tolist()]
    return Layout(knn_choose, ints, floats, scratch=n_train + p.classes_.size)


@kernel
def knn_choose(ints: Any, floats: Any, X: Any, row: int, u: float, scratch: Any) -> int:
    """The state a K-NN policy (laid out by ``_knn``) chooses for row ``X[row]``.

    Proportional: a draw in proportion to the votes (``KNN.choose``), so a tie in votes needs no
    rule. Majority: ``KNN.predict``'s plurality, a tie in votes to the tied class of the nearest
    neighbour."""
    n_train, nf, k, n_cls, majority = ints[0], ints[1], ints[2], ints[3], ints[4]
    cls, kinds, y = 5, 5 + n_cls, 5 + n_cls + nf
    dist, votes = scratch[:n_train], scratch[n_train : n_train + n_cls]
    for i in range(n_train):
        acc = 0.0
        base = 3 * nf + i * nf
        for j in range(nf):
            a, b = X[row, j], floats[base + j]
            kind = ints[kinds + j]
            if kind == CONTINUOUS:
                low, width = floats[j], floats[nf + j]
                diff = (a - low) / width - (b - low) / width
            elif kind == TOROIDAL:
                period = floats[2 * nf + j]
                d = abs(a - b)
                diff = min(d, period - d) / (period / 2.0)
            else:
                diff = 1.0 if a != b else 0.0
            acc += diff * diff
        dist[i] = np.sqrt(acc)
    kk = min(k, n_train)
    for c in range(n_cls):
        votes[c] = 0.0
    # The kk nearest, ties to the lower index (a stable sort's first kk): pick minima in turn.
    for r in range(kk):
        best = -1
        for i in range(n_train):
            if dist[i] >= 0 and (best < 0 or dist[i] < dist[best]):
                best = i
        votes[ints[y + best]] += 1.0
        dist[best] = -1.0 - r  # taken, r-th nearest (distances are never negative)
    if majority == 1:  # the class of the nearest neighbour whose class has most votes
        most = 0.0
        for c in range(n_cls):
            most = max(most, votes[c])
        pick, rank = 0, float(kk)
        for i in range(n_train):
            c = ints[y + i]
            if dist[i] < 0 and -1.0 - dist[i] < rank and votes[c] == most:
                pick, rank = c, -1.0 - dist[i]
        return int(ints[cls + pick])
    total = 0.0
    for c in range(n_cls - 1):
        total += votes[c] / float(kk)
        if total > u:
            return int(ints[cls + c])
    return int(ints[cls + n_cls - 1])


def _hand_coded(p: HandCoded) -> Layout | None:
    """A mix: its cumulative table (``ints``: its length); a rule with a compiled form: that
    rule, called with the state's index; a rule without one runs in Python."""
    script = p.script
    if script.mix is not None:
        cum = script.cumulative
        return Layout(mix_choose, [cum.size], cum.tolist())
    if script.compiled is not None:
        ints = [script.draft.index(p.state), len(p.columns)]
        return Layout(script.compiled, ints, call=Call.RULE)
    return None


@kernel
def mix_choose(ints: Any, floats: Any, X: Any, row: int, u: float, scratch: Any) -> int:
    """The state a hand-coded mix draws with uniform ``u``: the first whose cumulative
    probability (``floats``, ``ints[0]`` of them, the last infinite) exceeds it."""
    return draw(floats, 0, ints[0], u)


register_policy_form(C45, _c45, [c45_choose])
register_policy_form(KNN, _knn, [knn_choose])
register_policy_form(HandCoded, _hand_coded, [mix_choose])


__all__ = ["c45_choose", "draw", "knn_choose", "mix_choose"]

"""Growing and pruning C4.5 trees as flat arrays (the engine behind :class:`~hitab.learn.c45.C45`).

The split criteria (:func:`entropy`, :func:`information_gain`, :func:`split_info`,
:func:`gain_ratio`) are written out plainly for reference and tests; the grower computes the same
quantities for all candidate splits of a node at once from integer class counts, looking
``n log2 n`` up in a table. :func:`grow` builds a :class:`Tree`; :func:`pessimistic_prune`
prunes one. How splits, stopping and leaves work is described in :mod:`hitab.learn.c45`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hitab.errors import HitabError
from hitab.model.features import Column, FeatureKind

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

_EPS = 1e-12
"""Gains below this are treated as zero (float noise from the n·log n formula)."""


class SplitKind(IntEnum):
    """How an inner node routes a row to one of its children (stored in ``Tree.kind``)."""

    LEAF = 0
    """Not a split: the node is a leaf."""
    THRESHOLD = 1
    """Continuous threshold ``t = lo``: child 0 if ``x <= t``, child 1 otherwise."""
    ARC = 2
    """Toroidal arc ``[lo, hi)`` (wrapping around 0 when ``lo > hi``): child 0 inside, 1 outside."""
    DISCRETE = 3
    """Categorical or boolean: child ``i`` for value index ``i``."""


def entropy(counts: ArrayLike) -> float:
    """Shannon entropy in bits of a class distribution given by counts.

    Args:
        counts: array of shape (n_classes,), non-negative counts (need not be integers).

    Returns:
        ``-sum(p_i * log2(p_i))`` with ``p_i = counts_i / sum(counts)``; 0 for an empty or pure set.
    """
    c = _as_counts(counts, "counts")
    total = float(c.sum())
    if total <= 0.0:
        return 0.0
    p = c[c > 0] / total
    return float(-(p * np.log2(p)).sum())


def information_gain(parent_counts: ArrayLike, child_counts_list: Sequence[ArrayLike]) -> float:
    """Expected reduction in entropy from splitting a set into children (eq. 2.2).

    Args:
        parent_counts: array of shape (n_classes,), class counts of the set being split.
        child_counts_list: one array of shape (n_classes,) per branch; they must add up to
            ``parent_counts``.

    Returns:
        ``entropy(parent) - sum(|S_v| / |S| * entropy(S_v))``.
    """
    parent = _as_counts(parent_counts, "parent_counts")
    children = [_as_counts(c, "child counts") for c in child_counts_list]
    if any(c.shape != parent.shape for c in children):
        raise ValueError(
            f"child counts must have shape {parent.shape}, got {[c.shape for c in children]}"
        )
    if children and not np.allclose(np.sum(children, axis=0), parent):
        raise ValueError(
            f"child counts must add up to the parent counts, got {np.sum(children, axis=0)}, "
            f"expected {parent}"
        )
    total = float(parent.sum())
    if total <= 0.0:
        return 0.0
    expected = sum(float(c.sum()) / total * entropy(c) for c in children)
    return entropy(parent) - expected


def split_info(child_sizes: ArrayLike) -> float:
    """Split information: the entropy of the branch sizes themselves.

    Args:
        child_sizes: array of shape (n_branches,), the number of examples in each branch.
    """
    return entropy(child_sizes)


def gain_ratio(parent_counts: ArrayLike, child_counts_list: Sequence[ArrayLike]) -> float:
    """Information gain divided by split information (0 when the split information is 0).

    Args:
        parent_counts: array of shape (n_classes,).
        child_counts_list: one array of shape (n_classes,) per branch, adding up to the parent.
    """
    sizes = [float(_as_counts(c, "child counts").sum()) for c in child_counts_list]
    si = split_info(sizes)
    if si <= 0.0:
        return 0.0
    return information_gain(parent_counts, child_counts_list) / si


def _as_counts(counts: ArrayLike, what: str) -> FloatArray:
    c = np.asarray(counts, dtype=np.float64)
    if c.ndim != 1:
        raise ValueError(f"{what} must be 1-dimensional, got shape {c.shape}")
    if np.any(c < 0) or not np.all(np.isfinite(c)):
        raise ValueError(f"{what} must be finite and non-negative, got {c.tolist()}")
    return c


@dataclass
class Tree:
    """A fitted C4.5 tree as flat arrays; node 0 is the root.

    The children of an inner node are the consecutive nodes
    ``first_child[i] .. first_child[i] + n_children[i] - 1``. Training examples are stored once, in
    ``samples``, ordered so that the examples of every node (inner or leaf) are the contiguous
    slice ``samples[start[i]:stop[i]]``.

    Attributes:
        feature: array of shape (n_nodes,), split column, -1 at leaves.
        kind: array of shape (n_nodes,), :class:`SplitKind` codes.
        lo: array of shape (n_nodes,), threshold (THRESHOLD) or arc start (ARC), else 0.
        hi: array of shape (n_nodes,), arc end (ARC), else 0.
        first_child: array of shape (n_nodes,), id of the first child, -1 at leaves.
        n_children: array of shape (n_nodes,), 0 at leaves.
        parent: array of shape (n_nodes,), -1 at the root.
        depth: array of shape (n_nodes,), 0 at the root.
        start: array of shape (n_nodes,), first position of the node's examples in ``samples``.
        stop: array of shape (n_nodes,), one past the last position.
        counts: array of shape (n_nodes, n_classes), class counts over ``classes_``; an empty
            branch carries its parent's counts.
        samples: array of shape (n_examples,), training example indices grouped by node.
    """

    feature: IntArray
    kind: IntArray
    lo: FloatArray
    hi: FloatArray
    first_child: IntArray
    n_children: IntArray
    parent: IntArray
    depth: IntArray
    start: IntArray
    stop: IntArray
    counts: NDArray[np.int64]
    samples: IntArray

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.feature.shape[0])

    @property
    def n_leaves(self) -> int:
        """Number of leaves."""
        return int(np.count_nonzero(self.feature < 0))

    @property
    def max_depth(self) -> int:
        """Depth of the deepest node (0 for a single leaf)."""
        return int(self.depth.max())

    @property
    def n_samples(self) -> IntArray:
        """Array of shape (n_nodes,): number of training examples at each node."""
        return self.stop - self.start

    def proba(self) -> FloatArray:
        """Array of shape (n_nodes, n_classes): class proportions at each node."""
        c = self.counts.astype(np.float64)
        p: FloatArray = c / c.sum(axis=1, keepdims=True)
        return p


@dataclass(frozen=True)
class _Plan:
    """How one column layout is searched; cached per layout, since refits reuse it."""

    sorted_cols: IntArray
    """Continuous columns, then toroidal columns: the ones searched on sorted values."""
    n_cont: int
    periods: tuple[float, ...]
    """Period of each toroidal column, in ``sorted_cols`` order."""
    disc: IntArray
    """Categorical and boolean columns."""
    disc_offset: IntArray
    """``arange(len(disc)) * vmax``: gives each discrete column its own block of bincount bins."""
    vmax: int
    split_kind: IntArray
    """:class:`SplitKind` of each column."""
    n_children: IntArray
    """Number of branches a split on each column makes."""


_SPLIT_OF: dict[FeatureKind, SplitKind] = {
    FeatureKind.CONTINUOUS: SplitKind.THRESHOLD,
    FeatureKind.TOROIDAL: SplitKind.ARC,
    FeatureKind.CATEGORICAL: SplitKind.DISCRETE,
    FeatureKind.BOOLEAN: SplitKind.DISCRETE,
}
"""How the tree splits each kind of domain. Splits work in the feature's own units (no scaling:
gain ratio does not change under it, and rules read in those units)."""


@functools.lru_cache(maxsize=256)
def _plan(columns: tuple[Column, ...]) -> _Plan:
    split = [_SPLIT_OF[c.kind] for c in columns]
    cont = [j for j, k in enumerate(split) if k is SplitKind.THRESHOLD]
    tor = [j for j, k in enumerate(split) if k is SplitKind.ARC]
    disc = [j for j, k in enumerate(split) if k is SplitKind.DISCRETE]
    vmax = max((columns[j].domain.n_values for j in disc), default=0)
    return _Plan(
        sorted_cols=np.array(cont + tor, dtype=np.intp),
        n_cont=len(cont),
        periods=tuple(float(columns[j].domain.period or 0.0) for j in tor),
        disc=np.array(disc, dtype=np.intp),
        disc_offset=np.arange(len(disc), dtype=np.intp) * vmax,
        vmax=vmax,
        split_kind=np.array(split, dtype=np.intp),
        n_children=np.array([max(c.domain.n_values, 2) for c in columns], dtype=np.intp),
    )


def in_arc(x: Any, lo: Any, hi: Any) -> Any:
    """Whether ``x`` lies on the arc ``[lo, hi)`` of a circle, which wraps around 0 when
    ``lo > hi`` (the inside of a :attr:`SplitKind.ARC` split, its child 0).

    The one statement of the rule: growing (:func:`_route`), :meth:`C45.leaf_index
    <hitab.learn.c45.C45.leaf_index>` and the compiled tree walk
    (:func:`hitab.runtime.builtin_forms.c45_choose`, through :func:`hitab.runtime.jit.shared`)
    call it, ``x`` an array of shape (n,) or one value. Written with ``&`` and ``|`` for both,
    in the subset of Python Numba compiles.
    """
    return (x >= lo) & (x < hi) if lo <= hi else (x >= lo) | (x < hi)


def _route(x: FloatArray, kind: int, lo: float, hi: float) -> IntArray:
    """Which child each row of one node goes to while growing.

    The rule of :meth:`~hitab.learn.c45.C45.leaf_index` (discrete values are validated integers
    here; the tests check that every training example reaches the leaf whose examples it is
    among).
    """
    if kind == SplitKind.THRESHOLD:
        return (x > lo).astype(np.intp)
    if kind == SplitKind.ARC:
        outside: IntArray = (~in_arc(x, lo, hi)).astype(np.intp)
        return outside
    return x.astype(np.intp)


@functools.lru_cache(maxsize=64)
def _nlogn_table(size: int) -> FloatArray:
    """``c * log2(c)`` for the integers ``c = 0 .. size - 1`` (read-only)."""
    c = np.arange(size, dtype=np.float64)
    table = c * np.log2(np.maximum(c, 1.0))
    table.flags.writeable = False
    return table


@dataclass(frozen=True)
class _SizeTerms:
    """The parts of the split scores of a node with ``m`` examples that depend on sizes only."""

    n_left: IntArray
    """Array of shape (n_candidates, 1): examples below each threshold candidate."""
    thr_sizes: FloatArray
    """Array of shape (n_candidates, 1): ``nlogn(n_left) + nlogn(m - n_left)``."""
    arc_sizes: FloatArray
    """Array of shape (m, m, 1): the same for the arc between the cuts after ``i1`` and ``i2``."""
    arc_ok: NDArray[np.bool_]
    """Array of shape (m, m, 1): ``i1 < i2`` and both sides hold at least ``min_samples_leaf``."""
    arc_n: IntArray
    """Array of shape (m, m): examples inside each arc (``i2 - i1``)."""


_CACHED_SIZES = 64
"""Nodes with at most this many examples reuse cached size terms (bounded memory)."""


def _size_terms(m: int, msl: int, with_arcs: bool) -> _SizeTerms:
    if m <= _CACHED_SIZES:
        return _cached_size_terms(m, msl, with_arcs)
    return _compute_size_terms(m, msl, with_arcs)


def _compute_size_terms(m: int, msl: int, with_arcs: bool) -> _SizeTerms:
    T = _nlogn_table(2 * m + 2)
    n_left = np.arange(msl, m - msl + 1, dtype=np.intp)[:, None]
    if with_arcs:
        pos = np.arange(m, dtype=np.intp)
        arc_n = pos[None, :] - pos[:, None]
        arc_sizes = (T[arc_n] + T[m - arc_n])[:, :, None]
        arc_ok = ((arc_n >= msl) & (m - arc_n >= msl))[:, :, None]
    else:
        arc_n = np.zeros((0, 0), dtype=np.intp)
        arc_sizes = np.zeros((0, 0, 1))
        arc_ok = np.zeros((0, 0, 1), dtype=bool)
    return _SizeTerms(n_left, T[n_left] + T[m - n_left], arc_sizes, arc_ok, arc_n)


_cached_size_terms = functools.lru_cache(maxsize=256)(_compute_size_terms)


class _Grower:
    """Grows one tree; holds the per-fit constants so that the per-node work stays small.

    Every count is an integer, so ``n log2 n`` is looked up in a table instead of computed; the
    table is twice as long as needed so that the (masked-out) entries of impossible candidates
    index it without bounds checks.
    """

    def __init__(
        self,
        X: FloatArray,
        yi: IntArray,
        n_classes: int,
        plan: _Plan,
        min_samples_leaf: int,
        max_depth: int | None,
    ) -> None:
        self.X = X
        self.yi = yi
        self.k = n_classes
        self.classes = np.arange(n_classes)
        self.plan = plan
        self.msl = min_samples_leaf
        self.max_depth = max_depth
        n, d = X.shape
        # Rounded up so that refits of similar sizes share one cached table.
        self.nlogn = _nlogn_table(1 << (2 * n + 2).bit_length())
        self.sorted_idx = np.arange(plan.sorted_cols.size)
        self.gain = np.empty(d)
        self.si = np.empty(d)
        self.lo = np.zeros(d)
        self.hi = np.zeros(d)

    def grow(self) -> Tree:
        n = self.X.shape[0]
        k = self.k
        plan = self.plan
        samples = np.arange(n, dtype=np.intp)
        feature: list[int] = [-1]
        kind: list[int] = [SplitKind.LEAF]
        lo: list[float] = [0.0]
        hi: list[float] = [0.0]
        first_child: list[int] = [-1]
        n_children: list[int] = [0]
        parent: list[int] = [-1]
        depth: list[int] = [0]
        start: list[int] = [0]
        stop: list[int] = [n]
        counts: list[IntArray] = [np.bincount(self.yi, minlength=k)]
        stack = [0]
        while stack:
            node = stack.pop()
            s, e = start[node], stop[node]
            cnt = counts[node]
            if (
                e - s < 2 * self.msl
                or np.count_nonzero(cnt) <= 1
                or (self.max_depth is not None and depth[node] >= self.max_depth)
            ):
                continue
            rows = samples[s:e]
            j = self._best_split(rows, cnt)
            if j < 0:
                continue
            nchild = int(plan.n_children[j])
            split_kind = int(plan.split_kind[j])
            t_lo, t_hi = float(self.lo[j]), float(self.hi[j])
            branch = _route(self.X[rows, j], split_kind, t_lo, t_hi)
            sizes = np.bincount(branch, minlength=nchild)
            if np.count_nonzero(sizes) < 2:
                continue  # degenerate midpoint between adjacent floats: keep the leaf
            child_counts = np.bincount(branch * k + self.yi[rows], minlength=nchild * k).reshape(
                nchild, k
            )
            # `rows` is a view into `samples`: group the node's examples by branch last.
            samples[s:e] = rows[np.argsort(branch, kind="stable")]
            feature[node] = j
            kind[node] = split_kind
            lo[node] = t_lo
            hi[node] = t_hi
            first_child[node] = len(feature)
            n_children[node] = nchild
            bound = s
            for b in range(nchild):
                size = int(sizes[b])
                feature.append(-1)
                kind.append(SplitKind.LEAF)
                lo.append(0.0)
                hi.append(0.0)
                first_child.append(-1)
                n_children.append(0)
                parent.append(node)
                depth.append(depth[node] + 1)
                start.append(bound)
                stop.append(bound + size)
                counts.append(child_counts[b] if size > 0 else cnt)
                bound += size
            stack.extend(range(len(feature) - 1, first_child[node] - 1, -1))
        return Tree(
            feature=np.array(feature, dtype=np.intp),
            kind=np.array(kind, dtype=np.intp),
            lo=np.array(lo, dtype=np.float64),
            hi=np.array(hi, dtype=np.float64),
            first_child=np.array(first_child, dtype=np.intp),
            n_children=np.array(n_children, dtype=np.intp),
            parent=np.array(parent, dtype=np.intp),
            depth=np.array(depth, dtype=np.intp),
            start=np.array(start, dtype=np.intp),
            stop=np.array(stop, dtype=np.intp),
            counts=np.array(counts, dtype=np.int64).reshape(len(feature), k),
            samples=samples,
        )

    def _best_split(self, rows: IntArray, cnt: IntArray) -> int:
        """Evaluate every feature on the node's rows; return the chosen column or -1.

        Leaves each feature's best gain, split information and split parameters in
        ``self.gain``, ``self.si``, ``self.lo`` and ``self.hi``.
        """
        plan = self.plan
        Xn = self.X[rows]
        yn = self.yi[rows]
        m = rows.shape[0]
        h = math.log2(m) - float(self.nlogn[cnt].sum()) / m
        self.gain.fill(-np.inf)
        sizes = _size_terms(m, self.msl, bool(plan.periods))
        if plan.sorted_cols.size:
            V = Xn[:, plan.sorted_cols]
            order = np.argsort(V, axis=0, kind="stable")
            sv = V[order, self.sorted_idx]
            cum = np.cumsum(yn[order][:, :, None] == self.classes, axis=0)
            nc = plan.n_cont
            if nc:
                self._continuous(sv[:, :nc], cum[:, :nc], cnt, m, h, sizes)
            if plan.periods:
                self._toroidal(sv[:, nc:], cum[:, nc:], cnt, m, h, sizes)
        if plan.disc.size:
            self._discrete(Xn, yn, m, h)
        ok = self.gain > _EPS
        if not ok.any():
            return -1
        average = float(self.gain[ok].sum()) / int(ok.sum())
        eligible = ok & (self.gain >= average - _EPS)
        ratio = np.where(eligible, self.gain / np.where(eligible, self.si, 1.0), -np.inf)
        return int(np.argmax(ratio))

    def _continuous(
        self, sv: FloatArray, cum: IntArray, cnt: IntArray, m: int, h: float, sizes: _SizeTerms
    ) -> None:
        """Best midpoint threshold of each continuous column.

        Args:
            sv: array of shape (m, n_cont), the node's values sorted per column.
            cum: array of shape (m, n_cont, k), cumulative class counts in that order.
        """
        T = self.nlogn
        # Candidate i cuts after sorted position i, leaving i + 1 examples below the threshold;
        # only positions leaving >= msl on both sides are considered.
        first, last = self.msl - 1, m - self.msl  # candidates first .. last - 1
        if last <= first:
            return
        left = cum[first:last]
        weighted = sizes.thr_sizes - np.add.reduce(T[left] + T[cnt - left], axis=-1)
        valid = sv[first + 1 : last + 1] > sv[first:last]
        gain = np.where(valid, h - weighted / m, -np.inf)
        best = gain.argmax(axis=0)
        idx = self.sorted_idx[: sv.shape[1]]
        pos = best + first
        below, above = sv[pos, idx], sv[pos + 1, idx]
        t = (below + above) / 2.0
        t = np.where((t >= below) & (t < above), t, below)
        cols = self.plan.sorted_cols[: sv.shape[1]]
        self.gain[cols] = gain[best, idx]
        self.si[cols] = math.log2(m) - sizes.thr_sizes[best, 0] / m
        self.lo[cols] = t

    def _toroidal(
        self, sv: FloatArray, cum: IntArray, cnt: IntArray, m: int, h: float, sizes: _SizeTerms
    ) -> None:
        """Best arc of each toroidal column.

        A cut after sorted position ``i`` (a position holding the last copy of its value) lies
        between that value and the next one; the cut after the last position wraps around 0. The
        arc from the cut after ``i1`` to the cut after ``i2 > i1`` holds positions ``i1+1 .. i2``,
        whose class counts are ``cum[i2] - cum[i1]``; all pairs are scored at once.

        Args:
            sv: array of shape (m, n_tor), the node's values sorted per column.
            cum: array of shape (m, n_tor, k), cumulative class counts in that order.
        """
        T = self.nlogn
        end = np.ones(sv.shape, dtype=bool)
        end[:-1] = sv[1:] != sv[:-1]
        # (m, m, n_tor, k); entries with i1 >= i2 are negative or meaningless and masked out
        # below (the lookup table is long enough for them).
        arc = cum[None, :, :, :] - cum[:, None, :, :]
        weighted = sizes.arc_sizes - np.add.reduce(T[arc] + T[cnt - arc], axis=-1)
        valid = sizes.arc_ok & end[:, None, :] & end[None, :, :]
        gain = np.where(valid, h - weighted / m, -np.inf)
        best = gain.reshape(m * m, -1).argmax(axis=0)
        nc = self.plan.n_cont
        for t, period in enumerate(self.plan.periods):
            i1, i2 = divmod(int(best[t]), m)
            g = float(gain[i1, i2, t])
            if not g > -np.inf:
                continue
            j = int(self.plan.sorted_cols[nc + t])
            a, b = _cut(sv[:, t], i1, period), _cut(sv[:, t], i2, period)
            if (b - a) % period > period / 2.0:
                a, b = b, a  # keep the shorter arc as the "in" side: it reads better
            self.gain[j] = g
            self.si[j] = math.log2(m) - float(sizes.arc_sizes[i1, i2, 0]) / m
            self.lo[j] = a
            self.hi[j] = b

    def _discrete(self, Xn: FloatArray, yn: IntArray, m: int, h: float) -> None:
        """Multiway split of each categorical and boolean column."""
        plan = self.plan
        T = self.nlogn
        k = self.k
        nd = plan.disc.size
        codes = Xn[:, plan.disc].astype(np.intp) + plan.disc_offset
        cc = np.bincount((codes * k + yn[:, None]).ravel(), minlength=nd * plan.vmax * k)
        cc = cc.reshape(nd, plan.vmax, k)
        branch = np.add.reduce(cc, axis=-1)
        n_big = np.add.reduce(branch >= self.msl, axis=1)
        size_term = np.add.reduce(T[branch], axis=-1)
        weighted = size_term - np.add.reduce(T[cc].reshape(nd, -1), axis=-1)
        self.gain[plan.disc] = np.where(n_big >= 2, h - weighted / m, -np.inf)
        self.si[plan.disc] = math.log2(m) - size_term / m


def _cut(sv: FloatArray, i: int, period: float) -> float:
    """The cut after sorted position ``i`` (the last copy of its value) on a circle.

    Midway between ``sv[i]`` and the next larger value; after the largest value the cut lies
    midway to the smallest value plus one period, wrapped into ``[0, period)``.
    """
    below = float(sv[i])
    if i < sv.shape[0] - 1:
        above = float(sv[i + 1])
        c = (below + above) / 2.0
        return c if below < c <= above else above
    first = float(sv[0])
    c = (below + first + period) / 2.0
    if c >= period:
        c -= period
        return c if c <= first else first
    return c if c > below else first


def pessimistic_prune(tree: Tree) -> Tree:
    """Pessimistic Error Pruning (Quinlan 1987) of a fitted tree, top-down.

    For an inner node ``t`` with ``N`` training examples, ``e(t)`` errors as a leaf and a subtree
    whose non-empty leaves make ``E`` errors in total, the continuity-corrected error counts are
    ``e'(t) = e(t) + 1/2`` and ``E' = E + L/2`` (``L`` non-empty leaves), with standard error
    ``SE = sqrt(E' (N - E') / N)``. The subtree is replaced by a leaf when
    ``e'(t) <= E' + SE``. Nodes are visited from the root down, so a pruned subtree is not examined
    further. Branches without training examples (unseen categories) make no training decisions
    and so are left out of ``L``.

    Args:
        tree: the unpruned tree.

    Returns:
        A new, compacted tree; examples and counts of the surviving nodes are unchanged.
    """
    n_nodes = tree.n_nodes
    n = tree.n_samples.astype(np.float64)
    leaf_err = n - tree.counts.max(axis=1)
    sub_err = np.zeros(n_nodes)
    sub_leaves = np.zeros(n_nodes)
    # Children always have larger ids than their parent, so one reverse pass accumulates subtrees.
    for i in range(n_nodes - 1, -1, -1):
        if tree.feature[i] < 0:
            if n[i] > 0:
                sub_err[i] = leaf_err[i]
                sub_leaves[i] = 1.0
        else:
            kids = slice(tree.first_child[i], tree.first_child[i] + tree.n_children[i])
            sub_err[i] = sub_err[kids].sum()
            sub_leaves[i] = sub_leaves[kids].sum()
    make_leaf = np.zeros(n_nodes, dtype=bool)
    stack = [0]
    while stack:
        i = stack.pop()
        if tree.feature[i] < 0:
            continue
        e_sub = sub_err[i] + sub_leaves[i] / 2.0
        se = math.sqrt(max(e_sub * (n[i] - e_sub), 0.0) / n[i])
        if leaf_err[i] + 0.5 <= e_sub + se:
            make_leaf[i] = True
        else:
            stack.extend(range(tree.first_child[i], tree.first_child[i] + tree.n_children[i]))
    return _compact(tree, make_leaf)


def _compact(tree: Tree, make_leaf: NDArray[np.bool_]) -> Tree:
    """Drop the descendants of the nodes in ``make_leaf`` and renumber the rest breadth-first."""
    old: list[int] = [0]
    new_first: list[int] = []
    i = 0
    while i < len(old):
        o = old[i]
        if tree.feature[o] >= 0 and not make_leaf[o]:
            new_first.append(len(old))
            old.extend(range(tree.first_child[o], tree.first_child[o] + tree.n_children[o]))
        else:
            new_first.append(-1)
        i += 1
    idx = np.array(old, dtype=np.intp)
    first_child = np.array(new_first, dtype=np.intp)
    leaf = first_child < 0
    n_children = np.where(leaf, 0, tree.n_children[idx])
    parent = np.full(idx.size, -1, dtype=np.intp)
    for p in np.flatnonzero(~leaf):
        parent[first_child[p] : first_child[p] + n_children[p]] = p
    return Tree(
        feature=np.where(leaf, -1, tree.feature[idx]),
        kind=np.where(leaf, SplitKind.LEAF, tree.kind[idx]),
        lo=np.where(leaf, 0.0, tree.lo[idx]),
        hi=np.where(leaf, 0.0, tree.hi[idx]),
        first_child=first_child,
        n_children=n_children,
        parent=parent,
        depth=tree.depth[idx].copy(),
        start=tree.start[idx].copy(),
        stop=tree.stop[idx].copy(),
        counts=tree.counts[idx].copy(),
        samples=tree.samples.copy(),
    )


def grow(
    X: FloatArray,
    yi: IntArray,
    n_classes: int,
    columns: Sequence[Column],
    min_samples_leaf: int,
    max_depth: int | None,
) -> Tree:
    """Grow an unpruned tree.

    Args:
        X: array of shape (n, n_features), normalised (toroidal columns in ``[0, period)``).
        yi: array of shape (n,), class indices in ``0 .. n_classes - 1``.
        n_classes: number of classes.
        columns: the domain of each column.
        min_samples_leaf: a split must leave at least this many examples in at least two
            branches (in both branches of a binary split).
        max_depth: maximum depth of a leaf (root = 0), ``None`` for unlimited.

    Raises:
        HitabError: a categorical or boolean value is not an index of its domain.
    """
    plan = _plan(tuple(columns))
    if plan.disc.size:
        _check_discrete(X[:, plan.disc], [columns[j] for j in plan.disc])
    return _Grower(X, yi, n_classes, plan, min_samples_leaf, max_depth).grow()


def _check_discrete(values: FloatArray, columns: Sequence[Column]) -> None:
    """Raise unless every categorical/boolean value is a valid index of its domain.

    Args:
        values: array of shape (n, n_discrete), the discrete columns.
        columns: the discrete columns.
    """
    bad = ~np.stack([c.domain.contains(values[:, j]) for j, c in enumerate(columns)], axis=1)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise HitabError(
            f"feature {columns[j].name!r} got value {float(values[i, j]):g}, expected an index in "
            f"[0, {columns[j].domain.n_values})"
        )

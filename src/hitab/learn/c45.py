"""C4.5 decision trees with toroidal arcs and probabilistic leaves: HiTAB's default classifier.

Why this is written in the project rather than taken from a library: HiTAB needs, at once,
Quinlan's *gain ratio* split criterion, splits of *toroidal* features (angles) into an arc and its
complement, multiway splits of categorical features, and *probabilistic leaves* that keep their
class counts and the indices of their training examples (the runtime samples the next state from a
leaf's counts; unlearning asks which examples formed a leaf). scikit-learn's
``DecisionTreeClassifier`` (CART) offers binary threshold splits by Gini or information gain only,
and no other maintained Python library covers the combination either.

The tree (sections 2.2.1 and 4.1 of the dissertation; Quinlan, *C4.5*, 1993):

- *Splits.* For every feature the best split is found by information gain: continuous features at
  the midpoints between consecutive distinct values (``x <= t`` / ``x > t``); toroidal features at
  an arc ``[a, b)`` between midpoints of circularly consecutive distinct values, which may wrap
  around 0, versus its complement; categorical features one branch per value of the domain;
  boolean features by value. Among the features whose gain is at least the average gain of the
  features that can split at all, the one with the best gain ratio wins (C4.5's rule; ties go to
  the lower column index).
- *Stopping.* A node becomes a leaf when it is pure, holds fewer than ``2 * min_samples_leaf``
  examples, reached ``max_depth``, or no split has positive gain. Every split must leave at least
  ``min_samples_leaf`` examples in at least two branches (for binary splits: in both).
- *Leaves* keep their class counts; ``predict_proba`` is the leaf's class proportions, and
  ``choose`` samples the next state from them (``sampling="proportional"``, the default: line
  942 of the dissertation, HiTAB's probabilistic leaves) or takes the leaf's plurality class
  (``"majority"``, traditional C4.5). A categorical branch that no training example reaches
  becomes a leaf carrying its parent's counts (and, for :meth:`C45.responsible_examples`, its
  parent's examples).
- *Pruning* (optional): Pessimistic Error Pruning (Quinlan 1987), see :func:`pessimistic_prune`.

The fitted tree is a :class:`Tree` of flat arrays; a batch is classified node by node from the
root, each inner node routing the rows that reach it with a few array operations. This module is
the estimator; growing and pruning the tree are in the private :mod:`hitab.learn._tree` (as
scikit-learn keeps ``_tree`` apart from ``_classes``), whose public names are re-exported here.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hitab.errors import FormatError, HitabError, NotFittedError
from hitab.learn._tree import (
    SplitKind,
    Tree,
    entropy,
    gain_ratio,
    grow,
    in_arc,
    information_gain,
    pessimistic_prune,
    split_info,
)
from hitab.learn.base import TransitionClassifier, format_class
from hitab.model.features import Column

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

# Plain ints for the prediction hot path (enum attribute access costs more than the comparison).
_THRESHOLD = int(SplitKind.THRESHOLD)
_ARC = int(SplitKind.ARC)

_ARRAY_FIELDS = (
    "feature",
    "kind",
    "lo",
    "hi",
    "first_child",
    "n_children",
    "parent",
    "start",
    "stop",
)
"""The :class:`Tree` fields of shape (n_nodes,) in the saved state (``depth`` is derived)."""

__all__ = [
    "C45",
    "SplitKind",
    "Tree",
    "entropy",
    "gain_ratio",
    "information_gain",
    "pessimistic_prune",
    "split_info",
]


_PRUNERS: dict[str, Callable[[Tree], Tree] | None] = {
    "none": None,
    "pep": pessimistic_prune,
}
"""``pruning`` option -> implementation."""


class C45(TransitionClassifier):
    """C4.5 decision tree with gain-ratio splits, toroidal arcs and probabilistic leaves.

    Args:
        min_samples_leaf: a split must leave at least this many examples in at least two
            branches (both branches of a binary split).
        max_depth: maximum depth of a leaf (root = 0); ``None`` for unlimited.
        pruning: ``"none"`` or ``"pep"`` (Pessimistic Error Pruning, Quinlan 1987).
        sampling: ``"proportional"`` (the next state drawn from the leaf's class counts, line 942)
            or ``"majority"`` (the leaf's plurality class); see :data:`~hitab.learn.base.SAMPLING`.

    Attributes:
        tree_: the fitted :class:`Tree`.
        classes_: array of shape (n_classes,), sorted training labels.
        columns_: the column domains the tree was fitted with.
    """

    kind = "c45"
    tree_: Tree

    def __init__(
        self,
        *,
        min_samples_leaf: int = 1,
        max_depth: int | None = None,
        pruning: str = "none",
        sampling: str = "proportional",
    ) -> None:
        self.min_samples_leaf = min_samples_leaf
        self.max_depth = max_depth
        self.pruning = pruning
        self.sampling = sampling

    def _check_params(self) -> None:
        msl = self.min_samples_leaf
        if isinstance(msl, bool) or not isinstance(msl, int | np.integer) or msl < 1:
            raise HitabError(f"min_samples_leaf must be an integer >= 1, got {msl!r}")
        md = self.max_depth
        if md is not None and (
            isinstance(md, bool) or not isinstance(md, int | np.integer) or md < 0
        ):
            raise HitabError(f"max_depth must be None or an integer >= 0, got {md!r}")
        if self.pruning not in _PRUNERS:
            raise HitabError(
                f"unknown pruning {self.pruning!r}, expected one of: {', '.join(_PRUNERS)}"
            )

    def _fit(self, X: FloatArray, y: IntArray) -> None:
        self._check_params()
        yi = np.searchsorted(self.classes_, y).astype(np.intp)
        md = None if self.max_depth is None else int(self.max_depth)
        tree = grow(X, yi, self.classes_.size, self.columns_, int(self.min_samples_leaf), md)
        prune = _PRUNERS[self.pruning]
        if prune is not None:
            tree = prune(tree)
        self._set_tree(tree)

    def _set_tree(self, tree: Tree) -> None:
        self.tree_ = tree
        self._proba = proba = tree.proba()
        if self.sampling == "majority":  # all the weight on the class predict picks
            proba = np.eye(proba.shape[1])[proba.argmax(axis=1)]
        cum = np.cumsum(proba, axis=1)
        cum[:, -1] = np.inf  # the last class takes whatever rounding leaves over
        self._cum = cum
        leaves = tree.counts[tree.feature < 0]
        self._pure = bool((np.count_nonzero(leaves, axis=1) == 1).all())

    @property
    def ignores_u(self) -> bool:
        """True under majority sampling, or when every leaf holds examples of a single class
        (False before fitting)."""
        return self.sampling == "majority" or bool(getattr(self, "_pure", False))

    def leaf_cumulative(self) -> FloatArray:
        """What :meth:`choose` compares the uniforms with: per tree node, the cumulative class
        distribution it draws from (its class proportions, or all on its plurality class under
        majority sampling; the last entry infinite), array of shape (n_nodes, n_classes)."""
        self._node(0)
        out: FloatArray = self._cum
        return out

    def choose(self, X: FloatArray, u: FloatArray) -> IntArray:
        """One class per row from its leaf (see the base class): drawn from the leaf's class
        counts, or its plurality class under majority sampling.

        Same choices as the base implementation, from cumulative leaf distributions computed
        once at fit time instead of per call: this is the runtime's hot path.
        """
        u = np.asarray(u, dtype=np.float64)
        leaves = self.leaf_index(X)
        if u.shape != leaves.shape:
            raise HitabError(f"u must have shape {leaves.shape}, got {u.shape}")
        pick = (self._cum[leaves] > u[:, None]).argmax(axis=1)
        return np.asarray(self.classes_[pick], dtype=np.intp)

    def leaf_index(self, X: FloatArray) -> IntArray:
        """The leaf each row reaches.

        Args:
            X: array of shape (n, n_features).

        Returns:
            array of shape (n,), node ids into ``tree_``.
        """
        X = self._check_X(X)
        t = self.tree_
        node = np.zeros(X.shape[0], dtype=np.intp)
        # Node by node from the root, each with the rows that reach it: a node's split is then
        # a scalar rule (a handful of array operations), and empty branches cost nothing.
        todo: list[tuple[int, IntArray]] = [(0, np.arange(X.shape[0]))]
        while todo:
            nd, rows = todo.pop()
            f = int(t.feature[nd])
            if f < 0:
                node[rows] = nd
                continue
            x = X[rows, f]
            kind, lo, hi = int(t.kind[nd]), float(t.lo[nd]), float(t.hi[nd])
            first, n_children = int(t.first_child[nd]), int(t.n_children[nd])
            if kind == _THRESHOLD:
                right = x > lo
            elif kind == _ARC:
                right = ~in_arc(x, lo, hi)
            else:
                off = np.floor(x + 0.5).astype(np.intp)
                bad = (off < 0) | (off >= n_children)
                if bad.any():
                    i = int(bad.argmax())
                    col = self.columns_[f]
                    raise HitabError(
                        f"feature {col.name!r} got value {float(x[i]):g}, expected an index in "
                        f"[0, {col.domain.n_values})"
                    )
                for c in range(n_children):
                    sub = rows[off == c]
                    if sub.size:
                        todo.append((first + c, sub))
                continue
            if right.all():
                todo.append((first + 1, rows))
            elif not right.any():
                todo.append((first, rows))
            else:
                todo.append((first, rows[~right]))
                todo.append((first + 1, rows[right]))
        return node

    def predict_proba(self, X: FloatArray) -> FloatArray:
        """Class proportions of the leaf each row reaches, array of shape (n, n_classes)."""
        leaves = self.leaf_index(X)
        proba: FloatArray = self._proba[leaves]
        return proba

    def parent_of(self, node: int) -> int:
        """Id of a node's parent, -1 for the root."""
        i = self._node(node)
        return int(self.tree_.parent[i])

    def subtree_examples(self, node: int) -> IntArray:
        """Sorted training indices of every example in the subtree rooted at ``node``."""
        i = self._node(node)
        t = self.tree_
        return np.sort(t.samples[t.start[i] : t.stop[i]])

    def responsible_examples(self, x: FloatArray) -> IntArray:
        """Sorted training indices of the examples at the leaf ``x`` reaches.

        A leaf for a category no training example had holds no examples; its decision comes from
        its parent's counts, so the parent's examples are returned.

        Args:
            x: array of shape (n_features,).
        """
        row = _one_row(x)
        node = int(self.leaf_index(row)[0])
        t = self.tree_
        while t.stop[node] == t.start[node] and t.parent[node] >= 0:
            node = int(t.parent[node])
        return self.subtree_examples(node)

    def _node(self, node: int) -> int:
        if not hasattr(self, "tree_"):
            raise NotFittedError("C45 is not fitted yet; call fit first")
        i = int(node)
        if not 0 <= i < self.tree_.n_nodes:
            raise HitabError(f"node id must be in [0, {self.tree_.n_nodes}), got {node}")
        return i

    def render(self, class_names: Sequence[str] | None = None) -> str:
        """One rule per leaf, e.g. ``distance-to(home) <= 4.9 and ball-visible = true -> Release``.

        Each rule ends with the leaf's majority count over its examples, ``[3/4]``, followed by the
        other classes when the leaf is mixed: ``[3/4; Wait 1/4]``.
        """
        self._node(0)
        t = self.tree_
        lines: list[str] = []
        stack: list[tuple[int, list[str]]] = [(0, [])]
        while stack:
            i, conds = stack.pop()
            if t.feature[i] < 0:
                head = " and ".join(conds) if conds else "always"
                lines.append(f"{head} -> {self._leaf_text(i, class_names)}")
                continue
            col = self.columns_[int(t.feature[i])]
            kids = []
            for b in range(int(t.n_children[i])):
                kids.append((int(t.first_child[i]) + b, [*conds, _condition(col, t, i, b)]))
            stack.extend(reversed(kids))
        return "\n".join(lines)

    def _leaf_text(self, i: int, class_names: Sequence[str] | None) -> str:
        t = self.tree_
        c = t.counts[i]
        total = int(c.sum())
        order = sorted(range(c.size), key=lambda k: (-int(c[k]), k))
        names = [format_class(int(self.classes_[k]), class_names) for k in order]
        head = f"{names[0]}  [{int(c[order[0]])}/{total}"
        rest = [f"{names[r]} {int(c[k])}/{total}" for r, k in enumerate(order) if r and c[k] > 0]
        text = head + ("; " + ", ".join(rest) if rest else "") + "]"
        if t.stop[i] == t.start[i]:
            text += "  (no examples: parent's counts)"
        return text

    def _state_dict(self) -> dict[str, Any]:
        t = self.tree_
        d: dict[str, Any] = {name: getattr(t, name).tolist() for name in _ARRAY_FIELDS}
        d["counts"] = t.counts.tolist()
        d["samples"] = t.samples.tolist()
        return d

    def _load_state(self, state: dict[str, Any]) -> None:
        try:
            ints = {
                name: np.asarray(state[name], dtype=np.intp)
                for name in _ARRAY_FIELDS
                if name not in ("lo", "hi")
            }
            lo = np.asarray(state["lo"], dtype=np.float64)
            hi = np.asarray(state["hi"], dtype=np.float64)
            counts = np.asarray(state["counts"], dtype=np.int64)
            samples = np.asarray(state["samples"], dtype=np.intp)
        except (KeyError, TypeError, ValueError) as e:
            raise FormatError(f"malformed c45 state: {e}") from None
        n_nodes = ints["feature"].shape[0]
        shapes = [a.shape for a in (*ints.values(), lo, hi)]
        if n_nodes == 0 or any(s != (n_nodes,) for s in shapes):
            raise FormatError(f"c45 state arrays must all have shape ({n_nodes},), got {shapes}")
        if counts.shape != (n_nodes, self.classes_.size):
            raise FormatError(
                f"c45 counts must have shape ({n_nodes}, {self.classes_.size}), got {counts.shape}"
            )
        feature, first, nkids = ints["feature"], ints["first_child"], ints["n_children"]
        inner = feature >= 0
        ids = np.arange(n_nodes)
        problems = [
            (feature[inner] >= self.n_features_in_).any(),
            ~np.isin(ints["kind"][inner], [SplitKind.THRESHOLD, SplitKind.ARC, SplitKind.DISCRETE]),
            (first[inner] <= ids[inner]).any() or (first + nkids)[inner].max(initial=0) > n_nodes,
            (ints["parent"][1:] < 0).any() or (ints["parent"][1:] >= ids[1:]).any(),
            (counts < 0).any() or (counts.sum(axis=1) <= 0).any(),
            (ints["start"] < 0).any() or (ints["stop"] > samples.size).any(),
            (ints["start"] > ints["stop"]).any(),
        ]
        if any(bool(np.any(p)) for p in problems):
            raise FormatError("c45 state is inconsistent (bad node references, kinds or counts)")
        parent = ints["parent"]
        depth = np.zeros(n_nodes, dtype=np.intp)
        for i in range(1, n_nodes):
            depth[i] = depth[parent[i]] + 1
        self._set_tree(
            Tree(
                feature=ints["feature"],
                kind=ints["kind"],
                lo=lo,
                hi=hi,
                first_child=ints["first_child"],
                n_children=ints["n_children"],
                parent=parent,
                depth=depth,
                start=ints["start"],
                stop=ints["stop"],
                counts=counts,
                samples=samples,
            )
        )


def _condition(col: Column, t: Tree, i: int, branch: int) -> str:
    fmt = col.domain.format_value
    kind = int(t.kind[i])
    if kind == SplitKind.THRESHOLD:
        return f"{col.name} {'<=' if branch == 0 else '>'} {fmt(float(t.lo[i]))}"
    if kind == SplitKind.ARC:
        op = "in" if branch == 0 else "not in"
        return f"{col.name} {op} [{fmt(float(t.lo[i]))}, {fmt(float(t.hi[i]))})"
    return f"{col.name} = {fmt(float(branch))}"


def _one_row(x: FloatArray) -> FloatArray:
    row = np.asarray(x, dtype=np.float64)
    if row.ndim != 1:
        raise HitabError(f"x must be 1-dimensional, got shape {row.shape}")
    return row[None, :]

"""Laying a compiled program out as the arrays the compiled step reads (:class:`Tables`).

Each node, state, feature column, policy and leaf of the :class:`~hitab.runtime.program.Program`
becomes rows of flat arrays (:class:`hitab.runtime.kernels.Tables`). What has a compiled form
gets a code into the generated kernel module's dispatchers (:class:`~hitab.runtime.codegen.Forms`);
what has none is marked for Python: feature columns and policies make their node a Python node
(completed by numpy inside the same step), basic behaviors without a compiled form are performed
by numpy after the step's compiled hooks.

Policies with compiled forms: :class:`~hitab.learn.c45.C45` (its flat ``tree_`` and the leaves'
cumulative class distributions, as :meth:`C45.choose` computes them, so its ``sampling`` rule is
in them), :class:`~hitab.learn.knn.KNN` (``X_``, ``y_``, ``k``, ``sampling`` and the column
domains), and :class:`~hitab.runtime.policies.HandCoded`
rules whose script gives a compiled rule or a mix. Exact types are required: a subclass may
choose differently, so it runs in Python.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hitab.learn.c45 import C45
from hitab.learn.knn import KNN
from hitab.model.compiled import arguments
from hitab.model.features import Domain, FeatureKind
from hitab.model.world import World
from hitab.runtime import kernels as kn
from hitab.runtime.codegen import Forms, shape_of
from hitab.runtime.policies import HandCoded
from hitab.runtime.program import Leaf, Node, Policy, Program

_KIND = {
    FeatureKind.CONTINUOUS: kn.CONTINUOUS,
    FeatureKind.TOROIDAL: kn.TOROIDAL,
    FeatureKind.CATEGORICAL: kn.CATEGORICAL,
    FeatureKind.BOOLEAN: kn.BOOLEAN,
}
_BUILTIN = {"counter": kn.COUNTER, "child-counter": kn.CHILD_COUNTER, "flag": kn.CHILD_FLAG}


class _Codes:
    """Functions numbered in order of first use."""

    def __init__(self) -> None:
        self.items: list[Callable[..., Any]] = []

    def __call__(self, fn: Callable[..., Any]) -> int:
        for i, f in enumerate(self.items):
            if f is fn:
                return i
        self.items.append(fn)
        return len(self.items) - 1


@dataclass
class Packed:
    """A program's tables, the forms they call, and what is left to Python.

    Attributes:
        tables: the arrays (:data:`hitab.runtime.kernels.Tables`) as one block.
        forms: the compiled forms the tables' codes refer to.
        python_columns: per node, the indices of its feature columns Python computes.
        python_policies: per node, ``(state, policy)`` pairs Python decides.
        python_leaves: leaves Python performs.
        compiled_nodes: how many nodes run wholly compiled.
    """

    tables: kn.Block
    forms: Forms
    python_columns: list[list[int]]
    python_policies: list[list[tuple[int, Policy]]]
    python_leaves: list[int]
    compiled_nodes: int


@dataclass
class _Builder:
    world: World
    has_state: bool
    ints: dict[str, list[int]] = field(default_factory=dict)
    floats: dict[str, list[float]] = field(default_factory=dict)
    policy_ids: dict[int, int] = field(default_factory=dict)
    pol: list[list[int]] = field(default_factory=list)
    features: _Codes = field(default_factory=_Codes)
    behave: _Codes = field(default_factory=_Codes)
    target: _Codes = field(default_factory=_Codes)
    rule: _Codes = field(default_factory=_Codes)

    def i(self, name: str) -> list[int]:
        return self.ints.setdefault(name, [])

    def f(self, name: str) -> list[float]:
        return self.floats.setdefault(name, [])

    def policy(self, p: Policy) -> int:
        """The id of policy ``p`` (kind PYTHON_POLICY if it has no compiled form)."""
        key = id(p)
        if key in self.policy_ids:
            return self.policy_ids[key]
        row = [0] * 8
        kind = kn.PYTHON_POLICY
        if type(p) is C45:
            kind = kn.C45
            t = p.tree_
            base = len(self.i("tr_feat"))
            self.i("tr_feat").extend(t.feature.tolist())
            self.i("tr_kind").extend(t.kind.tolist())
            self.i("tr_first").extend((t.first_child + base).tolist())
            self.f("tr_lo").extend(t.lo.tolist())
            self.f("tr_hi").extend(t.hi.tolist())
            for r in p.leaf_cumulative():  # as C45.choose draws (its sampling rule included)
                self.i("tr_cum").append(len(self.f("cum")))
                self.f("cum").extend(r.tolist())
            row[:3] = [base, p.classes_.size, self._classes(p.classes_)]
        elif type(p) is KNN:
            kind = kn.KNN
            dom = len(self.i("kd_kind"))
            for c in p.columns_:
                d = c.domain
                self.i("kd_kind").append(_KIND[d.kind])
                low, high = float(d.low or 0.0), float(d.high or 1.0)
                self.f("kd_low").append(low)
                self.f("kd_width").append(high - low)
                self.f("kd_period").append(float(d.period or 1.0))
            row = [len(self.f("kx")), p.X_.shape[0], int(p.k), self._classes(p.classes_)]
            row += [p.classes_.size, dom, len(self.i("ky")), int(p.sampling == "majority")]
            self.f("kx").extend(p.X_.ravel().tolist())
            self.i("ky").extend(p.y_.tolist())
        elif type(p) is HandCoded:
            script = p.script
            if script.mix is not None:
                kind = kn.MIX
                row[:2] = [len(self.f("cum")), script.cumulative.size]
                self.f("cum").extend(script.cumulative.tolist())
            elif script.compiled is not None:
                kind = kn.RULE
                row[:2] = [self.rule(script.compiled), script.draft.index(p.state)]
        self.i("pol_kind").append(kind)
        self.pol.append(row)
        self.policy_ids[key] = len(self.pol) - 1
        return len(self.pol) - 1

    def _classes(self, classes: Any) -> int:
        at = len(self.i("classes"))
        self.i("classes").extend(np.asarray(classes).tolist())
        return at

    def args(self, values: list[int]) -> tuple[int, int]:
        at = len(self.i("args"))
        self.i("args").extend(int(v) for v in values)
        return at, len(values)

    def column(self, node: Node, j: int, flag_ids: dict[str, int]) -> bool:
        """Add feature column ``j`` of ``node``; False if Python must compute it."""
        g = node.features[j]
        src, code, args, domain = kn.PYTHON, 0, [], Domain.boolean()
        if g.builtin is not None:
            src = _BUILTIN[g.builtin]
            code = flag_ids.get(g.flag or "", 0)
        elif g.spec is not None:
            domain = g.spec.domain
            c = g.spec.compiled
            if c is not None and self.has_state:
                src, code = kn.WORLD, self.features(c.fn)
                args = arguments(c, self.world, g.args)
        aoff, an = self.args(args)
        for name, v in (("col_src", src), ("col_code", code), ("col_aoff", aoff), ("col_an", an)):
            self.i(name).append(v)
        self.i("col_kind").append(_KIND[domain.kind])
        self.i("col_nv").append(domain.n_values)
        self.f("col_period").append(float(domain.period or 0.0))
        return src != kn.PYTHON

    def leaf(self, lf: Leaf) -> bool:
        """Add a leaf; False if Python must perform it."""
        c = lf.behavior.compiled
        hooks = lf.behavior.has_hooks
        tcode = -1
        ok = c is not None and self.has_state and not (hooks and c.start is None and c.stop is None)
        if c is not None and ok and c.target is not None:
            name = c.target(self.world, lf.args)
            if name is not None:
                fn = self.world.compiled_targets().get(name)
                ok = fn is not None
                tcode = self.target(fn) if fn is not None else -1
        args: list[int] = []
        codes = [-1, -1, -1]
        if c is not None and ok:
            args = arguments(c, self.world, lf.args)
            codes = [self.behave(h) if h is not None else -1 for h in (c.step, c.start, c.stop)]
        aoff, an = self.args(args)
        for name, v in zip(("leaf_step", "leaf_start", "leaf_stop"), codes, strict=True):
            self.i(name).append(v)
        self.i("leaf_oneshot").append(int(lf.behavior.one_shot))
        self.i("leaf_aoff").append(aoff)
        self.i("leaf_an").append(an)
        self.i("leaf_target").append(tcode)
        return ok


def _canonical(b: _Builder, program: Program) -> None:
    """Number the world's forms in vocabulary order and the rules by name, whatever the program
    uses: programs over one world then share one generated kernel module (one compilation)."""
    vocab = b.world.vocabulary()
    for spec in vocab.features.values():
        if spec.compiled is not None:
            b.features(spec.compiled.fn)
    for beh in vocab.behaviors.values():
        c = beh.compiled
        for hook in () if c is None else (c.step, c.start, c.stop):
            if hook is not None:
                b.behave(hook)
    targets = b.world.compiled_targets()
    for name in sorted(targets):
        b.target(targets[name])
    rules = {
        id(r): r
        for n in program.nodes
        for p in n.classifiers
        if type(p) is HandCoded and (r := p.script.compiled) is not None
    }
    for r in sorted(rules.values(), key=lambda r: (r.__module__, r.__qualname__)):
        b.rule(r)


def pack(program: Program, world: World) -> Packed:
    """Lay ``program`` out for the compiled step of ``world`` (see the module docstring)."""
    b = _Builder(world, world.compiled_state() is not None)
    nodes = program.nodes
    _canonical(b, program)
    names = sorted({f for n in nodes for f in n.flags})
    flag_ids = {f: i for i, f in enumerate(names)}
    flag_slot = np.full((len(nodes), max(1, len(names))), -1, dtype=np.int64)
    py_cols: list[list[int]] = []
    py_pols: list[list[tuple[int, Policy]]] = []
    compiled = 0
    for node in nodes:
        for slot, f in enumerate(node.flags):
            flag_slot[node.index, flag_ids[f]] = slot
        flag_of = np.cumsum(node.kinds == kn.FLAG) - 1
        b.i("node_depth").append(node.depth)
        b.i("node_start").append(node.start)
        b.i("node_soff").append(len(b.i("st_kind")))
        b.i("node_foff").append(len(b.i("col_src")))
        b.i("node_nfeat").append(len(node.features))
        cols = [j for j in range(len(node.features)) if not b.column(node, j, flag_ids)]
        pols: list[tuple[int, Policy]] = []
        for s, kind in enumerate(node.kinds.tolist()):
            p = node.classifiers[s]
            pid = -1 if p is None else b.policy(p)
            if p is not None and b.i("pol_kind")[pid] == kn.PYTHON_POLICY:
                pols.append((s, p))
            b.i("st_kind").append(kind)
            b.i("st_child").append(node.children.get(s, -1))
            b.i("st_leaf").append(node.leaves.get(s, -1))
            b.i("st_flag").append(int(flag_of[s]) if kind == kn.FLAG else -1)
            b.i("st_policy").append(pid)
        b.i("node_python").append((1 if cols else 0) | (2 if pols else 0))
        py_cols.append(cols)
        py_pols.append(pols)
        compiled += not (cols or pols)
    py_leaves = [i for i, lf in enumerate(program.leaves) if not b.leaf(lf)]
    arrays: dict[str, Any] = {"flag_slot": flag_slot}
    arrays["pol"] = np.array(b.pol, dtype=np.int64).reshape(-1, 8)
    for name in kn.Tables._fields:
        if name not in arrays:
            floats = name in kn.TABLE_FLOATS
            values = b.floats.get(name, []) if floats else b.ints.get(name, [])
            arrays[name] = np.array(values, dtype=np.float64 if floats else np.int64)
    forms = Forms(
        tuple(b.features.items),
        tuple(b.behave.items),
        tuple(b.target.items),
        tuple(b.rule.items),
        shape_of(world.compiled_state()),
    )
    block = kn.Block([(name, arrays[name]) for name in kn.Tables._fields])
    return Packed(block, forms, py_cols, py_pols, py_leaves, compiled)


__all__ = ["Packed", "pack"]

"""Laying a compiled program out as the arrays the compiled step reads (:class:`Tables`).

Each node, state, feature column, policy and leaf of the :class:`~hitab.runtime.program.Program`
becomes rows of flat arrays (:class:`hitab.runtime.kernels.Tables`). What has a compiled form
gets a code into the generated kernel module's dispatchers (:class:`~hitab.runtime.codegen.Forms`);
what has none is marked for Python: feature columns and policies make their node a Python node
(completed by numpy inside the same step), basic behaviors without a compiled form are performed
by numpy after the step's compiled hooks.

A policy has a compiled form when its exact type has one registered
(:mod:`hitab.runtime.forms`): its layout's integers and floats are appended to two pools, and
its row of the policy table holds its kernel's code and its slices of the pools. Nothing here
knows one kind of policy from another.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hitab.model.compiled import arguments
from hitab.model.features import Domain
from hitab.model.world import World
from hitab.runtime import kernels as kn
from hitab.runtime.codegen import Forms, shape_of
from hitab.runtime.forms import Call, Layout, layout_of, policy_forms
from hitab.runtime.program import Leaf, Node, Policy, Program

_KIND = kn.DOMAIN_KINDS
_BUILTIN = {"counter": kn.COUNTER, "child-counter": kn.CHILD_COUNTER, "flag": kn.CHILD_FLAG}


def _plain(fn: Callable[..., Any]) -> Callable[..., Any]:
    """A kernel's plain function (Numba's dispatcher keeps it as ``py_func``)."""
    out: Callable[..., Any] = getattr(fn, "py_func", fn)
    return out


def _name(fn: Callable[..., Any]) -> tuple[str, str]:
    plain = _plain(fn)
    return plain.__module__, plain.__qualname__


class _Codes:
    """Functions numbered in order of first use (a kernel and its compiled form are one)."""

    def __init__(self) -> None:
        self.items: list[Callable[..., Any]] = []

    def __call__(self, fn: Callable[..., Any]) -> int:
        fn = _plain(fn)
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
    layouts: dict[int, Layout | None] = field(default_factory=dict)
    scratch: int = 0
    features: _Codes = field(default_factory=_Codes)
    behave: _Codes = field(default_factory=_Codes)
    target: _Codes = field(default_factory=_Codes)
    kernels: _Codes = field(default_factory=_Codes)
    calls: list[Call] = field(default_factory=list)

    def i(self, name: str) -> list[int]:
        return self.ints.setdefault(name, [])

    def f(self, name: str) -> list[float]:
        return self.floats.setdefault(name, [])

    def layout(self, p: Policy) -> Layout | None:
        """Policy ``p`` laid out by its compiled form (None: Python decides), once."""
        key = id(p)
        if key not in self.layouts:
            self.layouts[key] = layout_of(p)
        return self.layouts[key]

    def policy(self, p: Policy) -> int:
        """The id of policy ``p`` (its kernel's code -1 if it has no compiled form)."""
        key = id(p)
        if key in self.policy_ids:
            return self.policy_ids[key]
        ints, floats = self.i("pol_ints"), self.f("pol_floats")
        i0, f0, code = len(ints), len(floats), -1
        lay = self.layout(p)
        if lay is not None:
            code = self.choose(lay.kernel, lay.call)
            ints.extend(int(v) for v in lay.ints)
            floats.extend(float(v) for v in lay.floats)
            self.scratch = max(self.scratch, int(lay.scratch))
        self.pol.append([code, i0, len(ints), f0, len(floats)])
        self.policy_ids[key] = len(self.pol) - 1
        return len(self.pol) - 1

    def choose(self, kernel: Callable[..., Any], call: Call) -> int:
        """The code of a policy kernel."""
        code = self.kernels(kernel)
        if code == len(self.calls):
            self.calls.append(call)
        return code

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
    """Number the world's forms in vocabulary order and the registered policy kernels by name,
    whatever the program uses, then the program's other policy kernels (hand-coded rules) by
    name: programs over one world then share one generated kernel module (one compilation)."""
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
    every = [k for form in policy_forms().values() for k in form.kernels]
    for k in sorted(every, key=_name):
        b.choose(k, Call.CHOOSE)
    own = {
        id(_plain(lay.kernel)): lay
        for n in program.nodes
        for p in n.classifiers
        if p is not None and (lay := b.layout(p)) is not None
    }
    for lay in sorted(own.values(), key=lambda lay: _name(lay.kernel)):
        b.choose(lay.kernel, lay.call)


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
            if p is not None and b.pol[pid][0] < 0:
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
    arrays["pol"] = np.array(b.pol, dtype=np.int64).reshape(-1, 5)
    arrays["pol_scratch"] = np.array([b.scratch], dtype=np.int64)
    for name in kn.Tables._fields:
        if name not in arrays:
            floats = name in kn.TABLE_FLOATS
            values = b.floats.get(name, []) if floats else b.ints.get(name, [])
            arrays[name] = np.array(values, dtype=np.float64 if floats else np.int64)
    forms = Forms(
        tuple(b.features.items),
        tuple(b.behave.items),
        tuple(b.target.items),
        tuple(zip(b.kernels.items, b.calls, strict=True)),
        shape_of(world.compiled_state()),
    )
    block = kn.Block([(name, arrays[name]) for name in kn.Tables._fields])
    return Packed(block, forms, py_cols, py_pols, py_leaves, compiled)


__all__ = ["Packed", "pack"]

"""Compiled building blocks of the compiled step, shared by every world: the program's tables,
the runtime's arrays, the domain rule, and numpy's own arctan2.

Written by hand for Numba (:func:`hitab.runtime.jit.kernel`): each function redoes, one value
at a time, exactly the arithmetic of its numpy counterpart, so that both backends give the same
bits: :func:`contains` is :meth:`~hitab.model.features.Domain.contains`, :func:`normalise`
:meth:`~hitab.model.features.Domain.normalise`, :func:`clip` ``np.clip`` (tests check each pair
on the same inputs). The policies' kernels are their compiled forms
(:mod:`hitab.runtime.forms`, the built-in ones in :mod:`hitab.runtime.builtin_forms`).

:func:`arctan2` calls numpy's own arctan2 loop instead of libm's: numpy's (vectorised with
AVX-512 where the processor has it) differs from libm's in the last bit for some inputs, and a
bearing one bit off can turn an agent a step earlier. The loop is found through the public
``PyUFuncObject`` layout (``functions``, ``types``) and registered with LLVM under a symbol name,
so compiled code that calls it can still be cached (an address baked into machine code would
not survive the process).

:func:`borrow` is a Numba intrinsic written here because Numba has no public way to say that an
array is only borrowed. Numba counts references to every array it handles, with an atomic
increment and decrement each time an array is passed to a function that is not inlined or taken
out of a tuple; the step passes its tables, state and the world's arrays, about eighty arrays,
to each of its helpers and each world kernel, and that counting was a quarter of an exp1 step
(``perf``). The step's entry (:func:`hitab.runtime.step.run`) therefore borrows every array it
is given: the same array with a null meminfo, which Numba does not count, and neither are the
views taken of it. This is safe because a borrowed array never outlives the call: the caller
(Python) holds the arrays while the kernel runs, and compiled code has nowhere to keep one.
Arrays a kernel allocates are counted as usual.
"""

from __future__ import annotations

import ctypes
from collections import namedtuple
from typing import Any

import numpy as np

from hitab.model.automaton import StateKind
from hitab.model.features import FeatureKind
from hitab.runtime.jit import kernel, on_load
from hitab.runtime.program import KIND_CODES

FLAG, INC, RESET = (
    KIND_CODES[k] for k in (StateKind.FLAG, StateKind.INCREMENT_COUNTER, StateKind.RESET_COUNTER)
)
"""State kind codes the step tests for (the program's :data:`KIND_CODES`)."""

CONTINUOUS, TOROIDAL, CATEGORICAL, BOOLEAN = 0, 1, 2, 3
"""Domain kind codes of feature columns (and of the built-in K-NN form's columns)."""
DOMAIN_KINDS = {
    FeatureKind.CONTINUOUS: CONTINUOUS,
    FeatureKind.TOROIDAL: TOROIDAL,
    FeatureKind.CATEGORICAL: CATEGORICAL,
    FeatureKind.BOOLEAN: BOOLEAN,
}
"""The code of each feature kind."""
WORLD, PYTHON, COUNTER, CHILD_COUNTER, CHILD_FLAG = 0, 1, 2, 3, 4
"""Where a feature column comes from: a compiled world feature, Python (numpy), the built-ins."""

Tables = namedtuple(
    "Tables",
    [
        # per node
        "node_depth", "node_start", "node_soff", "node_foff", "node_nfeat", "node_python",
        # per state (node_soff[k] + s)
        "st_kind", "st_child", "st_leaf", "st_flag", "st_policy",
        # per feature column (node_foff[k] + j)
        "col_src", "col_code", "col_aoff", "col_an", "col_kind", "col_nv", "col_period",
        "flag_slot", "args",
        # per policy: its kernel's code (-1: Python) and its slices of the two pools; the
        # largest scratch any policy needs (hitab.runtime.forms)
        "pol", "pol_ints", "pol_floats", "pol_scratch",
        # per leaf (basic behavior at a place): hook codes, -1 for none
        "leaf_step", "leaf_start", "leaf_stop", "leaf_oneshot", "leaf_aoff", "leaf_an",
        "leaf_target",
    ],
)  # fmt: skip
"""A compiled program as arrays (built by :mod:`hitab.runtime.compiled`)."""

State = namedtuple(
    "State",
    ["state", "counter", "flags", "leaf", "prev_leaf", "prev_copy", "act", "act_n"],
)
"""A runtime's arrays: the numpy runtime's ``state``, ``counter``, ``flags``, ``leaf`` and
``prev_leaf``, the leaves before this step's act (``prev_copy``), and each node's agents
(``act[k, :act_n[k]]``, ascending)."""

Buffers = namedtuple("Buffers", ["X", "col", "cur", "newst", "trans", "info", "order", "pos"])
"""Scratch space: the feature rows of the node being decided (``X``), one feature column
(``col``), its agents' states before and after (``cur``, ``newst``: Python writes the choices of
Python policies there), the transitions (``trans``, ``info[0]`` rows), where a bad value was
(``info[1:4]``: node, row, column), agents grouped by leaf (``order``) and target positions."""

TABLE_FLOATS = frozenset(["col_period", "pol_floats"])
"""Fields of :data:`Tables` that hold floats (the others hold int64)."""
TABLE_MATRICES = frozenset(["flag_slot", "pol"])
"""Fields of :data:`Tables` that are 2-D."""
STATE_MATRICES = frozenset(["act", "counter", "state"])
BUFFER_FLOATS = frozenset(["X", "col", "pos"])
BUFFER_MATRICES = frozenset(["X", "pos", "trans"])


class Block:
    """Arrays laid end to end in one int64 and one float64 array, with a header saying where
    each is (rows ``offset, rows, columns``), so that a kernel takes three arguments instead of
    one per array (Numba's dispatcher costs about a tenth of a microsecond per array).

    Args:
        arrays: the arrays by name, in the order the kernel's unpacking expects; ints and
            floats, 1-D or 2-D. ``views`` holds the block's copies, which both sides share.
    """

    def __init__(self, arrays: list[tuple[str, Any]]) -> None:
        sizes = {"i": 0, "f": 0}
        spots = []
        for _, a in arrays:
            kind = "f" if a.dtype.kind == "f" else "i"
            rows, cols = (a.shape[0], a.shape[1]) if a.ndim == 2 else (a.size, 1)
            spots.append((kind, sizes[kind], rows, cols))
            sizes[kind] += a.size
        self.ints = np.zeros(sizes["i"], dtype=np.int64)
        self.floats = np.zeros(sizes["f"], dtype=np.float64)
        self.header = np.array([(o, r, c) for _, o, r, c in spots], dtype=np.int64).reshape(-1, 3)
        self.views: dict[str, Any] = {}
        for (name, a), (kind, o, _, _) in zip(arrays, spots, strict=True):
            flat = (self.floats if kind == "f" else self.ints)[o : o + a.size]
            view = flat.reshape(a.shape)
            view[...] = a
            self.views[name] = view


@kernel
def _i(ints: Any, H: Any, k: int) -> Any:
    return ints[H[k, 0] : H[k, 0] + H[k, 1]]


@kernel
def _i2(ints: Any, H: Any, k: int) -> Any:
    return ints[H[k, 0] : H[k, 0] + H[k, 1] * H[k, 2]].reshape((H[k, 1], H[k, 2]))


@kernel
def _f(F: Any, H: Any, k: int) -> Any:
    return F[H[k, 0] : H[k, 0] + H[k, 1]]


@kernel
def _f2(F: Any, H: Any, k: int) -> Any:
    return F[H[k, 0] : H[k, 0] + H[k, 1] * H[k, 2]].reshape((H[k, 1], H[k, 2]))


@kernel
def tables(ints: Any, F: Any, H: Any) -> Any:
    """:data:`Tables` from its :class:`Block` (the fields in order)."""
    return Tables(
        _i(ints, H, 0),
        _i(ints, H, 1),
        _i(ints, H, 2),
        _i(ints, H, 3),
        _i(ints, H, 4),
        _i(ints, H, 5),
        _i(ints, H, 6),
        _i(ints, H, 7),
        _i(ints, H, 8),
        _i(ints, H, 9),
        _i(ints, H, 10),
        _i(ints, H, 11),
        _i(ints, H, 12),
        _i(ints, H, 13),
        _i(ints, H, 14),
        _i(ints, H, 15),
        _i(ints, H, 16),
        _f(F, H, 17),
        _i2(ints, H, 18),
        _i(ints, H, 19),
        _i2(ints, H, 20),
        _i(ints, H, 21),
        _f(F, H, 22),
        _i(ints, H, 23),
        _i(ints, H, 24),
        _i(ints, H, 25),
        _i(ints, H, 26),
        _i(ints, H, 27),
        _i(ints, H, 28),
        _i(ints, H, 29),
        _i(ints, H, 30),
    )


@kernel
def state_and_buffers(ints: Any, F: Any, H: Any, flags: Any) -> Any:
    """:data:`State` and :data:`Buffers` from their :class:`Block` and the flags."""
    state = State(
        _i2(ints, H, 0),
        _i2(ints, H, 1),
        flags,
        _i(ints, H, 2),
        _i(ints, H, 3),
        _i(ints, H, 4),
        _i2(ints, H, 5),
        _i(ints, H, 6),
    )
    buffers = Buffers(
        _f2(F, H, 7),
        _f(F, H, 8),
        _i(ints, H, 9),
        _i(ints, H, 10),
        _i2(ints, H, 11),
        _i(ints, H, 12),
        _i(ints, H, 13),
        _f2(F, H, 14),
    )
    return state, buffers


@kernel
def contains(kind: int, n_values: int, x: float) -> bool:
    """:meth:`hitab.model.features.Domain.contains` for one (wrapped) value."""
    if kind == CONTINUOUS:
        return bool(np.isfinite(x))
    if kind == TOROIDAL:
        return bool(np.isfinite(x))  # wrapped first: a finite angle is then in [0, period)
    return bool(x == np.floor(x) and x >= 0 and x < n_values)


@kernel
def normalise(period: float, x: float) -> float:
    """:meth:`hitab.model.features.Domain.normalise` of one toroidal value."""
    wrapped = np.mod(x, period)
    return 0.0 if wrapped >= period else wrapped


@kernel
def clip(x: float, lo: float, hi: float) -> float:
    """``np.clip(x, lo, hi)`` for one value, bit for bit: numpy keeps ``x`` when it equals a
    bound (so ``clip(-0.0, 0.0, 1.0)`` is ``-0.0``) and passes NaN through."""
    if x != x:
        return x
    m = x if x >= lo else lo
    return m if m <= hi else hi


def _numpy_arctan2_loop() -> int:
    """Address of numpy's float64 arctan2 inner loop (``PyUFuncObject.functions``)."""
    c = ctypes

    class UFunc(c.Structure):
        _fields_ = [  # noqa: RUF012 - ctypes reads the layout from this class attribute
            ("ob_refcnt", c.c_ssize_t), ("ob_type", c.c_void_p), ("nin", c.c_int),
            ("nout", c.c_int), ("nargs", c.c_int), ("identity", c.c_int),
            ("functions", c.POINTER(c.c_void_p)), ("data", c.POINTER(c.c_void_p)),
            ("ntypes", c.c_int), ("reserved1", c.c_int), ("name", c.c_char_p),
            ("types", c.POINTER(c.c_char)),
        ]  # fmt: skip

    uf = UFunc.from_address(id(np.arctan2))
    if (uf.nin, uf.nout, uf.name) != (2, 1, b"arctan2"):
        raise RuntimeError("numpy's arctan2 does not have the documented ufunc layout")
    d = np.dtype(np.float64).num
    for i in range(uf.ntypes):
        if [ord(uf.types[3 * i + j]) for j in range(3)] == [d, d, d]:
            address = uf.functions[i]
            if address:
                return int(address)
    raise RuntimeError("numpy's arctan2 has no float64 loop")


_ARCTAN2 = "hitab_numpy_arctan2_loop"


def _no_arctan2_loop(args: int, dims: int, steps: int) -> None:
    raise RuntimeError("numpy's arctan2 loop is called from compiled code only")


_call_arctan2: Any = _no_arctan2_loop
"""``_call_arctan2(args, dims, steps)``: the loop on three addresses (a Numba intrinsic, made
when Numba is loaded)."""


def _install_arctan2() -> list[tuple[Any, Any]]:
    import llvmlite.binding as llvm
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    llvm.add_symbol(_ARCTAN2, _numpy_arctan2_loop())

    def _loop_call(typingctx: Any, args: Any, dims: Any, steps: Any) -> Any:
        """Call the loop registered as :data:`_ARCTAN2` (numpy's calling convention)."""
        sig = types.void(types.intp, types.intp, types.intp)

        def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
            i8p = ir.IntType(8).as_pointer()
            fnty = ir.FunctionType(ir.VoidType(), [i8p] * 4)
            fn = cgutils.get_or_insert_function(builder.module, fnty, _ARCTAN2)  # type: ignore[no-untyped-call]
            builder.call(fn, [*(builder.inttoptr(v, i8p) for v in values), ir.Constant(i8p, None)])
            return context.get_dummy_value()

        return sig, codegen

    return [(_no_arctan2_loop, intrinsic(_loop_call))]


on_load(_install_arctan2)


def _borrow_identity(arr: Any) -> Any:
    return arr


borrow: Any = _borrow_identity
"""``borrow(a)``: array ``a`` without its reference count (compiled code only; see the module
docstring). A Numba intrinsic once Numba is loaded, the identity before."""


def _install_borrow() -> list[tuple[Any, Any]]:
    from numba import types
    from numba.core import cgutils
    from numba.core.imputils import impl_ret_borrowed
    from numba.extending import intrinsic

    def _borrow(typingctx: Any, arr: Any) -> Any:
        """The same array with a null meminfo and parent: Numba skips the reference counting
        of such arrays, and of every view taken of them. Any other value is returned as it is
        (a new reference, as a call's result is)."""
        if not isinstance(arr, types.Array):

            def same(context: Any, builder: Any, signature: Any, values: Any) -> Any:
                ty = signature.return_type
                return impl_ret_borrowed(context, builder, ty, values[0])  # type: ignore[no-untyped-call]

            return arr(arr), same

        def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
            out = context.make_array(signature.return_type)(context, builder, value=values[0])
            out.meminfo = cgutils.get_null_value(out.meminfo.type)  # type: ignore[no-untyped-call]
            out.parent = cgutils.get_null_value(out.parent.type)  # type: ignore[no-untyped-call]
            return out._getvalue()

        return arr(arr), codegen

    return [(_borrow_identity, intrinsic(_borrow))]


on_load(_install_borrow)


@kernel
def arctan2(y: Any, x: Any, out: Any) -> None:
    """``out[:] = np.arctan2(y, x)`` by numpy's own loop (see the module docstring).

    Args:
        y: array of shape (n,) of float64.
        x: array of shape (n,) of float64.
        out: array of shape (n,) of float64, written.
    """
    # The loop's three pointers, its length and its three strides, in one allocation.
    ptrs = np.empty(7, np.intp)
    ptrs[0], ptrs[1], ptrs[2] = y.ctypes.data, x.ctypes.data, out.ctypes.data
    ptrs[3] = out.size
    ptrs[4], ptrs[5], ptrs[6] = y.strides[0], x.strides[0], out.strides[0]
    base = ptrs.ctypes.data
    _call_arctan2(base, base + 3 * ptrs.itemsize, base + 4 * ptrs.itemsize)


@kernel
def active_lists(ti: Any, tf: Any, th: Any, si: Any, sf: Any, sh: Any, flags: Any) -> None:
    """Rebuild every node's agents from the states (after agents were restarted)."""
    T = tables(ti, tf, th)
    S = state_and_buffers(si, sf, sh, flags)[0]
    state, act, act_n, st_child, node_soff = S.state, S.act, S.act_n, T.st_child, T.node_soff
    n = state.shape[1]
    act_n[:] = 0
    act_n[0] = n
    for a in range(n):
        act[0, a] = a
    for k in range(act_n.size):
        soff = node_soff[k]
        for r in range(act_n[k]):
            a = act[k, r]
            c = st_child[soff + state[k, a]]
            if c >= 0:
                act[c, act_n[c]] = a
                act_n[c] += 1


@kernel
def stacks(ti: Any, tf: Any, th: Any, si: Any, sf: Any, sh: Any, flags: Any, out: Any) -> None:
    """``out[a, depth]``: agent ``a``'s state at each depth (``out`` filled with -1 first)."""
    T = tables(ti, tf, th)
    S = state_and_buffers(si, sf, sh, flags)[0]
    state, act, act_n, node_depth = S.state, S.act, S.act_n, T.node_depth
    for k in range(act_n.size):
        d = node_depth[k]
        for r in range(act_n[k]):
            a = act[k, r]
            out[a, d] = state[k, a]


__all__ = [
    "DOMAIN_KINDS",
    "Block",
    "Buffers",
    "State",
    "Tables",
    "active_lists",
    "arctan2",
    "clip",
    "contains",
    "normalise",
    "stacks",
    "state_and_buffers",
    "tables",
]

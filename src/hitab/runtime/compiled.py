"""The compiled backend of the vectorised runtime: one kernel call per runtime and step.

:class:`CompiledEngine` runs a :class:`~hitab.runtime.vectorised.VectorisedRuntime` whose
``backend`` is ``"numba"``. It lays the program out as arrays (:func:`hitab.runtime.tables.pack`),
shares the runtime's own state arrays (so ``child_flag``, counters and hooks read the same
values) and calls the generated kernel module's :func:`~hitab.runtime.step.run` once per step.
Where a node has a part without a compiled form, the kernel stops there and this module
completes the node with numpy (its Python feature columns, then its Python policies' choices),
and the kernel goes on. Leaves without compiled forms are performed with numpy, phase by phase
with the compiled ones (:meth:`CompiledEngine.act`): every agent's old behavior is stopped
before its new one is started and stepped, whichever of them is compiled, as the reference
interpreter does. A program with nothing compiled is left to the numpy backend altogether.

The tables are rebuilt when the program changes (:attr:`Program.version`: a training session's
new classifiers, hand-coded rules installed), and are built at the first step rather than at
construction, because a hierarchy registers its commands after building each level's runtime.
The kernels are loaded (or compiled) at that point too: in a thread while numpy takes the steps,
or at once (:func:`hitab.runtime.backend.compile_mode`).
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

import numpy as np

from hitab.errors import HitabError
from hitab.model.features import FloatArray, IntArray
from hitab.runtime import kernels as kn
from hitab.runtime import step
from hitab.runtime.backend import compile_mode
from hitab.runtime.codegen import flatten, kernel_module
from hitab.runtime.tables import Packed, pack

if TYPE_CHECKING:
    from hitab.runtime.vectorised import VectorisedRuntime


class CompiledEngine:
    """The compiled step of one vectorised runtime (see the module docstring).

    Args:
        runtime: the runtime; its state arrays are used in place.
    """

    def __init__(self, runtime: VectorisedRuntime) -> None:
        self.runtime = runtime
        self.width = 0
        self._allocate(max((len(node.features) for node in runtime.program.nodes), default=1), None)
        self.no_force = np.full(runtime.n_agents, -1, dtype=np.int64)
        self.packed: Packed | None = None
        self.plain: tuple[Any, Any, Any, Any, Any, Any, Any] = (None,) * 7
        self.kernel: Any = None
        self._preparing: _Preparation | None = None
        self.version = -1
        self.active = False
        """Whether the compiled step runs (some node or leaf is compiled); else numpy does."""

    def _allocate(self, width: int, old: Any) -> None:
        """The block of the runtime's arrays and the buffers, for nodes of up to ``width``
        features (again when a new root selects more: ``old``, the state so far, is carried
        over)."""
        rt = self.runtime
        n, n_nodes, depth = rt.n_agents, len(rt.program.nodes), rt.program.depth
        self.width = width = max(width, 1)
        if old is not None:  # a reallocation: keep every node's agents
            act, act_n, prev_copy = old.act, old.act_n, old.prev_copy
        else:
            act = np.zeros((n_nodes, n), dtype=np.int64)
            act[0] = np.arange(n)
            act_n = np.zeros(n_nodes, dtype=np.int64)
            act_n[0] = n
            prev_copy = rt.prev_leaf.copy()
        state = [
            ("state", rt.state), ("counter", rt.counter), ("leaf", rt.leaf),
            ("prev_leaf", rt.prev_leaf), ("prev_copy", prev_copy), ("act", act),
            ("act_n", act_n),
        ]  # fmt: skip
        buffers = [
            ("X", np.zeros((n, width))), ("col", np.zeros(n)),
            ("cur", np.zeros(n, dtype=np.int64)), ("newst", np.zeros(n, dtype=np.int64)),
            ("trans", np.zeros((n * depth, 4), dtype=np.int64)),
            ("info", np.zeros(4, dtype=np.int64)), ("order", np.zeros(n, dtype=np.int64)),
            ("pos", np.zeros((n, 2))),
        ]  # fmt: skip
        self.block = block = kn.Block(state + buffers)
        v = block.views
        # The runtime's own arrays become the block's: both backends read and write the same.
        rt.state, rt.counter = v["state"], v["counter"]
        rt.leaf, rt.prev_leaf = v["leaf"], v["prev_leaf"]
        self.S = kn.State(*(rt.flags if f == "flags" else v[f] for f in kn.State._fields))
        self.B = kn.Buffers(*(v[f] for f in kn.Buffers._fields))
        self.args = (block.ints, block.floats, block.header, rt.flags)

    def _pack(self) -> None:
        rt = self.runtime
        width = max(len(node.features) for node in rt.program.nodes)
        if width > self.width:  # replace_root selected more features than any node had
            self._allocate(width, self.S)
        self.packed = packed = pack(rt.program, rt.world)
        self.version = rt.program.version
        t = packed.tables
        self.plain = (t.ints, t.floats, t.header, *self.args)
        leaves = len(rt.program.leaves)
        if packed.compiled_nodes > 0 or len(packed.python_leaves) < leaves:
            self._preparing = _Preparation(packed.forms, self._signature(packed), compile_mode())
        else:
            self._preparing = None
            self._switch(None)

    def _signature(self, packed: Packed) -> tuple[Any, ...]:
        """The types :func:`step.run` is called with (a runtime's never change)."""
        import numba

        rt = self.runtime
        u = np.zeros((rt.n_agents, rt.program.depth))
        w = flatten(rt.world.compiled_state(), packed.forms.state)
        values = (*self.plain, u, self.no_force, w, 0, True, True)
        return tuple(numba.typeof(v) for v in values)  # type: ignore[no-untyped-call]

    def _switch(self, kernel: Any) -> None:
        """Run compiled from now on (``kernel``: the kernel module), or numpy (None)."""
        was, self.kernel = self.active, kernel
        self.active = kernel is not None
        if self.active and not was:
            # The numpy backend may have run so far: take its agents from the states.
            kn.active_lists(*self.plain)
        elif was and not self.active:
            self.runtime._rebuild_active()

    def wait(self) -> None:
        """Block until the kernels being prepared are ready (see :func:`compile_mode`)."""
        if self.version != self.runtime.program.version:
            self._pack()
        if self._preparing is not None:
            self._switch(self._preparing.result(block=True))
            self._preparing = None

    def decide(self, u: FloatArray, forced: IntArray | None) -> IntArray | None:
        """Decide and perform the compiled leaves; None when the numpy backend is to step
        (nothing compiled, or the kernels still being prepared in the background).

        Returns:
            the transitions, rows ``(agent, depth, from, to)``.
        """
        rt = self.runtime
        if self.version != rt.program.version:
            self._pack()
        if self._preparing is not None:
            ready = self._preparing.result(block=False)
            if ready is None:
                if self.active:  # the program changed: numpy until the new kernels are ready
                    self._switch(None)
                return None
            self._switch(ready)
            self._preparing = None
        if not self.active:
            return None
        packed, B = self.packed, self.B
        assert packed is not None  # packed together with active
        f = self.no_force if forced is None else forced
        w = flatten(rt.world.compiled_state(), packed.forms.state)
        run, entry, (ti, tf, th, si, sf, sh, flags) = self.kernel.run, 0, self.plain
        acts = not packed.python_leaves  # else act() interleaves the hooks with Python's
        while True:
            r = run(ti, tf, th, si, sf, sh, flags, u, f, w, entry, rt.keep_transitions, acts)
            if r == step.DONE:
                break
            if r == step.BAD_VALUE:
                raise self._bad_value()
            self._python_node(r, u)
            entry = r + 1
        if rt._child_flags:
            rt._child_flags.clear()
        fired = int(B.info[0])
        if not fired:  # none fired, or none recorded (keep_transitions off)
            return _NO_TRANSITIONS
        out: IntArray = B.trans[:fired].copy()
        return out

    def _python_node(self, k: int, u: FloatArray) -> None:
        """Complete node ``k`` with numpy: its Python columns, then its Python policies."""
        rt, packed, B = self.runtime, self.packed, self.B
        assert packed is not None
        node = rt.program.nodes[k]
        cnt = int(self.S.act_n[k])
        idx = self.S.act[k, :cnt]
        cur = B.cur[:cnt]
        for j in packed.python_columns[k]:
            f = node.features[j]
            values = f.evaluate(rt.world, idx)
            f.check(values, node, idx, cur)
            B.X[:cnt, j] = values
        nf = len(node.features)
        for s, policy in packed.python_policies[k]:
            rows = (cur == s).nonzero()[0]
            if rows.size:
                X = B.X[rows, :nf]
                B.newst[rows] = policy.choose(X, u[idx[rows], node.depth])

    def _bad_value(self) -> HitabError:
        k, r, j = (int(v) for v in self.B.info[1:4])
        node = self.runtime.program.nodes[k]
        agent, state = int(self.S.act[k, r]), int(self.B.cur[r])
        return node.features[j].error(node, agent, state, float(self.B.X[r, j]))

    def act(self) -> None:
        """Perform the leaves, when some have no compiled form (else the kernel did).

        Phase by phase: the kernel's ``stop`` hooks, then Python's, then both ``start``, then
        both ``step`` (:func:`hitab.runtime.step.act`). Behaviors write only their own agents'
        rows, so within a phase the order of leaves does not matter; across phases it does (a
        ``stop`` may undo what the next behavior's ``start`` or ``step`` does).
        """
        packed = self.packed
        if packed is None or not packed.python_leaves:
            return
        rt = self.runtime
        world, kernel_act, leaves = rt.world, self.kernel.act, rt.program.leaves
        hooks: list[tuple[Any, IntArray, IntArray, IntArray, tuple[str, ...]]] = []
        for phase in (step.STOP, step.START, step.STEP):
            # Asked anew at each phase: a Python hook may replace a world's array.
            w = flatten(world.compiled_state(), packed.forms.state)
            kernel_act(*self.plain, w, phase)
            if phase == step.STOP:  # the kernel has saved the leaves before this step
                leaf, prev = self.S.leaf, self.S.prev_copy
                moved = leaf != prev
                for lid in packed.python_leaves:
                    lf = leaves[lid]
                    here = leaf == lid
                    entered = (moved & here).nonzero()[0]
                    stepping = entered if lf.behavior.one_shot else here.nonzero()[0]
                    left = (moved & (prev == lid)).nonzero()[0]
                    hooks.append((lf.behavior, left, entered, stepping, lf.args))
            for b, left, entered, stepping, args in hooks:
                idx = (left, entered, stepping)[phase]
                if idx.size:
                    (b.stop, b.start, b.step)[phase](world, idx, args)

    def stacks(self) -> IntArray:
        """Every agent's state per depth, -1 padded (see :meth:`Runtime.stacks`)."""
        rt = self.runtime
        out = np.full((rt.n_agents, rt.program.depth), -1, dtype=np.int64)
        if self.packed is not None:
            kn.stacks(*self.plain, out)
            return out
        for node in rt.program.nodes:  # not stepped yet: the root's agents only
            cnt = int(self.S.act_n[node.index])
            idx = self.S.act[node.index, :cnt]
            out[idx, node.depth] = rt.state[node.index][idx]
        return out

    def restarted(self) -> None:
        """Agents' states were reset outside a step: rebuild every node's agents."""
        if self.packed is not None:
            kn.active_lists(*self.plain)


class _Preparation:
    """The kernel module of a set of forms, loaded or compiled for one signature: at once
    (``mode == "wait"``) or in a thread while numpy steps (``"background"``)."""

    def __init__(self, forms: Any, signature: tuple[Any, ...], mode: str) -> None:
        self.forms, self.signature = forms, signature
        self._module: Any = None
        self._error: BaseException | None = None
        self._thread: threading.Thread | None = None
        if mode == "wait" or forms in _READY:
            self._prepare()
        else:
            self._thread = threading.Thread(target=self._prepare, daemon=True)
            self._thread.start()

    def _prepare(self) -> None:
        try:
            with _LOCK:  # one preparation at a time: the levels of a hierarchy share forms
                module = kernel_module(self.forms)  # loads Numba (hitab.runtime.jit)
                from numba import types

                module.run.compile(self.signature)  # loads the machine code if it is cached
                # What switching over and records call, compiled here too.
                active: Any = kn.active_lists
                stacks: Any = kn.stacks
                active.compile(self.signature[:7])
                stacks.compile((*self.signature[:7], types.int64[:, ::1]))  # out's type
                # The phases of the hooks, for programs with leaves Python performs.
                module.act.compile((*self.signature[:7], self.signature[9], self.signature[10]))
            _READY.add(self.forms)
            self._module = module
        except BaseException as e:  # re-raised in the stepping thread
            self._error = e

    def result(self, block: bool) -> Any:
        """The kernel module, or None if it is not ready yet (``block``: wait for it)."""
        if self._thread is not None and (block or not self._thread.is_alive()):
            self._thread.join()
            self._thread = None
        if self._thread is not None:
            return None
        if self._error is not None:
            raise self._error
        return self._module


_NO_TRANSITIONS = np.zeros((0, 4), dtype=np.int64)
_NO_TRANSITIONS.flags.writeable = False
"""What :meth:`CompiledEngine.decide` returns when no transition is recorded (shared)."""
_READY: set[Any] = set()
"""Forms whose kernel module this process has loaded (later runtimes need not wait)."""
_LOCK = threading.Lock()


__all__ = ["CompiledEngine"]

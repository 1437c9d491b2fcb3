"""Hook logs for the runtime tests: the basic behaviors' hooks in the order a runtime calls them.

:func:`logged_vocabulary` wraps some behaviors of a vocabulary in :class:`Logged`, which runs
in plain Python (no compiled form) and appends, for every agent of every call, the step, the
hook, the behavior, its arguments and the agent's own rows of the world's per-agent arrays as
they stand at the call. The other behaviors keep their compiled forms: their hooks are not in
the log, but what they wrote to the agent's rows before a logged hook runs is. Comparing the
logs of the reference interpreter and the vectorised backends, per step and agent and in order,
therefore checks the order of every hook that touches an agent, compiled or not (line 930 of
the dissertation: stop the old state's behavior, then start the new one's).

:class:`Line` is a world whose hooks write their own order into the agent's ``x`` (each hook
appends a digit), in plain Python or compiled (the kernels below), so one step's order can be
read off a number.
"""

from __future__ import annotations

import importlib.util
import sys
import weakref
from collections import namedtuple
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from hitab.domains import all_domains, register, unregister
from hitab.domains.spec import DomainSpec
from hitab.model.automaton import Vocabulary
from hitab.model.behaviors import BasicBehavior, FunctionBehavior
from hitab.model.compiled import CompiledBehavior, CompiledFeature
from hitab.model.features import Domain, FeatureSpec, FloatArray, IntArray
from hitab.model.world import World
from hitab.runtime.jit import kernel

Entry = tuple[str, str, tuple[str, ...], tuple[bytes, ...]]
"""One hook call for one agent: hook, behavior, arguments, the agent's rows at the call."""
Log = dict[tuple[int, int], list[Entry]]
"""Entries by (world time, agent), in call order."""

_LOGS: weakref.WeakKeyDictionary[World, tuple[Log, tuple[str, ...]]] = weakref.WeakKeyDictionary()


def per_agent_fields(factory: Callable[[int, int], World]) -> tuple[str, ...]:
    """Names of the public arrays of a world with one row per agent (in worlds of 5 and 6
    agents, so an array that happens to be as long as the team is not taken for one). Private
    ones are left out: they are caches (foraging keeps what each agent saw at its last feature
    evaluation), which depend on how a runtime batches its agents."""

    def rows(n: int) -> set[str]:
        w = factory(n, 0)
        return {
            k
            for k, v in vars(w).items()
            if not k.startswith("_")
            and isinstance(v, np.ndarray)
            and v.ndim >= 1
            and v.shape[0] == w.n_agents
        }

    return tuple(sorted(rows(5) & rows(6)))


def attach(world: World, fields: Iterable[str]) -> Log:
    """Start logging the hooks :class:`Logged` behaviors run on ``world``; the log."""
    log: Log = {}
    _LOGS[world] = (log, tuple(fields))
    return log


class Logged(BasicBehavior):
    """``inner`` in plain Python, logging every call of its hooks (see the module docstring)."""

    def __init__(self, inner: BasicBehavior) -> None:
        self.name, self.params, self.one_shot = inner.name, inner.params, inner.one_shot
        self.doc = inner.doc
        self.compiled = None
        self._inner = inner

    @property
    def has_hooks(self) -> bool:
        return True  # every runtime then calls start and stop, which the log records

    def _log(self, hook: str, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        got = _LOGS.get(world)
        if got is None:
            return
        log, fields = got
        arrays = [np.asarray(getattr(world, f)) for f in fields]
        for a in np.asarray(idx).tolist():
            rows = tuple(arr[a].tobytes() for arr in arrays)
            log.setdefault((world.t, a), []).append((hook, self.name, args, rows))

    def start(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        self._log("start", world, idx, args)
        self._inner.start(world, idx, args)

    def step(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        self._log("step", world, idx, args)
        self._inner.step(world, idx, args)

    def stop(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        self._log("stop", world, idx, args)
        self._inner.stop(world, idx, args)


def logged_vocabulary(vocabulary: Vocabulary, python: Callable[[str], bool]) -> Vocabulary:
    """``vocabulary`` with the behaviors ``python(name)`` picks logged in plain Python."""
    behaviors = [Logged(b) if python(b.name) else b for b in vocabulary.behaviors.values()]
    return Vocabulary.build(vocabulary.features.values(), behaviors, vocabulary.targets.values())


def first_difference(want: Log, got: Log) -> str | None:
    """Where two logs first differ (by time, then agent), or None if they are equal."""
    for key in sorted(set(want) | set(got)):
        a, b = want.get(key, []), got.get(key, [])
        if a != b:
            short = [(h, n, args) for h, n, args, _ in a]
            other = [(h, n, args) for h, n, args, _ in b]
            return f"step {key[0]}, agent {key[1]}: expected {short}, got {other}" + (
                " (same calls, the agent's rows differ at a call)" if short == other else ""
            )
    return None


def plugin_domain() -> DomainSpec:
    """The plug-in test domain (``tests/domains/plugin``), which an installed package would
    register through its entry point (``tests/domains/test_registry.py`` checks that)."""
    path = Path(__file__).parents[1] / "domains" / "plugin" / "tinyworld" / "__init__.py"
    module = sys.modules.get("tinyworld")
    if module is None:
        found = importlib.util.spec_from_file_location("tinyworld", path)
        if found is None or found.loader is None:
            raise ImportError(f"cannot import the plug-in test domain from {path}")
        module = importlib.util.module_from_spec(found)
        sys.modules["tinyworld"] = module
        found.loader.exec_module(module)
    spec: DomainSpec = module.DOMAIN
    return spec


def every_domain() -> dict[str, DomainSpec]:
    """Every registered domain, the plug-in test domain's too (registered as its entry point
    would register it, for the time of the lookup)."""
    plugin = plugin_domain()
    register(plugin)
    try:
        return all_domains()
    finally:
        unregister(plugin.name)


# -- a world whose hooks write their order into its state ---------------------------------------

LineState = namedtuple("LineState", ["x"])
""":class:`Line`'s arrays for its compiled forms."""

DIGITS = {("c", "start"): 1, ("c", "step"): 2, ("c", "stop"): 3}
DIGITS |= {("a", "start"): 4, ("a", "step"): 5, ("a", "stop"): 6}
"""The digit each hook of behaviors ``a`` and ``c`` appends to the agent's ``x``."""


class Line(World):
    """Agents with one number each, ``x``, which their behaviors' hooks write."""

    name: ClassVar[str] = "hook-line"
    n_uniforms: ClassVar[int] = 0

    def __init__(self, n_agents: int, seed: int | None = 0) -> None:
        super().__init__(n_agents, seed)
        self.x = np.zeros(self.n_agents)

    def compiled_state(self) -> tuple[Any, ...]:
        return LineState(self.x)

    def advance(self) -> None:
        self.t += 1

    def snapshot(self) -> dict[str, Any]:
        return {"t": self.t, "x": self.x.tolist()}

    def scene(self) -> dict[str, Any]:
        n = self.n_agents
        return {
            "t": self.t,
            "bounds": [0.0, -1.0, 1.0, 1.0],
            "agents": {"x": [0.0] * n, "y": [0.0] * n, "heading": [0.0] * n},
            "objects": [],
            "targets": {},
        }

    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        raise ValueError(f"the line has no target {target!r}")


def _x(world: World, idx: IntArray, args: tuple[str, ...]) -> FloatArray:
    if not isinstance(world, Line):
        raise TypeError("x outside the line")
    out: FloatArray = world.x[idx].copy()
    return out


@kernel
def x_kernel(w: Any, idx: Any, args: Any, out: Any) -> None:
    """Compiled ``x``."""
    for r in range(idx.size):
        out[r] = w.x[idx[r]]


def _append(digit: int) -> Callable[[World, IntArray, tuple[str, ...]], None]:
    def fn(world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        if not isinstance(world, Line):
            raise TypeError("a line behavior outside the line")
        world.x[idx] = world.x[idx] * 10 + digit

    return fn


@kernel
def _append_kernel(w: Any, idx: Any, digit: int) -> None:
    for r in range(idx.size):
        w.x[idx[r]] = w.x[idx[r]] * 10 + digit


# A behavior's compiled hooks share its args: its three digits, start, step and stop.
@kernel
def start_kernel(w: Any, idx: Any, args: Any, pos: Any) -> None:
    _append_kernel(w, idx, args[0])


@kernel
def step_kernel(w: Any, idx: Any, args: Any, pos: Any) -> None:
    _append_kernel(w, idx, args[1])


@kernel
def stop_kernel(w: Any, idx: Any, args: Any, pos: Any) -> None:
    _append_kernel(w, idx, args[2])


def line_behavior(name: str, compiled: bool) -> FunctionBehavior:
    """Behavior ``a`` or ``c`` of :class:`Line`, whose hooks append their digits to ``x``."""
    d = [DIGITS[(name, hook)] for hook in ("start", "step", "stop")]
    form = CompiledBehavior(
        step_kernel, start=start_kernel, stop=stop_kernel, args=lambda world, targets: d
    )
    return FunctionBehavior(
        name,
        _append(d[1]),
        start=_append(d[0]),
        stop=_append(d[2]),
        compiled=form if compiled else None,
    )


def line_vocabulary(compiled_a: bool, compiled_c: bool) -> Vocabulary:
    """The line's feature ``x`` (compiled, so the compiled step runs) and behaviors."""
    return Vocabulary.build(
        [FeatureSpec("x", Domain.continuous(0.0, 1e9), _x, compiled=CompiledFeature(x_kernel))],
        [line_behavior("a", compiled_a), line_behavior("c", compiled_c)],
        [],
    )


Line.VOCABULARY = line_vocabulary(False, False)

"""The world interface, and the conformance check every world must pass.

A world is a vectorised simulation: agents are rows of numpy arrays, and one seeded
``numpy.random.Generator`` (:attr:`World.rng`) drives everything random. A world declares its
vocabulary (features, basic behaviors, targets) as a class-level :class:`Vocabulary`, so automata
can be checked without building a world.

One timestep, as the runtime drives it:

1. :meth:`World.begin_step` draws :attr:`World.step_uniforms` (behaviors' randomness);
2. the runtime draws the transition uniforms from :attr:`World.rng`, reads features and decides
   every agent's next state, then calls behaviors' ``stop``/``start``/``step`` hooks;
3. :meth:`World.advance` steps the physics.

Subclasses implement :meth:`advance`, :meth:`snapshot`, :meth:`resolve` and :meth:`vocabulary`.
"""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from hitab.errors import DefinitionError, HitabError
from hitab.model.automaton import Vocabulary
from hitab.model.features import FeatureKind, FloatArray, IntArray
from hitab.model.refs import Ref

SUPERIOR_TARGET = "from-controller"
"""Name of the target a controller binds for its subordinates (``goto(from-controller)``)."""


class World(ABC):
    """Base class of every world.

    Args:
        n_agents: number of agents (rows).
        seed: seed of :attr:`rng`; the same seed gives the same run.
    """

    name: ClassVar[str] = ""
    """Registry name, e.g. ``"testbed"``."""
    n_uniforms: ClassVar[int] = 1
    """Columns of :attr:`step_uniforms` the world's behaviors need."""

    def __init__(self, n_agents: int, seed: int | None = 0) -> None:
        if not isinstance(n_agents, (int, np.integer)) or n_agents < 1:
            raise HitabError(f"n_agents must be a positive integer, got {n_agents!r}")
        self.n_agents = int(n_agents)
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.t = 0
        self.step_uniforms: FloatArray = np.zeros((self.n_agents, self.n_uniforms))
        self.superior_target: FloatArray = np.zeros((self.n_agents, 2))
        """Array of shape (n_agents, 2): the position each agent's controller points it to.

        Written by an agent hierarchy every step; a world that can be commanded declares the
        target :data:`SUPERIOR_TARGET` and resolves it to these rows."""

    @classmethod
    @abstractmethod
    def vocabulary(cls) -> Vocabulary:
        """The features, basic behaviors and targets this world offers."""

    def begin_step(self) -> None:
        """Draw this step's per-agent uniforms (shape (n_agents, n_uniforms))."""
        if self.n_uniforms:  # drawing none leaves the generator as it is
            self.step_uniforms = self.rng.random((self.n_agents, self.n_uniforms))

    @abstractmethod
    def advance(self) -> None:
        """Step the physics once (after all behaviors acted). Must increment :attr:`t`."""

    @abstractmethod
    def snapshot(self) -> dict[str, Any]:
        """A JSON-able picture of the world for drawing and for comparing runs."""

    def library_name(self) -> str:
        """The key of this world's automata in the library (the registry name for worlds).

        A controller level answers ``"<world>:L<level>"``: its automata are kept apart from the
        agents' because their vocabulary differs.
        """
        return self.name

    def place(self, kind: str, index: int, x: float, y: float) -> None:
        """Move agent (``kind="agent"``) or object ``index`` to ``(x, y)``: the trainer's drag.

        Optional: the default refuses. Worlds that support it move the thing and keep
        everything else as it is.

        Raises:
            HitabError: the world cannot move that kind of thing, or the index is out of range.
        """
        raise HitabError(f"world {self.name!r} does not support moving {kind}s")

    @abstractmethod
    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        """Where ``target`` is for each agent in ``idx``: array of shape (len(idx), 2).

        Raises:
            HitabError: unknown target.
        """

    def feature(self, ref: Ref | str, idx: IntArray | None = None) -> FloatArray:
        """Evaluate a world feature by reference text, e.g. ``world.feature("distance-to(home)")``.

        Args:
            ref: the bound feature reference; its arguments must be target names.
            idx: agents, default all.

        Returns:
            array of shape (len(idx),).
        """
        ref = Ref.parse(ref)
        vocab = self.vocabulary()
        spec = vocab.features.get(ref.name)
        if spec is None:
            raise DefinitionError(f"world {self.name!r} has no feature {ref.name!r}")
        if len(ref.args) != len(spec.params):
            raise DefinitionError(
                f"feature {ref.name!r} takes {len(spec.params)} argument(s), got {len(ref.args)}"
            )
        for a in ref.args:
            if a not in vocab.targets:
                raise DefinitionError(f"world {self.name!r} has no target {a!r}")
        if idx is None:
            idx = np.arange(self.n_agents)
        return spec.domain.normalise(np.asarray(spec.fn(self, idx, ref.args), dtype=np.float64))


WorldFactory = Callable[[int, int], World]
"""``factory(n_agents, seed) -> World``."""


class WorldCheckError(Exception):
    """A world failed its conformance check."""


def _fail(world: str, msg: str) -> WorldCheckError:
    return WorldCheckError(f"world {world!r}: {msg}")


def _drive(world: World, steps: int, seed: int) -> list[dict[str, Any]]:
    """Run every behavior on random agent subsets for some steps, collecting snapshots."""
    vocab = world.vocabulary()
    targets = sorted(vocab.targets)
    choice = np.random.default_rng(seed)
    shots = []
    behaviors = sorted(vocab.behaviors.values(), key=lambda b: b.name)
    for _ in range(steps):
        world.begin_step()
        assign = choice.integers(0, len(behaviors), size=world.n_agents)
        for k, b in enumerate(behaviors):
            idx = np.flatnonzero(assign == k)
            if idx.size == 0:
                continue
            args = tuple(targets[int(choice.integers(len(targets)))] for _ in b.params)
            b.start(world, idx, args)
            b.step(world, idx, args)
            b.stop(world, idx, args)
        world.advance()
        shots.append(world.snapshot())
    return shots


def check_world(factory: WorldFactory, *, n_agents: int = 7, steps: int = 25) -> None:
    """Conformance check of a world (in the spirit of Gymnasium's ``check_env``).

    Checks: the vocabulary is well formed and not empty; a world is deterministic under its seed
    (two worlds with the same seed, driven the same way, give equal snapshots; another seed
    differs); every feature returns a finite array of shape (len(idx),) within its domain, for
    every binding of its parameters to targets, and equals the same rows evaluated alone;
    every behavior's hooks run on subsets without error; snapshots are JSON-able; ``t`` advances.

    Raises:
        WorldCheckError: the first failing check.
    """
    w1 = factory(n_agents, 11)
    name = w1.name or type(w1).__name__
    vocab = w1.vocabulary()
    if not vocab.features or not vocab.behaviors:
        raise _fail(name, "declares no features or no behaviors")
    if w1.n_agents != n_agents:
        raise _fail(name, f"n_agents is {w1.n_agents}, expected {n_agents}")
    try:
        json.dumps(w1.snapshot())
    except TypeError as e:
        raise _fail(name, f"snapshot is not JSON-able: {e}") from None
    targets = sorted(vocab.targets)
    for t in targets:
        pos = w1.resolve(t, np.arange(n_agents))
        if pos.shape != (n_agents, 2):
            raise _fail(
                name, f"target {t!r} resolves to shape {pos.shape}, expected ({n_agents}, 2)"
            )
    s1 = _drive(w1, steps, 5)
    s2 = _drive(factory(n_agents, 11), steps, 5)
    if json.dumps(s1) != json.dumps(s2):
        raise _fail(name, "two worlds with the same seed, driven the same way, differ")
    if w1.t != steps:
        raise _fail(name, f"t is {w1.t} after {steps} steps")
    s3 = _drive(factory(n_agents, 12), steps, 5)
    if json.dumps(s1) == json.dumps(s3):
        raise _fail(name, "worlds with different seeds give identical runs")
    idx = np.arange(n_agents)
    for spec in vocab.features.values():
        bindings = [()] if not spec.params else [(t,) * len(spec.params) for t in targets]
        for args in bindings:
            ref = Ref(spec.name, args)
            v = w1.feature(ref, idx)
            if v.shape != (n_agents,):
                raise _fail(name, f"feature {ref} has shape {v.shape}, expected ({n_agents},)")
            if not np.all(np.isfinite(v)):
                raise _fail(name, f"feature {ref} returned non-finite values")
            d = spec.domain
            if d.kind is FeatureKind.BOOLEAN and not np.all(np.isin(v, (0.0, 1.0))):
                raise _fail(name, f"boolean feature {ref} returned values other than 0 and 1")
            if d.kind is FeatureKind.CATEGORICAL and not np.all(
                np.isin(v, np.arange(len(d.values)))
            ):
                raise _fail(name, f"categorical feature {ref} returned a value out of range")
            if d.kind is FeatureKind.TOROIDAL and not np.all((v >= 0) & (v < (d.period or 0))):
                raise _fail(name, f"toroidal feature {ref} returned values outside [0, period)")
            single = np.array([w1.feature(ref, np.array([i]))[0] for i in idx])
            if not np.array_equal(single, v):
                raise _fail(name, f"feature {ref} differs when evaluated one agent at a time")

"""Agent hierarchies (dissertation chapter 7): controller agents over subordinates, at any depth.

A hierarchy is a tree whose leaves are the world's agents and whose inner nodes are controller
agents. The controllers of one level form a :class:`ControllerLayer`, which the runtimes treat as
a world of its own: its agents are the controllers, its features are statistics over each
controller's subordinates (:mod:`hitab.teams.statistics`), and its basic behaviors are
*wrappers*. A controller performing the
wrapper ``forage`` makes all its subordinates run their ``forage`` as their top-level behavior;
``goto(closest-attached-agent)`` makes them run ``goto(from-controller)`` with the position of
that controller target written into their :attr:`~hitab.model.world.World.superior_target`.

How a command reaches the level below: the subordinates' root is a *commanded* automaton with a
``start`` state and one state per (behavior, binding) the controllers' automata can command. A
wrapper writes its command when the controller enters it and takes it back (``start``) when the
controller leaves it; each step, after the controllers act, the hierarchy forces every
subordinate's root into the state its controller's command names (``start`` when the controller
performs no wrapper). A wrapper of a one-shot behavior is one-shot (stepped on entry only): its
command stands all the same until the controller leaves it. Forcing
is training mode's mechanism, so a command is entered exactly as a learned transition would be:
a subordinate whose controller keeps the same wrapper keeps running, one whose controller
switches gets a fresh instance of the new behavior.

Order within a timestep: controllers decide top-down, then agents act, then the world advances.
Statistics therefore describe the subordinates as they stood at the end of the previous step.

**Choice**: a wrapper may bind at most one of its parameters to a controller target (there is
one ``from-controller`` position per agent); parameters bound to targets of the level below pass
through unchanged (``goto(deposit)`` commands ``goto(deposit)``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from hitab.errors import DefinitionError, HitabError
from hitab.model.automaton import Automaton, Catalog, State, StateKind, Vocabulary
from hitab.model.behaviors import BasicBehavior, TargetSpec
from hitab.model.compiled import CompiledBehavior, Kernel
from hitab.model.features import FeatureSpec, FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import SUPERIOR_TARGET, World
from hitab.runtime.base import Runtime
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.teams import kernels

TargetFn = Callable[["ControllerLayer", IntArray], FloatArray]
"""``fn(layer, controller_idx) -> positions of shape (len(idx), 2)``."""
LibraryFn = Callable[[Vocabulary], Sequence[Automaton]]
"""A controller level's library read against that level's vocabulary (which holds the wrappers
of the level below, so it is known only once the levels below are built)."""


def parse_structure(spec: str) -> tuple[int, ...]:
    """Branching factors from a spec such as ``"5x5x5x5"`` (agents per level-1 controller first).

    Returns:
        one factor per controller level; ``()`` for ``""`` or ``"flat"`` (independent agents).
    """
    text = spec.strip().lower()
    if text in ("", "flat", "none"):
        return ()
    try:
        factors = tuple(int(p) for p in text.split("x"))
    except ValueError:
        raise HitabError(
            f"bad hierarchy structure {spec!r}, expected e.g. '5x5' or 'flat'"
        ) from None
    if any(f < 1 for f in factors):
        raise HitabError(f"bad hierarchy structure {spec!r}: every factor must be at least 1")
    return factors


class Wrapper(BasicBehavior):
    """A controller's basic behavior that commands its subordinates to run ``name``.

    Entering it (``step``) writes the command; the command stands until the controller leaves
    the wrapper (``stop``: its subordinates go back to ``start``, idle), so a one-shot wrapper,
    which the runtimes step on entry only, keeps its subordinates in the commanded state too.

    Args:
        name, params: the behavior or automaton of the level below it commands.
        one_shot: whether the wrapper is one-shot: :func:`controller_vocabulary` passes the
            commanded basic behavior's own (a controller's training then records no default
            example on entering it, as an agent's does, line 932 of the dissertation).
    """

    def __init__(self, name: str, params: tuple[str, ...], *, one_shot: bool = False) -> None:
        self.name = name
        self.params = params
        self.one_shot = one_shot
        self.doc = f"all subordinates run {name}"
        self.compiled = CompiledBehavior(
            kernels.command,
            stop=kernels.release,
            args=self._compiled_args,
            target=self._compiled_target,
        )

    def step(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        self._layer(world).command(idx, self.name, args)

    def stop(self, world: World, idx: IntArray, args: tuple[str, ...]) -> None:
        self._layer(world).release(idx)

    def _layer(self, world: World) -> ControllerLayer:
        if not isinstance(world, ControllerLayer):
            raise HitabError(f"wrapper {self.name!r} run outside a controller layer")
        return world

    def _compiled_args(self, world: World, args: tuple[str, ...]) -> list[int]:
        code, pointed = controller_layer(world).command_of(self.name, args)
        return [code, int(pointed is not None)]

    def _compiled_target(self, world: World, args: tuple[str, ...]) -> str | None:
        return controller_layer(world).command_of(self.name, args)[1]


@dataclass(frozen=True)
class ControllerSpec:
    """What the controllers of one level can observe and do, beyond the wrappers.

    Args:
        features: statistical (or local) features, functions of ``(layer, idx, args)``.
        targets: controller targets, by name, with their position functions.
        behaviors: the controller's own basic behaviors (rarely needed).
        compiled_targets: compiled forms of the targets, by name (``fn(state, idx, out)``,
            :meth:`World.compiled_targets`): wrappers pointing at a target without one run
            through numpy.
    """

    features: Sequence[FeatureSpec] = ()
    targets: Sequence[tuple[TargetSpec, TargetFn]] = ()
    behaviors: Sequence[BasicBehavior] = ()
    compiled_targets: Mapping[str, Kernel] = field(default_factory=dict)


def controller_vocabulary(
    below: Catalog, spec: ControllerSpec, *, has_superior: bool
) -> Vocabulary:
    """The vocabulary of a controller level: wrappers, statistics and targets.

    Wrappers: one per basic behavior and per library automaton of the level below, with the same
    parameters; a wrapper of a one-shot basic behavior (or of a one-shot wrapper) is one-shot.
    Targets: the spec's controller targets, ``from-controller`` when a level above
    exists, and the targets of the level below (bindings to those pass through unchanged).
    Available before the hierarchy is built, so controller automata can be defined and checked.
    """
    wrappers: list[BasicBehavior] = [
        Wrapper(b.name, b.params, one_shot=b.one_shot) for b in below.vocabulary.behaviors.values()
    ]
    wrappers += [Wrapper(a.name, a.params) for a in below.automata.values()]
    targets = [t for t, _ in spec.targets]
    if has_superior:
        targets.append(TargetSpec(SUPERIOR_TARGET, "the point my controller points me to"))
    own = {t.name for t in targets}
    passthrough = [t for t in below.vocabulary.targets.values() if t.name not in own]
    return Vocabulary.build(
        [*spec.features], [*wrappers, *spec.behaviors], [*targets, *passthrough]
    )


class ControllerLayer(World):
    """The controllers of one level, presented to the runtimes as a world.

    Args:
        base: the agents' world (geometry, shared generator).
        level: 1 for controllers of agents, 2 for controllers of level-1 controllers, ...
        subordinates: array of shape (n_controllers, branching), indices into the level below.
        below: the vocabulary and library of the level below (what can be commanded).
        spec: the controller features and targets of this level.
        has_superior: whether a level above commands this one (adds ``from-controller``).
        leaves: array of shape (n_controllers, m): the world agents under each controller
            (defaults to ``subordinates``, right for level 1).
    """

    name: ClassVar[str] = "controllers"
    n_uniforms: ClassVar[int] = 0
    """Controllers' behaviors are wrappers, which draw nothing (a controller behavior of its
    own that needs randomness would need this raised)."""

    def __init__(
        self,
        base: World,
        level: int,
        subordinates: IntArray,
        below: Catalog,
        spec: ControllerSpec,
        *,
        has_superior: bool,
        leaves: IntArray | None = None,
    ) -> None:
        super().__init__(int(subordinates.shape[0]), None)
        self.rng = base.rng  # one seeded generator drives the whole hierarchy
        self.base = base
        self.level = level
        self.subordinates = subordinates
        self.below_runtime: Runtime | None = None
        self.below_world: World | None = None
        self.agents_runtime: Runtime | None = None
        """The runtime of the world agents at the bottom (set with the attachments)."""
        self._targets = {t.name: fn for t, fn in spec.targets}
        self._compiled_targets = dict(spec.compiled_targets)
        if has_superior:
            self._compiled_targets[SUPERIOR_TARGET] = kernels.superior
        self.flag_rows: dict[str, int] = {}
        """The agents' flags compiled statistics read, by row of the layer's ``leaf_flags``."""
        self.sub_flag_rows: dict[str, int] = {}
        """The subordinates' flags compiled counts read, by row of ``sub_flags``."""
        self.value_rows: dict[Ref, int] = {}
        """The features of the level below compiled counts read, by row of ``sub_values``."""
        self._flag_tables: dict[str, tuple[object, NDArray[np.int64]]] = {}
        self.vocab = controller_vocabulary(below, spec, has_superior=has_superior)
        self.own_targets = {t.name for t, _ in spec.targets}
        if has_superior:
            self.own_targets.add(SUPERIOR_TARGET)
        self.leaves = leaves if leaves is not None else subordinates
        """Array of shape (n_controllers, agents per controller): the world agents under each."""
        # Hierarchies number every level's members in blocks (controller i commands the i-th
        # run of subordinates), so rows of per-member arrays are reshaped views, not gathers.
        self._leaf_blocks = _is_blocks(self.leaves)
        self._sub_blocks = _is_blocks(self.subordinates)
        self.pass_cache: dict[Any, Any] | None = None
        """Shared by every layer of a hierarchy while its controllers decide within one step
        (:meth:`Hierarchy.step`), None otherwise: statistics keep there the per-agent arrays
        every level reads (the agents do not change until the controllers are done)."""
        self.codes: dict[tuple[str, tuple[str, ...]], int] = {}
        self._commands: dict[tuple[str, tuple[str, ...]], tuple[int, str | None]] = {}
        n_below = subordinates.size
        self.commands = np.zeros(n_below, dtype=np.intp)
        self.command_pos = np.zeros((n_below, 2))
        self.memory: dict[str, IntArray] = {}

    def vocabulary(self) -> Vocabulary:
        """This level's wrappers, statistics and targets (:func:`controller_vocabulary`)."""
        return self.vocab

    def snapshot(self) -> dict[str, Any]:
        return {"level": self.level, "t": self.t, "n": self.n_agents}

    def scene(self) -> dict[str, Any]:
        """The agents' world as it is drawn: controllers have no body of their own."""
        return self.base.scene()

    def library_name(self) -> str:
        """Controller automata of level k are kept in the library as ``"<world>:L<k>"``."""
        return f"{self.base.name}:L{self.level}"

    def translate(
        self, name: str, args: tuple[str, ...]
    ) -> tuple[str, tuple[str, ...], str | None]:
        """The subordinate behavior a wrapper commands, and the controller target it points to."""
        sub_args = []
        pointed: str | None = None
        for a in args:
            if a in self.own_targets:
                if pointed is not None and pointed != a:
                    raise DefinitionError(
                        f"wrapper {name}({', '.join(args)}) binds two controller targets; at most "
                        "one parameter may point subordinates to a controller target"
                    )
                pointed = a
                sub_args.append(SUPERIOR_TARGET)
            else:
                sub_args.append(a)
        return name, tuple(sub_args), pointed

    def command_of(self, name: str, args: tuple[str, ...]) -> tuple[int, str | None]:
        """The commanded state wrapper ``name(args)`` forces below, and the controller target
        it points subordinates to (None if it points them nowhere)."""
        hit = self._commands.get((name, args))
        if hit is None:
            sub_name, sub_args, pointed = self.translate(name, args)
            code = self.codes.get((sub_name, sub_args))
            if code is None:
                raise HitabError(f"no commanded state for {sub_name}({', '.join(sub_args)})")
            hit = self._commands[(name, args)] = (code, pointed)
        return hit

    def command(self, idx: IntArray, name: str, args: tuple[str, ...]) -> None:
        """Make the subordinates of controllers ``idx`` run ``name(args)`` (wrapper hook)."""
        code, pointed = self.command_of(name, args)
        commands: NDArray[Any]
        command_pos: NDArray[Any]
        if self._sub_blocks:  # row i of these views is controller i's subordinates
            commands = self.commands.reshape(self.subordinates.shape)
            command_pos = self.command_pos.reshape((*self.subordinates.shape, 2))
            rows = idx
        else:
            commands, command_pos = self.commands, self.command_pos
            rows = self.subordinates[idx]
        commands[rows] = code
        if pointed is not None:
            # Every subordinate of controller i gets controller i's position: (n, 1, 2) rows
            # broadcast over the (n, branching) subordinates.
            command_pos[rows] = self.resolve(pointed, idx)[:, None, :]

    def release(self, idx: IntArray) -> None:
        """The subordinates of controllers ``idx`` go back to ``start`` (a wrapper's ``stop``)."""
        if self._sub_blocks:
            self.commands.reshape(self.subordinates.shape)[idx] = 0
        else:
            self.commands[self.subordinates[idx]] = 0

    def resolve(self, target: str, idx: IntArray) -> FloatArray:
        if target == SUPERIOR_TARGET:
            return self.superior_target.take(idx, axis=0)
        fn = self._targets.get(target)
        if fn is None:
            raise HitabError(f"controller level {self.level} has no target {target!r}")
        return fn(self, idx)

    def advance(self) -> None:
        self.t += 1

    def flag_row(self, flag: str) -> int:
        """The row of :meth:`compiled_state`'s ``leaf_flags`` that holds ``flag``."""
        return self.flag_rows.setdefault(flag, len(self.flag_rows))

    def sub_flag_row(self, flag: str) -> int:
        """The row of :meth:`compiled_state`'s ``sub_flags`` that holds ``flag``."""
        return self.sub_flag_rows.setdefault(flag, len(self.sub_flag_rows))

    def value_row(self, feature: Ref) -> int:
        """The row of :meth:`compiled_state`'s ``sub_values`` that holds ``feature``."""
        return self.value_rows.setdefault(feature, len(self.value_rows))

    def compiled_state(self) -> tuple[Any, ...]:
        """The layer's arrays for compiled statistics and wrappers (:data:`LayerState`)."""
        leaf_names, sub_names = tuple(self.flag_rows), tuple(self.sub_flag_rows)
        refs = tuple(self.value_rows)
        n_below = self.commands.size

        def values() -> FloatArray:
            out = np.zeros((max(len(refs), 1), n_below))
            for i, ref in enumerate(refs):
                out[i] = self.below_feature(ref)
            return out

        base = self.base.compiled_state()
        return kernels.LayerState(
            self.leaves,
            self.subordinates,
            self.commands,
            self.command_pos,
            self.superior_target,
            self.per_pass(
                ("leaf-flags", leaf_names),
                lambda: self._raised("leaf", self.agents_runtime, leaf_names, self.base.n_agents),
            ),
            self.per_pass(
                ("sub-flags", self.level, sub_names),
                lambda: self._raised("sub", self.below_runtime, sub_names, n_below),
            ),
            self.per_pass(("sub-values", self.level, refs), values),
            () if base is None else base,
        )

    def below_feature(self, ref: Ref) -> FloatArray:
        """Feature ``ref`` of the level below for all its members: array of shape (n_below,).

        Raises:
            HitabError: the layer is not attached to a level below.
            DefinitionError: a controller level below has no such feature.
        """
        below = self.below_world
        if below is None:
            raise HitabError("controller layer is not attached to a level below")
        if isinstance(below, ControllerLayer):
            spec = below.vocab.features.get(ref.name)
            if spec is None:
                raise DefinitionError(f"level {below.level} has no feature {ref.name!r}")
            out: FloatArray = np.asarray(
                spec.fn(below, np.arange(below.n_agents), ref.args), dtype=np.float64
            )
            return out
        return below.feature(ref)

    def _raised(
        self, slot: str, rt: Runtime | None, names: tuple[str, ...], n: int
    ) -> NDArray[np.bool_]:
        """Array of shape (max(len(names), 1), n): whether each member of ``rt``'s level runs
        a behavior that raised each flag of ``names``."""
        out = np.zeros((max(len(names), 1), n), dtype=bool)
        if isinstance(rt, VectorisedRuntime) and names:
            key = (id(rt), names)
            cached = self._flag_tables.get(slot)
            if cached is None or cached[0] != key:  # the root's states never change
                tables = [rt.child_flag_table(f) for f in names]
                cached = self._flag_tables[slot] = (key, np.stack(tables).astype(np.int64))
            flags, table = rt.flags, cached[1]
            kernels.gather_flags(table, rt.state[0], flags.reshape(-1), flags.shape[2], out)
        elif rt is not None and names:
            out[:] = [rt.child_flag(f) for f in names]
        return out

    def compiled_targets(self) -> Mapping[str, Kernel]:
        return self._compiled_targets

    def subordinate_values(self, values: NDArray[Any], idx: IntArray) -> NDArray[Any]:
        """Rows of a per-subordinate array for controllers ``idx``: shape (len(idx), branching)."""
        if self._sub_blocks:
            return values.reshape(self.subordinates.shape + values.shape[1:]).take(idx, axis=0)
        return values[self.subordinates[idx]]

    def leaf_values(self, values: NDArray[Any], idx: IntArray) -> NDArray[Any]:
        """Rows of a per-agent array of the base world for controllers ``idx``.

        Shape ``(len(idx), agents per controller, *values.shape[1:])``: the values of the world
        agents under each controller, in :attr:`leaves` order.
        """
        if self._leaf_blocks:
            shape = self.leaves.shape if values.ndim == 1 else self.leaves.shape + values.shape[1:]
            return values.reshape(shape).take(idx, axis=0)  # take: cheaper than [idx]
        return values[self.leaves[idx]]

    def per_pass(self, key: Any, compute: Callable[[], NDArray[Any]]) -> NDArray[Any]:
        """``compute()``, once per controller pass of a step while :attr:`pass_cache` is set.

        For per-agent arrays that every level's statistics aggregate (read-only by contract).
        """
        cache = self.pass_cache
        if cache is None:
            return compute()
        out = cache.get(key)
        if out is None:
            out = cache[key] = compute()
        return out


def _is_blocks(members: IntArray) -> bool:
    """Whether row ``i`` of ``members`` lists ``i * m ... i * m + m - 1`` (m = row length)."""
    return bool(np.array_equal(members.ravel(), np.arange(members.size)))


def commanded_root(
    level_name: str, codes: dict[tuple[str, tuple[str, ...]], int], catalog: Catalog
) -> Automaton:
    """The subordinates' root: ``start`` plus one state per commandable (behavior, binding)."""
    states = [State("start", StateKind.START)]
    for (name, args), _ in sorted(codes.items(), key=lambda kv: kv[1]):
        kind = catalog.resolve_run(Ref(name, args))
        label = "-".join([name, *args]) if args else name
        states.append(State(label, kind, Ref(name, args)))
    return Automaton(f"commanded-{level_name}", tuple(states))


@dataclass
class Level:
    """One level of a running hierarchy."""

    world: World
    runtime: Runtime
    catalog: Catalog


class Hierarchy:
    """A world's agents under ``len(branching)`` levels of controllers, stepped together.

    Args:
        world: the agents' world; its agents are the leaves.
        agent_root: the agents' top-level automaton when there are no controllers (ignored
            otherwise: controllers choose the agents' behavior). A team with neither
            ``agent_root`` nor ``top`` is built but not started: :meth:`start` compiles it.
        agent_catalog: the agents' vocabulary and library (what controllers can command).
        branching: subordinates per controller, level 1 first (``parse_structure("5x5")``).
            The top level has ``n_agents / prod(branching)`` independent controllers: 50 agents
            with ``(5,)`` make ten level-1 controllers; with ``(5, 5)``, two level-2 ones.
        top: the top controller level's automaton (or a reference to one in its library). The
            levels below it are commanded from above, so their root is never their own choice.
            Without it only the layers are built; :meth:`start` compiles the programs later.
        controller_libraries: each level's library of controller automata, level 1 first: what
            the level above can command (and what ``top`` may use). An entry may be a
            :data:`LibraryFn`, called with the level's vocabulary as the levels are built
            bottom-up (e.g. to read automata saved against it from a database).
        specs: each level's :class:`ControllerSpec`, level 1 first.
        runtime: the runtime class for every level (vectorised by default; the reference
            interpreter for the equivalence tests).
    """

    def __init__(
        self,
        world: World,
        agent_catalog: Catalog,
        *,
        agent_root: Automaton | Ref | str | None = None,
        branching: Sequence[int] = (),
        top: Automaton | Ref | str | None = None,
        controller_libraries: Sequence[Sequence[Automaton] | LibraryFn] = (),
        specs: Sequence[ControllerSpec] = (),
        runtime: type[Runtime] = VectorisedRuntime,
    ) -> None:
        n_levels = len(branching)
        if len(specs) != n_levels:
            raise HitabError(
                f"{n_levels} controller level(s) need {n_levels} controller specs, got {len(specs)}"
            )
        libraries = list(controller_libraries) or [()] * n_levels
        if len(libraries) != n_levels:
            raise HitabError(f"expected {n_levels} controller libraries, got {len(libraries)}")
        group = int(np.prod(branching)) if n_levels else 1
        if world.n_agents % group:
            raise HitabError(
                f"structure {'x'.join(map(str, branching))} needs a multiple of {group} agents, "
                f"the world has {world.n_agents}"
            )
        self.world = world
        self.agent_catalog = agent_catalog
        self.branching = tuple(branching)
        self.controller_libraries: tuple[Sequence[Automaton] | LibraryFn, ...] = tuple(libraries)
        self.specs = tuple(specs)
        # Build layers bottom-up (each needs the catalog of the level below) ...
        layers: list[ControllerLayer] = []
        catalogs: list[Catalog] = [agent_catalog]
        n_below = world.n_agents
        leaves: IntArray | None = None
        for k in range(n_levels):
            b = branching[k]
            n = n_below // b
            subs = np.arange(n * b).reshape(n, b)
            leaves = subs if leaves is None else leaves[subs].reshape(n, -1)
            layer = ControllerLayer(
                world,
                k + 1,
                subs,
                catalogs[-1],
                specs[k],
                has_superior=k + 1 < n_levels,
                leaves=leaves,
            )
            layers.append(layer)
            lib = libraries[k]
            catalogs.append(Catalog(layer.vocab, lib(layer.vocab) if callable(lib) else lib))
            n_below = n
        self.layers = layers
        self.catalogs = catalogs
        self._runtime_class = runtime
        self.runtimes: list[Runtime] = []
        self._own_behaviors: list[bool] = []
        self.levels: list[Level] = []
        self.on_start: list[Callable[[list[Runtime]], object]] = []
        """Called with every level's runtime after each :meth:`start` (e.g. to install
        hand-coded transition functions into the compiled programs)."""
        root: Automaton | Ref | str | None = top if n_levels else agent_root
        if root is not None:
            self.start(root)

    def on_world(self, world: World) -> Hierarchy:
        """The same team (structure, libraries, controller specs, runtime class, start hooks)
        over another world, not started: a new episode's scene.

        Raises:
            HitabError: the structure does not divide the new world's agents.
        """
        team = Hierarchy(
            world,
            self.agent_catalog,
            branching=self.branching,
            controller_libraries=self.controller_libraries,
            specs=self.specs,
            runtime=self._runtime_class,
        )
        team.on_start = list(self.on_start)
        return team

    def start(self, top: Automaton | Ref | str, catalog: Catalog | None = None) -> Runtime:
        """Compile every level's program, top-down, with ``top`` as the top level's automaton.

        The constructor calls this when given ``top``; training a top-level controller calls it
        itself, with the session's catalog (which holds the automaton being trained).

        Args:
            top: the top level's automaton (the agents' root when there are no controllers).
            catalog: resolves ``top``; default: the top level's library.

        Returns:
            the top level's runtime.
        """
        n_levels = self.n_levels
        catalogs = list(self.catalogs)
        if catalog is not None:
            catalogs[n_levels] = catalog
        for layer in self.layers:
            layer.codes.clear()
            layer._commands.clear()
            layer.commands[:] = 0  # start: idle until a wrapper is entered
        runtime = self._runtime_class
        runtimes: list[Runtime] = [None] * (n_levels + 1)  # type: ignore[list-item]
        worlds: list[World] = [self.world, *self.layers]
        layers = self.layers
        root: Automaton | Ref | str = top
        # Programs top-down: each level's commands define the root of the one below.
        for k in range(n_levels, -1, -1):
            rt = runtime(worlds[k], root, catalogs[k])
            runtimes[k] = rt
            if k == 0:
                break
            layer = layers[k - 1]
            for leaf in rt.program.leaves:
                if isinstance(leaf.behavior, Wrapper):
                    sub = layer.translate(leaf.behavior.name, leaf.args)[:2]
                    layer.codes.setdefault(sub, len(layer.codes) + 1)
            # Below the top, a level's root is its commanded automaton: the level above chooses.
            root = commanded_root(f"L{k - 1}", layer.codes, catalogs[k - 1])
        for k, layer in enumerate(layers, start=1):
            layer.below_runtime = runtimes[k - 1]
            layer.below_world = worlds[k - 1]
            layer.agents_runtime = runtimes[0]
        for rt in runtimes[:n_levels]:
            rt.keep_transitions = False  # step() returns the top level's transitions only
        self.runtimes = runtimes
        self._own_behaviors = [
            any(not isinstance(lf.behavior, Wrapper) for lf in rt.program.leaves) for rt in runtimes
        ]
        self.levels = [Level(w, r, c) for w, r, c in zip(worlds, runtimes, catalogs, strict=True)]
        for hook in self.on_start:
            hook(runtimes)
        return runtimes[n_levels]

    @property
    def n_levels(self) -> int:
        """Number of controller levels (0 for independent agents)."""
        return len(self.layers)

    def step(self, forced: IntArray | None = None) -> IntArray:
        """One timestep: controllers decide and command top-down, agents act, the world advances.

        Args:
            forced: training mode for the top level: array of shape (n_top,) of root state
                indices the demonstrator chose, -1 where the learned automaton decides (see
                :meth:`Runtime.step`).

        Returns:
            the top level's transitions this step, rows ``(agent, depth, from, to)``.
        """
        if not self.runtimes:
            raise HitabError("the hierarchy has no top automaton yet: call start(top) first")
        self.world.begin_step()
        if self.n_levels == 0:
            top = self.runtimes[0].decide_and_act(forced)
            self.world.advance()
            self.runtimes[0].restart_episodes()
            return top
        layers, runtimes, levels, n_levels = self.layers, self.runtimes, self.levels, self.n_levels
        # While the controllers decide, the agents and their world stand still (wrappers only
        # write commands), so the statistics every level reads are computed once for the pass.
        cache: dict[Any, Any] = {}
        for layer in layers:
            layer.pass_cache = cache
        try:
            for k in range(n_levels, 0, -1):
                layer = layers[k - 1]
                layer.begin_step()
                if k == n_levels:
                    top = runtimes[k].decide_and_act(forced)
                else:  # forced by the level above: one valid commanded state per agent
                    runtimes[k]._decide_and_act(forced)
                if self._own_behaviors[k]:
                    cache.clear()  # a controller's own behavior may have changed anything
                levels[k - 1].world.superior_target[:] = layer.command_pos
                forced = layer.commands
        finally:
            for layer in layers:
                layer.pass_cache = None
        runtimes[0]._decide_and_act(forced)
        self.world.advance()
        runtimes[0].restart_episodes()  # the agents' new episodes (controllers go on)
        for layer in layers:
            layer.advance()
        return top

    def run(self, steps: int) -> None:
        """Run ``steps`` timesteps."""
        for _ in range(steps):
            self.step()

    def stacks(self) -> list[IntArray]:
        """Each level's stacks (level 0, the agents, first)."""
        return [rt.stacks() for rt in self.runtimes]


def controller_layer(world: World) -> ControllerLayer:
    """``world`` as a controller layer, or a clear error (a controller feature run elsewhere)."""
    if not isinstance(world, ControllerLayer):
        raise HitabError(f"a controller feature was evaluated on world {world.name!r}")
    return world

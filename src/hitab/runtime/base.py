"""What both runtimes share: the timestep template, step records and hooks.

One timestep (design section 3), identical in the vectorised runtime and the reference
interpreter:

1. ``world.begin_step()`` draws the behaviors' per-agent uniforms;
2. the transition uniforms are drawn: ``world.rng.random((n_agents, program.depth))``, one per
   agent and per depth (each automaton instance evaluates its transition at most once a step);
3. every agent decides, top-down: its automaton's transition, then the child's, and so on; features
   are read from the world as it stands, since no behavior has acted yet;
4. behaviors act: ``stop`` for agents that left a behavior, ``start`` for those that entered one,
   ``step`` for those performing one (a one-shot behavior only on the step of entry);
5. ``world.advance()``.

Hooks registered with :meth:`Runtime.add_hook` receive a :class:`StepRecord` after every step.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hitab.errors import DefinitionError, HitabError
from hitab.model.automaton import Automaton, Catalog, builtin_flag
from hitab.model.features import FloatArray, IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime.program import Program


@dataclass(frozen=True)
class StepRecord:
    """What happened in one timestep.

    Attributes:
        t: the world's time after the step.
        stacks: array of shape (n_agents, depth): the state index each agent's active automaton
            at each depth is in after the step, -1 below the deepest active automaton. A flag
            state shows as ``start`` (it returns there at once).
        transitions: array of shape (n_transitions, 4), rows ``(agent, depth, from, to)`` sorted
            lexicographically; ``to`` is the state chosen, a flag state included.
    """

    t: int
    stacks: IntArray
    transitions: IntArray


Hook = Callable[["Runtime", StepRecord], None]


class Runtime(ABC):
    """Runs one automaton for every agent of a world.

    Args:
        world: the world; its agents all run the automaton.
        root: the automaton, or a reference to a library automaton with bound parameters.
        catalog: resolves names; defaults to the world's vocabulary with an empty library.
    """

    def __init__(
        self, world: World, root: Automaton | Ref | str, catalog: Catalog | None = None
    ) -> None:
        self.world = world
        self.catalog = catalog if catalog is not None else Catalog(world.vocabulary())
        self.program = Program(root, self.catalog)
        self.n_agents = world.n_agents
        self._hooks: list[Hook] = []
        self.last: StepRecord | None = None
        self.keep_transitions = True
        """Whether :meth:`decide_and_act` returns the transitions. A hierarchy turns it off for
        the levels whose transitions nobody reads; a runtime may then return no rows."""

    def add_hook(self, hook: Hook) -> None:
        """Call ``hook(runtime, record)`` after every step."""
        self._hooks.append(hook)

    def step(self, forced: IntArray | None = None) -> StepRecord:
        """Advance the world by one timestep (see the module docstring).

        Args:
            forced: training mode: array of shape (n_agents,) of root state indices the
                demonstrator chose, -1 where the agent's own root classifier decides. A forced
                state is entered exactly as a learned transition would enter it; automata below
                the root run autonomously.
        """
        self.world.begin_step()
        transitions = self.decide_and_act(forced)
        self.world.advance()
        self.restart_episodes()
        return self.record(transitions)

    def restart_episodes(self) -> None:
        """Restart the automata of the agents whose episode the world just started anew
        (:meth:`~hitab.model.world.World.episode_restarts`); :meth:`step` calls it."""
        again = self.world.episode_restarts()
        if again.size:
            self.restart_agents(again)

    def decide_and_act(self, forced: IntArray | None = None) -> IntArray:
        """Steps 2 to 4 of a timestep: draw the transition uniforms, decide, act.

        :meth:`step` wraps this between ``world.begin_step()`` and ``world.advance()``; an agent
        hierarchy calls it level by level within one world step.

        Returns:
            the transitions that fired, rows ``(agent, depth, from, to)``, unsorted.
        """
        if forced is not None:
            given = np.asarray(forced)
            if given.dtype.kind not in "iu":
                raise HitabError(
                    f"forced must hold integer state indices, got an array of {given.dtype}"
                )
            forced = given.astype(np.intp, copy=False)
            n_states = len(self.program.nodes[0].automaton.states)
            if forced.shape != (self.n_agents,):
                raise HitabError(
                    f"forced must have shape ({self.n_agents},), got shape {forced.shape}"
                )
            if forced.size and (forced.min() < -1 or forced.max() >= n_states):
                raise HitabError(
                    f"forced states must be in [-1, {n_states}), got values from "
                    f"{int(forced.min())} to {int(forced.max())}"
                )
        return self._decide_and_act(forced)

    def _decide_and_act(self, forced: IntArray | None) -> IntArray:
        """:meth:`decide_and_act` for a ``forced`` array known to be valid (hierarchies)."""
        u = self.world.rng.random((self.n_agents, self.program.depth))
        transitions = self._decide(u, forced)
        self._act()
        return transitions

    def record(self, transitions: IntArray) -> StepRecord:
        """Build this step's record and call the hooks."""
        record = StepRecord(self.world.t, self.stacks(), _sorted_rows(transitions))
        self.last = record
        for h in self._hooks:
            h(self, record)
        return record

    def replace_root(self, root: Automaton | Ref | str) -> None:
        """Swap in a new version of the root automaton without resetting any agent.

        Training uses this: while a demonstrator adds examples or changes the selected features,
        every agent keeps its current states, counters, flags and child instances, and the next
        step uses the root's new classifiers. Only the root's examples, features and classifier
        may differ; its states, parameters and bindings must be the same.

        Args:
            root: the new version, as :class:`Runtime` accepts it (an automaton, or a reference to
                a library automaton of :attr:`catalog`).

        Raises:
            DefinitionError: the states, parameters or bindings differ.
        """
        new = Program(root, self.catalog)
        old, fresh = self.program.nodes[0], new.nodes[0]
        if fresh.automaton.states != old.automaton.states:
            raise DefinitionError(
                f"replace_root needs the same states, got {list(fresh.automaton.state_names)}, "
                f"expected {list(old.automaton.state_names)}"
            )
        if fresh.automaton.params != old.automaton.params or fresh.bindings != old.bindings:
            raise DefinitionError(
                f"replace_root needs the same parameters and bindings, got "
                f"{dict(fresh.bindings)}, expected {dict(old.bindings)}"
            )
        # Node 0 is updated in place: both runtimes read its classifiers and features every step,
        # and the reference interpreter's instances hold the node object itself.
        old.automaton = fresh.automaton
        old.classifiers = fresh.classifiers
        old.features = fresh.features
        self.program.root = new.root
        self.program.changed()

    def run(self, steps: int) -> None:
        """Run ``steps`` timesteps."""
        for _ in range(steps):
            self.step()

    @abstractmethod
    def _decide(self, u: FloatArray, forced: IntArray | None) -> IntArray:
        """Update every automaton instance; return transitions as rows (agent, depth, from, to)."""

    @abstractmethod
    def _act(self) -> None:
        """Call the behaviors' hooks for this step."""

    @abstractmethod
    def child_flag(self, flag: str) -> NDArray[np.bool_]:
        """Whether each agent's root automaton's current child has raised ``flag``.

        Array of shape (n_agents,); false where the root's current state is not an automaton or
        that automaton has no such flag. Controllers aggregate it over their subordinates.
        """

    @abstractmethod
    def root_counters(self) -> IntArray:
        """Array of shape (n_agents,): the counter of each agent's root automaton instance."""

    @abstractmethod
    def child_counters(self) -> IntArray:
        """Array of shape (n_agents,): the counter of each root's current child automaton, 0
        where the root's current state runs none."""

    def builtin_feature(self, ref: Ref | str) -> FloatArray:
        """A built-in feature as each agent's root automaton reads it: array of shape (n_agents,).

        ``counter``, ``child-counter``, ``done``, ``failed`` and ``flag(name)`` (design
        section 2); sessions and controllers read them through this method.

        Raises:
            DefinitionError: ``ref`` is not a built-in feature.
        """
        ref = Ref.parse(ref)
        flag = builtin_flag(ref)
        if flag is not None:
            return self.child_flag(flag).astype(np.float64)
        if ref == Ref("counter"):
            return self.root_counters().astype(np.float64)
        if ref == Ref("child-counter"):
            return self.child_counters().astype(np.float64)
        raise DefinitionError(f"{str(ref)!r} is not a built-in feature")

    @abstractmethod
    def restart_agents(self, agents: IntArray) -> None:
        """Put ``agents`` back in a fresh root instance at once (start state, counters zero,
        flags lowered, no child), as when a world starts a new episode for them.

        The basic behaviors they were performing are stopped now (their ``stop`` hooks run);
        at their next step they decide from ``start``, and whatever they enter is started
        afresh, even the behavior they ran before.

        Args:
            agents: array of agent indices (duplicates are ignored).
        """

    @abstractmethod
    def stacks(self) -> IntArray:
        """Array of shape (n_agents, depth): current state index per depth, -1 padded."""

    def stack_names(self, agent: int) -> list[str]:
        """One agent's stack as state names, root first."""
        return self.program.describe(self.stacks()[agent].tolist())


def _sorted_rows(rows: IntArray) -> IntArray:
    if rows.shape[0] == 0:
        return rows.reshape(0, 4)
    order = np.lexsort(rows.T[::-1])
    return rows[order]

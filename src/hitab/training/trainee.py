"""The world side of a training session: the trainee in its world, and the runtime stepping them.

A :class:`~hitab.training.session.TrainingSession` is a :class:`TraineeWorld` that also records
examples, learns and saves. This part knows nothing of examples: it holds the world, the trained
agent (or controller), the catalog of the automaton being trained and of the library automata it
runs, the runtime that runs them, the state the demonstrator has chosen (forced on the trainee
at every step in training mode), the agents held in ``start``, and the hooks called after every
step. What the trainee sees is read here too (:meth:`TraineeWorld.features`), for recording and
for proposals alike.

A :class:`~hitab.teams.session.TeamSession` overrides what differs for the top level of a team:
how the runtime is built and stepped (:meth:`TraineeWorld._make_runtime`,
:meth:`TraineeWorld._advance`), the level, the agents' world and runtime, which agents a member
commands and :meth:`TraineeWorld.reset_world`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from hitab.errors import DefinitionError, HitabError
from hitab.model.automaton import START, Automaton, Catalog, StateKind, builtin_domain
from hitab.model.features import IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime.base import Hook, Runtime, StepRecord
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.training.library import Library
from hitab.training.records import Mode
from hitab.training.trim import available_features

__all__ = ["TraineeWorld", "check_trainee"]


def check_trainee(world: World, agent: int) -> None:
    """Raise unless ``agent`` is an agent of ``world``.

    Raises:
        HitabError: naming the range of agents.
    """
    if not 0 <= agent < world.n_agents:
        raise HitabError(f"trainee must be in [0, {world.n_agents}), got {agent}")


class TraineeWorld:
    """Agent ``trainee`` of ``world`` running ``draft`` and the library automata it runs, stepped.

    Args:
        world: the world.
        draft: the automaton trained (its states and features; examples are not read here).
        library: where the automata the draft runs come from.
        trainee: index of the trained agent.
        bindings: the target each parameter of ``draft`` is bound to.

    Raises:
        HitabError: a library of another world, or no such agent.
        DefinitionError: a parameter not bound to a target, or the draft does not check
            against the library.
    """

    def __init__(
        self,
        world: World,
        draft: Automaton,
        *,
        library: Library,
        trainee: int,
        bindings: Mapping[str, str] | None,
    ) -> None:
        if library.world != world.library_name():
            raise HitabError(
                f"the library is for world {library.world!r}, the session's world is "
                f"{world.library_name()!r}"
            )
        check_trainee(world, trainee)
        self.world = world
        self.library = library
        self.trainee = trainee
        given = dict(bindings or {})
        targets = library.vocabulary.targets
        for p in draft.params:
            if given.get(p) not in targets:
                raise DefinitionError(
                    f"parameter {p!r} of {draft.name!r} must be bound to a target for training, "
                    f"got {given.get(p)!r} (targets: {', '.join(sorted(targets))})"
                )
        self.bindings = {p: given[p] for p in draft.params}
        lib = library.catalog()
        deps: dict[str, Automaton] = {}
        for s in draft.states:
            if s.kind is StateKind.AUTOMATON and s.run is not None:
                child = lib[s.run.name]
                for x in [*lib.dependencies(child), child]:
                    if x.name != draft.name:
                        deps.setdefault(x.name, x)
        self._draft = draft
        self.catalog = Catalog(lib.vocabulary)
        """The session's private catalog: the draft and the library automata it runs."""
        self.catalog.add_all([*deps.values(), draft])
        self._root = Ref(draft.name, tuple(self.bindings[p] for p in draft.params))
        self._features = available_features(self.catalog, draft)
        self._hooks: list[Hook] = []
        self._mode = Mode.TRAINING
        self._selected = START
        self._held: np.ndarray | None = None
        self._rt = self._make_runtime()

    # -- what the demonstrator sees -----------------------------------------------------------

    @property
    def runtime(self) -> VectorisedRuntime:
        """The runtime stepping the world (replaced by :meth:`restart`)."""
        return self._rt

    @property
    def state(self) -> str:
        """The trainee's current root state (in training mode: the one selected)."""
        if self._mode is Mode.TRAINING:
            return self._selected
        return self._runtime_state()

    def _runtime_state(self) -> str:
        index = int(self._rt.stacks()[self.trainee, 0])
        return self._draft.states[index].name

    @property
    def stack(self) -> list[str]:
        """The trainee's state names from the root down, as the runtime has them."""
        return self._rt.stack_names(self.trainee)

    @property
    def feature_refs(self) -> tuple[Ref, ...]:
        """Every feature recorded with each example (see :func:`available_features`)."""
        return tuple(self._features)

    def features(self) -> dict[str, float]:
        """The value of every available feature for the trainee now, keyed by reference text."""
        rt, agent = self._rt, self.trainee
        idx = np.array([agent])
        out: dict[str, float] = {}
        for ref in self._features:
            if builtin_domain(ref) is not None:
                value = rt.builtin_feature(ref)[agent]
            else:
                args = tuple(self.bindings.get(a, a) for a in ref.args)
                value = self.world.feature(Ref(ref.name, args), idx)[0]
            out[str(ref)] = float(value)
        return out

    # -- stepping -----------------------------------------------------------------------------

    def step(self, hold: np.ndarray | None = None) -> StepRecord:
        """Advance the world by one step.

        In training mode the trainee is forced into the selected state (entered exactly as a
        learned transition would enter it); in testing mode it runs the learned automaton. Other
        agents run the learned automaton too, unless held.

        Args:
            hold: optional boolean array of shape (n_agents,): agents kept in the start state
                this step (idle), e.g. the rest of a team while only the trainee is trained. The
                trainee is never held in training mode. Default: :attr:`held`.
        """
        n = self.world.n_agents
        forced = np.full(n, -1, dtype=np.intp)
        if hold is None:
            hold = self.held
        if hold is not None:
            mask = np.asarray(hold, dtype=bool)
            if mask.shape != (n,):
                raise HitabError(f"hold must have shape ({n},), got {mask.shape}")
            forced[mask] = self._draft.index(START)
        if self._mode is Mode.TRAINING:
            forced[self.trainee] = self._draft.index(self._selected)
        record = self._advance(forced if (forced >= 0).any() else None)
        if self._mode is Mode.TRAINING:
            self._selected = self._runtime_state()  # a flag state returns to start at once
        return record

    @property
    def held(self) -> np.ndarray | None:
        """Agents every :meth:`step` keeps in ``start`` unless told otherwise: boolean array of
        shape (n_agents,), or None (nobody). Behavior bootstrapping's first round holds the
        trainee's teammates this way (:mod:`hitab.training.bootstrap`)."""
        return self._held

    @held.setter
    def held(self, mask: np.ndarray | None) -> None:
        if mask is not None:
            mask = np.asarray(mask, dtype=bool)
            if mask.shape != (self.world.n_agents,):
                raise HitabError(f"held must have shape ({self.world.n_agents},), got {mask.shape}")
        self._held = mask

    def set_trainee(self, agent: int) -> None:
        """Train another agent of the world from now on (its current state is kept)."""
        check_trainee(self.world, agent)
        self.trainee = agent
        self._selected = self._runtime_state()

    def reset_world(self, world: World) -> None:
        """Replace the world (e.g. a fresh one with another seed); every agent restarts.

        Raises:
            HitabError: a world of another kind, or too few agents for the trainee.
        """
        if world.name != self.world.name:
            raise HitabError(f"reset_world needs a {self.world.name!r} world, got {world.name!r}")
        if self.trainee >= world.n_agents:
            raise HitabError(
                f"the trainee is agent {self.trainee}, the new world has {world.n_agents} agents"
            )
        self.world = world
        self.restart()

    def restart(self) -> None:
        """Put every agent back in the start state (as after repositioning the robot by hand).

        Records nothing; the world itself is left as it is.
        """
        self._rt = self._make_runtime()
        for h in self._hooks:
            self._rt.add_hook(h)
        self._selected = START

    def add_hook(self, hook: Hook) -> None:
        """Call ``hook(runtime, record)`` after every step (kept across :meth:`restart`)."""
        self._hooks.append(hook)
        self._rt.add_hook(hook)

    def _make_runtime(self) -> VectorisedRuntime:
        """The runtime of the trainee's level (a subclass may build a whole hierarchy)."""
        return VectorisedRuntime(self.world, self._root, self.catalog)

    def _advance(self, forced: IntArray | None) -> StepRecord:
        """Step everything one timestep with the trainee's level forced as given."""
        return self._rt.step(forced)

    # -- the trainee's level ------------------------------------------------------------------

    @property
    def level(self) -> int:
        """The trainee's level: 0 for an agent, ``k`` for a level-``k`` controller."""
        return 0

    @property
    def base_world(self) -> World:
        """The world the agents live in (for a controller, the world under its team)."""
        return self.world

    @property
    def agents_runtime(self) -> Runtime:
        """The runtime of the world's agents (for a controller, the bottom of its team)."""
        return self._rt

    def trainee_agents(self) -> IntArray:
        """The agents of :attr:`base_world` the trainee is or commands: array of indices."""
        return np.array([self.trainee], dtype=np.intp)

    def member_of(self, agent: int) -> int:
        """The member of the trainee's level that agent ``agent`` of :attr:`base_world` is or
        is commanded by (what a click on that agent selects).

        Raises:
            HitabError: no such agent.
        """
        if not 0 <= agent < self.base_world.n_agents:
            raise HitabError(f"agent index must be in [0, {self.base_world.n_agents}), got {agent}")
        return agent

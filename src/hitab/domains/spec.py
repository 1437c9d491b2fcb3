"""What a domain declares: :class:`DomainSpec`, its world and how the trainer builds teams.

Kept apart from the registry (:mod:`hitab.domains.registry`), which imports every built-in
domain: a domain package imports only this module, so domains stay independent of each other.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog, State, StateKind, Vocabulary
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.teams.hierarchy import Hierarchy
from hitab.training.curriculum import Curriculum, Lesson, Taught
from hitab.training.library import Library
from hitab.training.storage import Database

SavedFn = Callable[[int, Vocabulary], Sequence[Automaton]]
"""``saved(level, vocabulary)``: the automata a user saved for ``level`` of a team (0: the
agents), read against that level's vocabulary."""

TeamFn = Callable[[int, int, tuple[int, ...], SavedFn | None], Hierarchy]
"""``team(n_agents, seed, branching, saved) -> Hierarchy``: a team of a domain's agents under
``len(branching)`` controller levels, its top level not started (the trainee's)."""


@dataclass(frozen=True)
class DomainSpec:
    """What a domain offers the trainer and the command line.

    Args:
        world: the world class (its ``name`` is the domain's name).
        summary: one line for humans.
        make: ``make(n_agents, seed)``, the world the trainer builds for a team of that size;
            default ``world(n_agents, seed)``. It may round the team up (keepaway builds whole
            fields of three keepers), never down, and a rounded size is kept as it is.
        team: builds teams under at least one level of controllers (:data:`TeamFn`); None when
            the domain offers no controllers (flat teams of agents are always possible).
        draft: the structure a new behavior starts from in the trainer; default: the first four
            basic behaviors without parameters and the first three features without parameters.
        curriculum: how the domain's behaviors are taught by scripted demonstrators
            (:class:`~hitab.training.curriculum.Curriculum`; ``hitab train DOMAIN`` and the
            trainer run it through :meth:`train`); None when it has none.
    """

    world: type[World]
    summary: str = ""
    make: Callable[[int, int], World] | None = None
    team: TeamFn | None = None
    draft: Callable[[], Automaton] | None = None
    curriculum: Curriculum | None = None

    @property
    def name(self) -> str:
        """The domain's (and its world's) name."""
        return self.world.name

    @property
    def vocabulary(self) -> Vocabulary:
        """The world's features, behaviors and targets."""
        return self.world.VOCABULARY

    def new_world(self, n_agents: int, seed: int) -> World:
        """A world of ``n_agents`` agents, as the trainer builds it."""
        if self.make is not None:
            return self.make(n_agents, seed)
        return self.world(n_agents, seed)

    def new_team(
        self,
        n_agents: int,
        seed: int,
        branching: tuple[int, ...] = (),
        saved: SavedFn | None = None,
    ) -> Hierarchy:
        """A team of ``n_agents`` agents under ``len(branching)`` controller levels, not started.

        Without controllers every agent runs what the trainee's level runs; ``saved(0, ...)``
        gives the library the agents' automata may use.

        Raises:
            HitabError: controllers asked of a domain that offers none.
        """
        if branching:
            if self.team is None:
                raise HitabError(
                    f"domain {self.name!r} offers no controllers: train its agents as a flat team"
                )
            return self.team(n_agents, seed, tuple(branching), saved)
        world = self.new_world(n_agents, seed)
        vocab = world.vocabulary()
        return Hierarchy(world, Catalog(vocab, saved(0, vocab) if saved is not None else ()))

    def default_draft(self) -> Automaton:
        """The structure a new behavior of this domain starts from."""
        if self.draft is not None:
            return self.draft()
        v = self.vocabulary
        behaviors = [b for b in v.behaviors.values() if not b.params][:4]
        states = [State("start", StateKind.START)] + [
            State(b.name, StateKind.BEHAVIOR, Ref(b.name)) for b in behaviors
        ]
        features = [Ref(f.name) for f in v.features.values() if not f.params][:3]
        return Automaton(f"{self.name}-behavior", tuple(states), tuple(features))

    def _curriculum(self) -> Curriculum:
        if self.curriculum is None:
            raise HitabError(f"domain {self.name!r} declares no curriculum to train")
        return self.curriculum

    def lessons(self, options: Mapping[str, Any] | None = None) -> tuple[Lesson, ...]:
        """The lessons of the domain's curriculum, for the options' values (default theirs).

        Raises:
            HitabError: the domain has no curriculum, or an unknown option.
        """
        return self._curriculum().plan(**dict(options or {}))

    def train(
        self,
        db: Database,
        *,
        seed: int = 0,
        options: Mapping[str, Any] | None = None,
        lessons: Sequence[str] | None = None,
        progress: Callable[[Lesson], None] | None = None,
    ) -> dict[str, Taught]:
        """Teach the domain's curriculum (or some of its lessons) into the library of ``db``.

        The one way the command line (``hitab train DOMAIN``) and the trainer page train a
        domain's behaviors: the agents' automata go into the world's library, a controller
        level's into that level's (``"<world>:L<level>"``).

        Args:
            db: the database.
            seed: the curriculum's seed.
            options: the curriculum's options (parsed values; default theirs).
            lessons: only these lessons, by name (the others' automata are the library's).
            progress: called with each lesson before it is taught.

        Raises:
            HitabError: no curriculum, an unknown lesson or option, or a lesson whose
                prerequisites are neither taught now nor in the library.
        """
        return self._curriculum().run(
            Library(db, self.world), seed, options=options, lessons=lessons, progress=progress
        )


__all__ = ["DomainSpec", "SavedFn", "TeamFn"]

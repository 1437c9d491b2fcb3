"""Training the top level of a team with the ordinary training session.

A controller is trained exactly as an agent is (design section 4, dissertation section 7.1):
the demonstrator chooses the trainee's state, examples are recorded on every change, and the
subordinates follow the states it enters. :class:`TeamSession` is a
:class:`~hitab.training.session.TrainingSession` whose trainee level is the top of a
:class:`~hitab.teams.hierarchy.Hierarchy` (its top :class:`~hitab.teams.hierarchy.ControllerLayer`,
or the world's agents when the team has no controllers) and whose step moves the whole team: the
levels below run their (already trained) automata as commanded, the agents act, the world
advances. Everything else (recording, undo, testing, trimming, saving, reopening, teachers) is
the agent session's, unchanged.

Its library is the top level's (:func:`team_library`): the world's for agents, and
``"<world>:L<level>"`` (:meth:`ControllerLayer.library_name`) for controllers, so controller
automata never mix with the agents'.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.model.features import IntArray
from hitab.model.world import World
from hitab.runtime.base import Runtime, StepRecord
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.teams.hierarchy import Hierarchy
from hitab.training.library import Library
from hitab.training.session import TrainingSession
from hitab.training.storage import Database


def top_world(team: Hierarchy) -> World:
    """The world of the team's top level: its top controller layer, or its agents' world."""
    return team.layers[-1] if team.layers else team.world


def team_library(db: Database, team: Hierarchy) -> Library:
    """The library of the team's top level in ``db``."""
    top = top_world(team)
    if not team.layers:
        return Library(db, type(top))
    return Library(db, top.library_name(), vocabulary=top.vocabulary())


class TeamSession(TrainingSession):
    """A training session for member ``trainee`` of the top level of ``team``.

    Args:
        team: a team built without a top automaton (``Hierarchy(..., top=None)``); the session
            starts it with the automaton being trained.
        draft: the automaton's structure; for controllers its behavior states are wrappers of
            the level below (see :func:`~hitab.teams.hierarchy.controller_vocabulary`).
        library: the top level's library (:func:`team_library`).
        trainee, bindings, base_version, session_id: as for :class:`TrainingSession`.
    """

    def __init__(
        self,
        team: Hierarchy,
        draft: Automaton,
        *,
        library: Library,
        trainee: int = 0,
        bindings: Mapping[str, str] | None = None,
        base_version: int | None = None,
        session_id: int | None = None,
    ) -> None:
        self.team = team
        super().__init__(
            top_world(team),
            draft,
            library=library,
            trainee=trainee,
            bindings=bindings,
            base_version=base_version,
            session_id=session_id,
        )

    @classmethod
    def reopen_on(
        cls, team: Hierarchy, library: Library, session_id: int, *, trainee: int = 0
    ) -> TeamSession:
        """Continue a stored session on a (freshly built) team."""
        draft = library.session_draft(session_id)
        return cls(team, draft, library=library, trainee=trainee, session_id=session_id)

    @property
    def level(self) -> int:
        return self.team.n_levels

    @property
    def base_world(self) -> World:
        return self.team.world

    @property
    def agents_runtime(self) -> Runtime:
        return self.team.runtimes[0]

    def trainee_agents(self) -> IntArray:
        if not self.team.layers:
            return super().trainee_agents()
        out: IntArray = self.team.layers[-1].leaves[self.trainee].copy()
        return out

    def member_of(self, agent: int) -> int:
        if not self.team.layers:
            return super().member_of(agent)
        leaves = self.team.layers[-1].leaves
        if not 0 <= agent < leaves.size:
            raise HitabError(f"agent index must be in [0, {leaves.size}), got {agent}")
        return int(np.flatnonzero((leaves == agent).any(axis=1))[0])

    def _make_runtime(self) -> VectorisedRuntime:
        rt = self.team.start(self._root, self.catalog)
        if not isinstance(rt, VectorisedRuntime):
            raise HitabError("training needs the vectorised runtime at the top level")
        return rt

    def _advance(self, forced: IntArray | None) -> StepRecord:
        return self._rt.record(self.team.step(forced))

    def reset_world(self, world: World) -> None:
        """Put the same team over another world of the agents (e.g. a fresh one with another
        seed): the levels are built again and every agent and controller restarts.

        Raises:
            HitabError: a world of another kind or size.
        """
        if world.name != self.team.world.name:
            raise HitabError(
                f"reset_world needs a {self.team.world.name!r} world, got {world.name!r}"
            )
        team = self.team.on_world(world)
        if self.trainee >= top_world(team).n_agents:
            raise HitabError(
                f"the trainee is member {self.trainee}, the new team's top level has "
                f"{top_world(team).n_agents}"
            )
        self.team = team
        self.world = top_world(team)
        self.restart()

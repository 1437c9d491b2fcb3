"""Training the top level of a running agent hierarchy with the ordinary training session.

A controller is trained exactly as an agent is (design section 4, dissertation section 7.1):
the demonstrator chooses the controller's state, examples are recorded on every change, and
the subordinates follow the states it enters. :class:`HierarchySession` is a
:class:`~hitab.training.session.TrainingSession` whose "world" is the hierarchy's top
:class:`~hitab.teams.hierarchy.ControllerLayer` and whose step moves the whole hierarchy: the
levels below run their (already trained) automata as commanded, the agents act, the world
advances. Everything else (recording, undo, testing, trimming, saving, reopening) is the agent
session's, unchanged.

Its library is the controller level's, keyed ``"<world>:L<level>"``
(:meth:`ControllerLayer.library_name`): controller automata never mix with the agents'.
"""

from __future__ import annotations

from collections.abc import Mapping

from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.model.features import IntArray
from hitab.model.world import World
from hitab.runtime.base import StepRecord
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.teams.hierarchy import Hierarchy
from hitab.training.library import Library
from hitab.training.session import TrainingSession
from hitab.training.storage import Database


def controller_library(db: Database, hierarchy: Hierarchy) -> Library:
    """The library of the hierarchy's top controller level in ``db``."""
    if not hierarchy.layers:
        raise HitabError("a hierarchy without controllers has no controller library")
    top = hierarchy.layers[-1]
    return Library(db, top.library_name(), vocabulary=top.vocab)


class HierarchySession(TrainingSession):
    """A training session for controller ``trainee`` of the top level of ``hierarchy``.

    Args:
        hierarchy: a hierarchy built without a top automaton (``Hierarchy(..., top=None)``);
            the session starts it with the automaton being trained.
        draft: the controller automaton's structure; its behavior states are wrappers of the
            level below (see :func:`~hitab.teams.hierarchy.controller_vocabulary`).
        library: the top level's library (:func:`controller_library`).
        trainee: the controller trained.
        bindings, base_version, session_id: as for :class:`TrainingSession`.
    """

    def __init__(
        self,
        hierarchy: Hierarchy,
        draft: Automaton,
        *,
        library: Library,
        trainee: int = 0,
        bindings: Mapping[str, str] | None = None,
        base_version: int | None = None,
        session_id: int | None = None,
    ) -> None:
        if not hierarchy.layers:
            raise HitabError("HierarchySession trains controllers: the hierarchy has none")
        self.hierarchy = hierarchy
        super().__init__(
            hierarchy.layers[-1],
            draft,
            library=library,
            trainee=trainee,
            bindings=bindings,
            base_version=base_version,
            session_id=session_id,
        )

    @classmethod
    def reopen_on(
        cls, hierarchy: Hierarchy, library: Library, session_id: int, *, trainee: int = 0
    ) -> HierarchySession:
        """Continue a stored controller session on a (freshly built) hierarchy."""
        draft = cls.stored_draft(library, session_id)
        return cls(hierarchy, draft, library=library, trainee=trainee, session_id=session_id)

    def _make_runtime(self) -> VectorisedRuntime:
        rt = self.hierarchy.start(self._root, self.catalog)
        if not isinstance(rt, VectorisedRuntime):
            raise HitabError("training needs the vectorised runtime at the top level")
        return rt

    def _advance(self, forced: IntArray | None) -> StepRecord:
        return self._rt.record(self.hierarchy.step(forced))

    def reset_hierarchy(self, hierarchy: Hierarchy) -> None:
        """Swap in a freshly built hierarchy (another seed); every agent and controller restarts.

        Raises:
            HitabError: the new hierarchy's top level has another size or library.
        """
        if not hierarchy.layers or hierarchy.layers[-1].library_name() != self.library.world:
            raise HitabError("reset_hierarchy needs a hierarchy with the same top level")
        if hierarchy.layers[-1].n_agents != self.world.n_agents:
            raise HitabError(
                f"the new top level has {hierarchy.layers[-1].n_agents} controllers, expected "
                f"{self.world.n_agents}"
            )
        self.hierarchy = hierarchy
        self.world = hierarchy.layers[-1]
        self.restart()

    def reset_world(self, world: World) -> None:
        """Not available: a controller's world is the hierarchy (use :meth:`reset_hierarchy`)."""
        raise HitabError("a controller session resets its hierarchy, not a world")

"""Box-foraging teams: the automata of a team (trained or hand-coded) and the hierarchies.

:class:`ForagingBehaviors` holds every automaton a foraging team runs, the agents' library and
the controllers' ``control-forage-1`` and ``control-forage-2`` (the automaton of every level
>= 2, renamed per level by :func:`~hitab.domains.foraging.teachers.for_level`), either trained
(:mod:`hitab.domains.foraging.training`) or hand-coded (the scripts' drafts, their rules
installed as the transitions). :func:`build_hierarchy` arranges a world's agents under any
number of controller levels running them; :func:`trainer_team` is the team the trainer offers.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from hitab.domains.foraging.design import LEGACY, Design
from hitab.domains.foraging.fields import trainer_world
from hitab.domains.foraging.teachers import (
    AGENT_SCRIPTS,
    control_forage_1_draft,
    control_forage_name,
    control_forage_upper_draft,
    controller_scripts,
    controller_spec,
    for_level,
)
from hitab.domains.foraging.world import Foraging
from hitab.domains.spec import SavedFn
from hitab.model.automaton import Automaton, Catalog, State, StateKind, Vocabulary
from hitab.model.document import automaton_from_dict, automaton_to_dict
from hitab.runtime.base import Runtime
from hitab.runtime.policies import Script, install_hand_coded
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.teams.hierarchy import Hierarchy, LibraryFn
from hitab.training.library import SampleCounts

AGENT_ORDER = ("wander", "goto", "return-with-box", "join", "forage")
"""The agents' automata in training (and dependency) order."""


@dataclass(frozen=True)
class ForagingBehaviors:
    """The automata of a foraging team: trained, or hand-coded (drafts plus scripts).

    Attributes:
        agents: the agents' library, dependencies first (:data:`AGENT_ORDER`).
        level1: ``control-forage-1``.
        upper: ``control-forage-2``, the automaton of every level >= 2 (renamed per level).
        counts: sample counts of each trained automaton by name (empty when hand-coded).
        hand_coded: True when the transitions are the scripts' rules, not learned.
        design: the controllers' design the automata were made for (it also chooses the
            controllers' ``someone-needs-help``).
    """

    agents: tuple[Automaton, ...]
    level1: Automaton
    upper: Automaton
    counts: Mapping[str, SampleCounts] = field(default_factory=dict)
    hand_coded: bool = False
    design: Design = field(default_factory=Design)

    @property
    def label(self) -> str:
        """``"trained"`` or ``"hand-coded"``."""
        return "hand-coded" if self.hand_coded else "trained"

    def agent_catalog(self) -> Catalog:
        """The agents' vocabulary and library."""
        return Catalog(Foraging.VOCABULARY, self.agents)

    def controller_libraries(self, levels: int) -> list[list[Automaton]]:
        """Each controller level's library, level 1 first."""
        libs = [[self.level1]]
        libs += [[for_level(self.upper, k)] for k in range(2, levels + 1)]
        return libs[:levels]

    def scripts(self, levels: int) -> tuple[Script, ...]:
        """The scripts whose rules replace the transitions when hand-coded."""
        return (*AGENT_SCRIPTS, *controller_scripts(levels, self.design))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form (the automata as ``hitab.automaton/1`` objects, with their examples)."""
        return {
            "hand_coded": self.hand_coded,
            "agents": [automaton_to_dict(a) for a in self.agents],
            "level1": automaton_to_dict(self.level1),
            "upper": automaton_to_dict(self.upper),
            "counts": {k: [c.total, c.provided] for k, c in self.counts.items()},
            "design": self.design.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ForagingBehaviors:
        """Inverse of :meth:`to_dict`. A file without ``design`` was saved before the design
        options existed, and so was made with :data:`~hitab.domains.foraging.design.LEGACY`."""
        agents = [automaton_from_dict(a) for a in d["agents"]]
        known = {a.name for a in agents}
        # The object form names what a state runs; whether that is an automaton is resolved
        # against the library (as hitab.model.document.parse does). Controller states run
        # wrappers, which are basic behaviors.
        agents = [
            a.replace(
                states=tuple(
                    State(s.name, StateKind.AUTOMATON, s.run)
                    if s.run is not None and s.run.name in known
                    else s
                    for s in a.states
                )
            )
            for a in agents
        ]
        return cls(
            tuple(agents),
            automaton_from_dict(d["level1"]),
            automaton_from_dict(d["upper"]),
            {k: SampleCounts(int(v[0]), int(v[1])) for k, v in d["counts"].items()},
            bool(d["hand_coded"]),
            Design.from_dict(d["design"]) if "design" in d else LEGACY,
        )


def hand_coded_behaviors(design: Design | None = None) -> ForagingBehaviors:
    """The hand-coded team: the scripts' drafts, run by the scripts' rules."""
    d = design or Design()
    return ForagingBehaviors(
        tuple(s.draft for s in AGENT_SCRIPTS),
        control_forage_1_draft(d),
        control_forage_upper_draft(2, d),
        {},
        True,
        d,
    )


def build_hierarchy(
    world: Foraging,
    behaviors: ForagingBehaviors,
    branching: Sequence[int] = (),
    *,
    runtime: type[Runtime] = VectorisedRuntime,
) -> Hierarchy:
    """The world's agents under ``len(branching)`` controller levels running ``behaviors``.

    With no levels every agent runs ``forage`` on its own; otherwise the top level runs
    ``control-forage-N`` and every level below is commanded from above.
    """
    levels = len(branching)
    h = Hierarchy(
        world,
        behaviors.agent_catalog(),
        agent_root="forage",
        branching=tuple(branching),
        top=control_forage_name(levels) if levels else None,
        controller_libraries=behaviors.controller_libraries(levels),
        specs=[controller_spec(behaviors.design)] * levels,
        runtime=runtime,
    )
    if behaviors.hand_coded:
        install_hand_coded(h.runtimes, behaviors.scripts(levels))
    return h


def _merge(builtin: Sequence[Automaton], saved: Sequence[Automaton]) -> list[Automaton]:
    """``builtin`` with ``saved`` added; a saved automaton replaces a built-in of its name."""
    mine = {a.name for a in saved}
    return [*(a for a in builtin if a.name not in mine), *saved]


def trainer_team(
    n_agents: int, seed: int, branching: tuple[int, ...], saved: SavedFn | None = None
) -> Hierarchy:
    """A foraging team under ``len(branching) >= 1`` controller levels, top open, for training
    its top level.

    The levels below the top run the hand-coded foraging (chapter 7) plus what the user saved
    in their libraries (``saved``): an automaton trained at level ``k`` can be commanded by a
    controller trained at level ``k + 1``, as the dissertation trains hierarchies bottom-up. A
    saved automaton replaces the built-in of the same name (which then runs as trained, not
    hand-coded). The field is :func:`~hitab.domains.foraging.fields.trainer_world`'s.
    """
    behaviors = hand_coded_behaviors()
    levels = len(branching)
    world = trainer_world(n_agents, seed)
    replaced: set[str] = set()

    def level(k: int, builtin: Sequence[Automaton]) -> LibraryFn:
        def read(vocab: Vocabulary) -> list[Automaton]:
            # The top level's library is the training session's own.
            mine = list(saved(k, vocab)) if saved is not None and k < levels else []
            replaced.update(a.name for a in mine)
            return _merge(builtin, mine)

        return read

    agents = level(0, behaviors.agents)(Foraging.VOCABULARY)
    h = Hierarchy(
        world,
        Catalog(Foraging.VOCABULARY, agents),
        branching=branching,
        controller_libraries=[
            level(k, lib) for k, lib in enumerate(behaviors.controller_libraries(levels), 1)
        ],
        specs=[controller_spec(behaviors.design)] * levels,
    )
    scripts = [s for s in behaviors.scripts(levels) if s.name not in replaced]
    h.on_start.append(lambda runtimes: install_hand_coded(runtimes, scripts))
    return h


__all__ = [
    "AGENT_ORDER",
    "ForagingBehaviors",
    "build_hierarchy",
    "hand_coded_behaviors",
    "trainer_team",
]

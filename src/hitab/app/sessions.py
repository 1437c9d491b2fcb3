"""Which session the trainer trains, and the library it saves to.

:class:`Sessions` resumes the last session when the trainer starts, and handles the messages
that change the session (``new_session``, ``continue``, ``open_session``), say what a new one
may use (``palette``) and move automata in and out of the library (``save``, ``export``,
``import``, and ``train_lesson``: a lesson of the world's curriculum teaches one, through the
domain's :meth:`~hitab.domains.spec.DomainSpec.train` as ``hitab train`` does). What it changes
is the :class:`~hitab.app.trainer.Trainer`'s state; the settings and teams it records go through the
trainer's :class:`~hitab.app.store.Store`.

**Choices** (documented in docs/trainer.md):

- Every session trains the top level of a team (:class:`~hitab.teams.session.TeamSession`):
  the agents themselves when the structure is flat. A trainee in a hierarchy (``structure``
  such as ``5`` or ``5x5`` and ``level`` >= 1) is a controller; its states are wrappers over
  the level below's library automata.
- A session that cannot be reopened at start is left in the database as it is, and a new one
  is started beside it (the demonstrator is told).
- Every change of session goes through :meth:`Sessions.use_session`: not distributed, and
  bootstrapped from its own round 0 when the checkbox is on.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from hitab.app import protocol as p
from hitab.app.drafts import draft_from
from hitab.app.settings import MAX_AGENTS, Team
from hitab.app.views import controllers_only, palette
from hitab.domains import all_domains, get_domain
from hitab.errors import HitabError
from hitab.teams.hierarchy import Hierarchy, parse_structure
from hitab.teams.session import TeamSession, team_library
from hitab.training.library import Library

if TYPE_CHECKING:  # the trainer holds its parts: they name it only in annotations
    from hitab.app.trainer import Reply, Trainer

__all__ = ["Sessions"]


def _structure(text: str, level: int) -> tuple[int, ...]:
    """The structure ``text`` names, whose top level must be ``level``."""
    structure = parse_structure(text)
    if level != len(structure):
        raise HitabError(
            f"the trainer trains the top level of a team: structure {text!r} has "
            f"{len(structure)} controller level(s), so level must be {len(structure)}, "
            f"got {level}"
        )
    return structure


class Sessions:
    """The messages that choose the session, and those that use its library.

    Args:
        trainer: the trainer whose session this chooses.
    """

    def __init__(self, trainer: Trainer) -> None:
        self.trainer = trainer

    def resume_or_start(self, world: str) -> None:
        """Reopen the session the settings name (else the newest of a known world), or start a
        session of ``world``."""
        t = self.trainer
        settings = t.store.load_settings()
        sessions = t.db.sessions()
        rows = [r for r in sessions if r.id == settings.session]
        known = all_domains()
        rows = rows or [r for r in sessions if r.world in known]
        if rows:
            row = rows[-1]
            mine = settings.session == row.id
            agents = settings.agents if mine else 1
            structure = settings.structure if mine else ()
            t.seed = settings.seed if mine else 0
            try:
                t.session = self._reopen(row.id, row.world, agents, structure)
                return
            except HitabError as e:
                # An unreadable session must not stop the trainer, nor be lost: it stays in the
                # database as it is, and the demonstrator is told.
                t.notices.append(
                    f"session {row.id} ({row.name!r}, world {row.world!r}) could not be reopened "
                    f"and was left in the database as it is: {e}. A new session was started."
                )
        self._new_default(world)

    def _new_default(self, world: str) -> None:
        t = self.trainer
        spec = get_domain(world)
        t.structure = ()
        team = self._team(world, 1, ())
        t.session = TeamSession(team, spec.default_draft(), library=team_library(t.db, team))
        t.save_settings()

    def _reopen(
        self, session_id: int, key: str, agents: int, structure: tuple[int, ...]
    ) -> TeamSession:
        t = self.trainer
        agents = max(1, min(agents, MAX_AGENTS))
        team = self._team(key.split(":")[0], agents, structure)
        t.structure = structure
        return TeamSession.reopen_on(team, team_library(t.db, team), session_id)

    def _team(self, world: str, agents: int, structure: tuple[int, ...]) -> Hierarchy:
        """The team a session of ``world`` trains in, at the trainer's seed."""
        return self.trainer.store.new_team(world, agents, self.trainer.seed, structure)

    def use_session(self, session: TeamSession) -> list[Reply]:
        """Train ``session`` from now on: not distributed, bootstrapped from round 0 if the
        checkbox is on (a team of one agent turns it off, and the demonstrator is told)."""
        t = self.trainer
        t.session = session
        t.distributed = False
        off = t.bootstrap and session.world.n_agents < 2
        t.bootstrap = t.bootstrap and not off
        t.demonstration.start_bootstrap()
        t.save_settings()
        replies = t.new_session_reply()
        if off:
            info = "bootstrapping is off: this team has one agent"
            replies.append(("me", {"type": "info", "message": info}))
        return replies

    def _on_new_session(self, msg: p.NewSession) -> list[Reply]:
        t = self.trainer
        structure = _structure(msg.structure, msg.level)
        team = self._team(msg.world, msg.agents, structure)
        library = team_library(t.db, team)
        draft = draft_from(msg, library.catalog())
        t.structure = structure
        return self.use_session(TeamSession(team, draft, library=library))

    def _on_continue(self, msg: p.Continue) -> list[Reply]:
        t = self.trainer
        s = t._require()
        world = s.base_world
        agents = world.n_agents if t.structure else msg.agents
        team = self._team(world.name, agents, t.structure)
        library = team_library(t.db, team)
        version = library.latest_version(msg.name)
        return self.use_session(
            TeamSession(team, library.get(msg.name), library=library, base_version=version)
        )

    def _on_open_session(self, msg: p.OpenSession) -> list[Reply]:
        t = self.trainer
        row = t.db.session(msg.id)  # a missing id: an error naming it
        world, _, level = row.world.partition(":L")
        if world not in all_domains():
            raise HitabError(
                f"session {msg.id} trains in world {world!r}, which this trainer does not "
                f"offer (known: {', '.join(sorted(all_domains()))})"
            )
        team = t.store.team_of(msg.id)
        if team is None:
            if level:
                raise HitabError(
                    f"session {msg.id} trains a level-{level} controller, but its team's "
                    "structure was not recorded (an older trainer made it); start a new "
                    "session with that structure instead"
                )
            team = Team(1, ())
        return self.use_session(self._reopen(msg.id, row.world, team.agents, team.structure))

    def _on_palette(self, msg: p.Palette) -> list[Reply]:
        structure = _structure(msg.structure, msg.level)
        # The smallest team of that structure: what the trainee may use does not depend on
        # the team's size.
        agents = math.prod(structure)
        if agents > MAX_AGENTS:
            raise HitabError(
                f"structure {msg.structure!r} needs at least {agents} agents, the limit is "
                f"{MAX_AGENTS}"
            )
        team = self.trainer.store.new_team(msg.world, agents, 0, structure)
        return [("me", {"type": "palette", "palette": self._palette(msg.world, team)})]

    def _palette(self, world: str, team: Hierarchy) -> dict[str, Any]:
        store = self.trainer.store
        level = team.n_levels
        saved = [
            {
                e.name: e.version
                for e in store.library(world, j, team.catalogs[j].vocabulary).entries()
            }
            for j in range(level)
        ]
        structure = "x".join(map(str, team.branching)) or "flat"
        out = palette(team, team_library(store.db, team), saved, world=world, structure=structure)
        if not level:
            mine = [e.name for e in Library(store.db, get_domain(world).world).entries()]
            out["controllers_only"] = controllers_only(get_domain(world), mine)
        return out

    def _on_save(self, msg: p.Save) -> list[Reply]:
        saved = self.trainer._require().save(msg.name)
        info = (
            f"saved {saved.automaton.name} v{saved.version} ({saved.counts.total} examples, "
            f"{saved.counts.provided} provided)"
        )
        return [*self.trainer.library_reply(), ("me", {"type": "info", "message": info})]

    def _on_export(self, msg: p.Export) -> list[Reply]:
        doc = self.trainer._require().library.export(msg.name)
        return [("me", {"type": "exported", "name": msg.name, "document": doc})]

    def _on_import(self, msg: p.Import) -> list[Reply]:
        done = self.trainer._require().library.import_document(msg.document)
        names = ", ".join(f"{i.name} v{i.version}" for i in done) or "nothing new"
        reply = ("me", {"type": "info", "message": f"imported {names}"})
        return [*self.trainer.library_reply(), reply]

    def _on_train_lesson(self, msg: p.TrainLesson) -> list[Reply]:
        t = get_domain(msg.world).train(self.trainer.db, seed=msg.seed, lessons=[msg.lesson])
        info = {"type": "info", "message": f"taught {t[msg.lesson].describe()}"}
        return [*self.trainer.library_reply(), ("me", info)]

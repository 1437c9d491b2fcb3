"""The trainer's server-side state: one world, one training session, the library.

:class:`Trainer` turns validated client messages (:mod:`hitab.app.protocol`) into calls on a
:class:`~hitab.training.session.TrainingSession` and answers with JSON-able messages. It knows
nothing about HTTP: the server (:mod:`hitab.app.server`) feeds it messages and time, and streams
what it returns. Everything a demonstrator records goes to the SQLite database as it happens (the
session acknowledges an example only once it is committed), so a page reload or a server restart
resumes the last session with its examples.

The trainer holds the state every page sees (the session, its team's structure, the seed, the
speed, whether the world runs or is distributed or bootstrapped) and builds what the pages are
shown of it (``hello``, the session view, the frame), and answers the messages that ask to be
shown something again (``refresh``, ``sessions``, ``library``). The other messages are handled
by its parts, each a group of handlers over that state (a message of type ``t`` by the one part
with an ``_on_t`` method):

- :class:`~hitab.app.stream.Stream`: the world in time (pause, resume, step, speed, reset, drag);
- :class:`~hitab.app.demonstration.Demonstration`: the demonstrator training, testing and
  correcting the trainee, its examples, and distributing what it learned (bootstrap);
- :class:`~hitab.app.sessions.Sessions`: which session is trained (resumed, new, continued,
  opened), the palette of a new one, and the library (save, export, import).

What the trainer keeps for itself (the database and its lock, the page's settings, each
session's team) is its :class:`~hitab.app.store.Store`. What a world offers, how it is drawn and
which teams it has come from its domain (:mod:`hitab.domains`): nothing here is per world.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel

from hitab.app import protocol as p
from hitab.app.demonstration import Demonstration
from hitab.app.notices import Notices
from hitab.app.sessions import Sessions
from hitab.app.settings import MAX_AGENTS, SETTINGS_KEY, Settings
from hitab.app.shown import Shown
from hitab.app.store import Store
from hitab.app.stream import STEP_SLICE, Stream
from hitab.app.views import (
    colouring,
    controllers_of,
    rounded,
    sessions_list,
    world_info,
)
from hitab.domains import all_domains
from hitab.errors import HitabError
from hitab.learn.fitting import fit_transitions
from hitab.learn.render import edge_counts, graph_lines, rule_lines
from hitab.model.automaton import START
from hitab.model.world import World
from hitab.teams.session import TeamSession
from hitab.training.bootstrap import Bootstrap
from hitab.training.session import Mode

__all__ = ["MAX_AGENTS", "SETTINGS_KEY", "STEP_SLICE", "Reply", "Settings", "Trainer"]

Reply = tuple[str, dict[str, Any]]
"""``("all" | "me", message)``: broadcast to every page, or answer the sender only."""

MAX_LISTED_SESSIONS = 50
"""Sessions the page's list shows (the newest)."""


class Trainer:
    """Server-side state of the web trainer.

    Args:
        db_path: the SQLite database (created if missing).
        default_world: the world of the session created when the database has none.
    """

    def __init__(self, db_path: Path | str, *, default_world: str = "testbed") -> None:
        self.notices = Notices()
        """Problems met (an unreadable session, ignored settings, damaged rows skipped, a
        database file removed), each once: in every page's ``hello`` and in the log."""
        self.store = Store(db_path, self.notices)
        self.db = self.store.db
        self.paused = True
        self.speed = 20.0
        self.frame_dirty = True
        self.bootstrap = False
        """Whether the bootstrap checkbox is on."""
        self.boot: Bootstrap | None = None
        """The session's bootstrapping while the checkbox is on."""
        self.distributed = False
        self.seed = 0
        self.session: TeamSession | None = None
        self.structure: tuple[int, ...] = ()
        self._shown = Shown()
        self.stream = Stream(self)
        self.demonstration = Demonstration(self)
        self.sessions = Sessions(self)
        self.sessions.resume_or_start(default_world)
        self.take_notices()

    def close(self) -> None:
        """Release the database and its lock."""
        self.store.close()

    def save_settings(self) -> None:
        """Record the page's settings and the session's team (what a restart rebuilds)."""
        if self.session is None:
            return
        agents = self.base_world().n_agents
        self.store.save_settings(Settings(self.session.id, agents, self.seed, self.structure))

    def take_notices(self) -> list[str]:
        """The notices met since the last call, each logged once (:mod:`hitab.app.notices`)."""
        return self.notices.take(self.db)

    # -- views ----------------------------------------------------------------------------------

    def _require(self) -> TeamSession:
        if self.session is None:
            raise HitabError("no training session: create one first")
        return self.session

    def base_world(self) -> World:
        """The world the agents live in (for a controller session, under the hierarchy)."""
        return self._require().base_world

    @property
    def level(self) -> int:
        """The trainee's level: 0 for agents, k for level-k controllers."""
        return len(self.structure)

    def hello(self) -> dict[str, Any]:
        """The first message a page gets."""
        return {
            "type": "hello",
            "notices": list(self.notices),
            "worlds": [world_info(spec) for _, spec in sorted(all_domains().items())],
            "session": self.session_view(),
            "team": self.team_view(),
            "library": self.library_items(),
            "sessions": self.sessions_items(),
            "speed": self.speed,
        }

    def library_items(self) -> list[dict[str, Any]]:
        """The current world's library: name, version and sample counts of each automaton."""
        if self.session is None:
            return []
        return [
            {
                "name": e.name,
                "version": e.version,
                "total": e.counts.total,
                "provided": e.counts.provided,
                "states": e.states,
            }
            for e in self.session.library.entries()
        ]

    def sessions_items(self) -> list[dict[str, Any]]:
        """The stored sessions to return to, newest first (at most :data:`MAX_LISTED_SESSIONS`)."""
        rows = self.db.sessions()[-MAX_LISTED_SESSIONS:]
        live = self.db.example_counts([r.id for r in rows])
        current = self.session.id if self.session is not None else None
        return sessions_list(rows, live, current, set(all_domains()))

    def session_view(self) -> dict[str, Any] | None:
        """The session's structure, examples, graph and rules."""
        s = self.session
        if s is None:
            return None
        a = s.automaton
        rules = ""
        if s.mode is Mode.TESTING:
            rules = "\n".join(rule_lines(a, fit_transitions(s.catalog, a)))
        counts = s.counts
        return {
            "id": s.id,
            "world": self.base_world().name,
            "name": a.name,
            "mode": str(s.mode),
            "level": self.level,
            "structure": "x".join(map(str, self.structure)) or "flat",
            "agents": self.base_world().n_agents,
            "trainee": s.trainee,
            "bootstrap": self.bootstrap,
            "states": [
                {
                    "name": st.name,
                    "kind": st.kind.value,
                    "run": str(st.run) if st.run else None,
                    "one_shot": st.name != START and s.one_shot(st.name),
                }
                for st in a.states
            ],
            "features": [str(f) for f in a.features],
            "available": [str(f) for f in s.feature_refs],
            "examples": [
                {
                    "id": r.id,
                    "from": r.example.from_state,
                    "to": r.example.to_state,
                    "provided": r.example.provided,
                    "values": dict(r.example.values),
                }
                for r in s.examples
            ],
            "counts": {"total": counts.total, "provided": counts.provided},
            "graph": {
                "edges": [list(e) for e in edge_counts(a)],
                "text": graph_lines(a),
            },
            "warnings": [
                f"no example leaves {name!r}: once there, the trainee stays for ever"
                for name in s.dead_ends()
            ],
            "rules": rules,
        }

    def frame(self) -> dict[str, Any]:
        """The live picture: world snapshot, the trainee's state, stack and features, and what
        each agent is coloured by (:func:`~hitab.app.views.colouring`)."""
        self.frame_dirty = False
        s = self.session
        if s is None:
            return {"type": "frame", "t": 0, "world": None, "speed": self.speed}
        world = self.base_world()
        leaves = s.trainee_agents()
        group = leaves.tolist() if s.level and len(leaves) <= 125 else []
        return {
            "type": "frame",
            "t": world.t,
            "world": rounded(world.scene()),
            "group": group,
            "state": s.state,
            "stack": s.stack,
            "features": s.features(),
            "mode": str(s.mode),
            "paused": self.paused,
            "speed": self.speed,
            "trainee": s.trainee,
            "level": self.level,
            "colours": colouring(s),
        }

    def session_message(self) -> dict[str, Any]:
        """The ``session`` message every page is sent: the examples as a diff against the last
        one (:mod:`hitab.app.shown`)."""
        return self._shown.message(self.session_view())

    def team_view(self) -> dict[str, Any] | None:
        """The session's team, which stays as it is all session long: per controller level,
        each agent's controller (sent once, not with every session message)."""
        if self.session is None:
            return None
        return {"session": self.session.id, "controllers_of": controllers_of(self.session.team)}

    # -- messages and time ----------------------------------------------------------------------

    def handle(self, msg: BaseModel) -> list[Reply]:
        """Carry out one validated client message and say what to send back.

        A message of type ``t`` is handled by the ``_on_t`` method of the trainer itself (the
        messages that ask to be shown something again) or of the one part that has it.
        """
        name = f"_on_{getattr(msg, 'type', '')}"
        for part in (self, self.stream, self.demonstration, self.sessions):
            handler = getattr(part, name, None)
            if handler is not None:
                out: list[Reply] = handler(msg)
                return out
        raise HitabError(f"message type {msg.__class__.__name__} is not handled")

    def _on_refresh(self, msg: p.Refresh) -> list[Reply]:
        return [("me", {"type": "session", "session": self.session_view()})]

    def _on_sessions(self, msg: p.ListSessions) -> list[Reply]:
        return [("me", {"type": "sessions", "items": self.sessions_items()})]

    def _on_library(self, msg: p.ListLibrary) -> list[Reply]:
        return [("me", {"type": "library", "items": self.library_items()})]

    def tick(self, dt: float) -> bool:
        """Advance the world for ``dt`` seconds of wall time (:meth:`Stream.tick`).

        Returns:
            whether the session view changed.
        """
        return self.stream.tick(dt)

    def session_reply(self) -> list[Reply]:
        """The session changed: every page gets it, and a frame."""
        self.frame_dirty = True
        return [("all", self.session_message()), ("all", self.frame())]

    def library_reply(self) -> list[Reply]:
        """The library changed: its listing (the page asks for its palette again)."""
        return [("all", {"type": "library", "items": self.library_items()})]

    def new_session_reply(self) -> list[Reply]:
        """What every page needs when the session is another one: its team, its library and
        the list of sessions follow it."""
        return [
            ("all", {"type": "team", "team": self.team_view()}),
            *self.session_reply(),
            *self.library_reply(),
            ("all", {"type": "sessions", "items": self.sessions_items()}),
        ]

"""The trainer's server-side state: one world, one training session, the library.

:class:`Trainer` turns validated client messages (:mod:`hitab.app.protocol`) into calls on a
:class:`~hitab.training.session.TrainingSession` and answers with JSON-able messages. It knows
nothing about HTTP: the server (:mod:`hitab.app.server`) feeds it messages and time, and streams
what it returns. Everything a demonstrator records goes to the SQLite database as it happens (the
session acknowledges an example only once it is committed), so a page reload or a server restart
resumes the last session with its examples.

**Choices** (documented in docs/trainer.md):

- Other agents of the trainee's level are held in ``start`` until *distribute* is pressed; from
  then on they run the session's learned automaton. With *bootstrap* on they always run it, and
  every switch to testing updates what they run (behavior bootstrapping, chapter 6).
- A trainee in a hierarchy (``structure`` such as ``5`` or ``5x5`` and ``level`` >= 1) is a
  controller; its states are wrappers over the level below's library automata.
- Every session trains the top level of a team (:class:`~hitab.teams.session.TeamSession`):
  the agents themselves when the structure is flat. What a world offers, how it is drawn and
  which teams it has come from its domain (:mod:`hitab.domains`): nothing here is per world.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel

from hitab.app import protocol as p
from hitab.domains import DomainSpec, all_domains, get_domain
from hitab.errors import HitabError
from hitab.learn.fitting import fit_transitions
from hitab.learn.render import graph_lines
from hitab.model.automaton import (
    Automaton,
    ClassifierSpec,
    State,
    StateKind,
    Vocabulary,
)
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.teams.hierarchy import Hierarchy, parse_structure
from hitab.teams.session import TeamSession, team_library
from hitab.training.library import Library
from hitab.training.session import Mode
from hitab.training.storage import Database, DatabaseLock

Reply = tuple[str, dict[str, Any]]
"""``("all" | "me", message)``: broadcast to every page, or answer the sender only."""

MAX_AGENTS = 5_000
STEP_SLICE = 0.008
"""Longest a single tick may spend stepping the world, in seconds (see :meth:`Trainer.tick`)."""


def _rounded(obj: Any) -> Any:
    """Snapshots with floats rounded to 3 decimals: a quarter of the bytes on the wire."""
    if isinstance(obj, float):
        return round(obj, 3) if math.isfinite(obj) else None
    if isinstance(obj, list):
        return [_rounded(v) for v in obj]
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    return obj


def world_info(spec: DomainSpec) -> dict[str, Any]:
    """What the page needs to offer a domain: its vocabulary, its drawing, its draft."""
    v = spec.vocabulary

    def ref(name: str, params: tuple[str, ...]) -> str:
        return f"{name}({', '.join(params)})" if params else name

    draft = spec.default_draft()
    return {
        "name": spec.name,
        "summary": spec.summary,
        "behaviors": [ref(b.name, b.params) for b in v.behaviors.values()],
        "features": [ref(f.name, f.params) for f in v.features.values()],
        "targets": sorted(v.targets),
        "drawing": spec.world.drawing.to_dict(),
        "controllers": spec.team is not None,
        "draft": {
            "states": [
                {"name": st.name, "run": str(st.run) if st.run else None, "kind": st.kind.value}
                for st in draft.states
                if st.name != "start"
            ],
            "features": [str(f) for f in draft.features],
        },
    }


SETTINGS_KEY = "trainer"
"""The key of the trainer's settings in the database's ``settings`` table."""


@dataclass(frozen=True)
class Settings:
    """The page's settings a restart needs to rebuild the same team (not part of any example).

    Attributes:
        session: the session to reopen.
        agents: agents in the team.
        seed: the world's seed.
        structure: the controller structure (``()``: a flat team).
    """

    session: int | None = None
    agents: int = 1
    seed: int = 0
    structure: tuple[int, ...] = ()

    @classmethod
    def parse(cls, raw: Any) -> Settings:
        """Validate stored settings.

        Raises:
            HitabError: a key of the wrong type or out of range (the message names it).
        """
        if not isinstance(raw, dict):
            raise HitabError(f"expected an object, got {type(raw).__name__}")

        def whole(key: str, low: int, high: int, default: int) -> int:
            value = raw.get(key, default)
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                raise HitabError(
                    f"{key!r} must be a whole number in [{low}, {high}], got {value!r}"
                )
            return value

        session = raw.get("session")
        if session is not None:
            session = whole("session", 1, 2**62, 1)
        structure = raw.get("structure", [])
        if not isinstance(structure, list) or not all(
            isinstance(b, int) and not isinstance(b, bool) and 1 <= b <= MAX_AGENTS
            for b in structure
        ):
            raise HitabError(f"'structure' must be a list of branching factors, got {structure!r}")
        return cls(
            session,
            whole("agents", 1, MAX_AGENTS, 1),
            whole("seed", 0, 2**32 - 1, 0),
            tuple(structure),
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form, as stored."""
        return {
            "session": self.session,
            "agents": self.agents,
            "seed": self.seed,
            "structure": list(self.structure),
        }


class Trainer:
    """Server-side state of the web trainer.

    Args:
        db_path: the SQLite database (created if missing).
        default_world: the world of the session created when the database has none.
    """

    def __init__(self, db_path: Path | str, *, default_world: str = "testbed") -> None:
        self.notices: list[str] = []
        """Problems met while starting (an unreadable session, ignored settings), shown on the
        page and printed by ``hitab serve``."""
        self._lock = DatabaseLock(db_path)
        try:
            self.db = Database(db_path)
        except BaseException:
            self._lock.release()
            raise
        self._legacy_settings = (
            None if str(db_path) == ":memory:" else Path(f"{db_path}.trainer.json")
        )
        self.paused = True
        self.speed = 20.0
        self._budget = 0.0
        self.frame_dirty = True
        self.bootstrap = False
        self.distributed = False
        self.seed = 0
        self.session: TeamSession | None = None
        self.structure: tuple[int, ...] = ()
        self._resume_or_start(default_world)

    # -- set-up ---------------------------------------------------------------------------------

    def _resume_or_start(self, world: str) -> None:
        settings = self._load_settings()
        sessions = self.db.sessions()
        rows = [r for r in sessions if r.id == settings.session]
        known = all_domains()
        rows = rows or [r for r in sessions if r.world in known]
        if rows:
            row = rows[-1]
            mine = settings.session == row.id
            agents = settings.agents if mine else 1
            structure = settings.structure if mine else ()
            self.seed = settings.seed if mine else 0
            try:
                self.session = self._reopen(row.id, row.world, agents, structure)
                return
            except HitabError as e:
                # An unreadable session must not stop the trainer, nor be lost: it stays in the
                # database as it is, and the demonstrator is told.
                self.notices.append(
                    f"session {row.id} ({row.name!r}, world {row.world!r}) could not be reopened "
                    f"and was left in the database as it is: {e}. A new session was started."
                )
        self._new_default(world)

    def _new_default(self, world: str) -> None:
        spec = get_domain(world)
        self.structure = ()
        team = self._team(world, 1, ())
        self.session = TeamSession(team, spec.default_draft(), library=team_library(self.db, team))
        self._save_settings()

    def _reopen(
        self, session_id: int, key: str, agents: int, structure: tuple[int, ...]
    ) -> TeamSession:
        agents = max(1, min(agents, MAX_AGENTS))
        team = self._team(key.split(":")[0], agents, structure)
        self.structure = structure
        return TeamSession.reopen_on(team, team_library(self.db, team), session_id)

    def _team(self, world: str, agents: int, structure: tuple[int, ...]) -> Hierarchy:
        """The team a session of ``world`` trains in; the top level is the trainee's."""
        return get_domain(world).new_team(
            agents, self.seed, structure, lambda k, v: self._saved(world, k, v)
        )

    def _saved(self, world: str, level: int, vocab: Vocabulary) -> list[Automaton]:
        """The latest version of every automaton the user saved for ``level`` of ``world``.

        Read afresh: sessions save through their own :class:`Library` objects.
        """
        if level == 0:
            library = Library(self.db, get_domain(world).world)
        else:
            library = Library(self.db, f"{world}:L{level}", vocabulary=vocab)
        return list(library.catalog().automata.values())

    def close(self) -> None:
        """Release the database and its lock."""
        self.db.close()
        self._lock.release()

    def _load_settings(self) -> Settings:
        """The page's settings from the database (or, once, from an older version's side file).

        Settings that do not validate are reported and replaced by the defaults.
        """
        raw = self.db.get_setting(SETTINGS_KEY)
        origin = "the database"
        legacy = self._legacy_settings
        if raw is None and legacy is not None and legacy.exists():
            origin = str(legacy)
            try:
                raw = json.loads(legacy.read_text())
            except (OSError, ValueError) as e:
                self.notices.append(f"ignored the settings file {legacy}: {e}")
                return Settings()
            self.notices.append(
                f"the trainer's settings are now kept in the database; {legacy} was read once "
                "and can be deleted"
            )
        if raw is None:
            return Settings()
        try:
            return Settings.parse(raw)
        except HitabError as e:
            self.notices.append(f"ignored the trainer's settings in {origin}: {e}")
            return Settings()

    def _save_settings(self) -> None:
        if self.session is None:
            return
        settings = Settings(
            self.session.id, self.base_world().n_agents, self.seed, tuple(self.structure)
        )
        self.db.set_setting(SETTINGS_KEY, settings.to_dict())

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
            "library": self.library_items(),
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

    def session_view(self) -> dict[str, Any] | None:
        """The session's structure, examples, graph and rules."""
        s = self.session
        if s is None:
            return None
        a = s.automaton
        rules = ""
        if s.mode is Mode.TESTING:
            lines = []
            learned = fit_transitions(s.catalog, a)
            names = list(a.state_names)
            for st in a.states:
                clf = learned.get(st.name)
                if clf is not None:
                    lines.append(f"from {st.name}:")
                    lines += [f"  {r}" for r in clf.render(names).splitlines()]
            rules = "\n".join(lines)
        edges = sorted({(e.from_state, e.to_state) for e in a.examples})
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
                {"name": st.name, "kind": st.kind.value, "run": str(st.run) if st.run else None}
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
            "graph": {"edges": [list(e) for e in edges], "text": graph_lines(a)},
            "warnings": [
                f"no example leaves {name!r}: once there, the trainee stays for ever"
                for name in s.dead_ends()
            ],
            "rules": rules,
        }

    def frame(self) -> dict[str, Any]:
        """The live picture: world snapshot, the trainee's state, stack and features."""
        self.frame_dirty = False
        s = self.session
        if s is None:
            return {"type": "frame", "t": 0, "world": None}
        world = self.base_world()
        top = s.agents_runtime.stacks()[:, 0]
        leaves = s.trainee_agents()
        group = leaves.tolist() if s.level and len(leaves) <= 125 else []
        return {
            "type": "frame",
            "t": world.t,
            "world": _rounded(world.scene()),
            "group": group,
            "state": s.state,
            "stack": s.stack,
            "features": s.features(),
            "mode": str(s.mode),
            "paused": self.paused,
            "trainee": s.trainee,
            "level": self.level,
            "top": top.tolist(),
        }

    # -- time -----------------------------------------------------------------------------------

    def _held(self) -> np.ndarray | None:
        """Agents held in start (not the trainee) until the automaton is distributed."""
        s = self._require()
        if self.bootstrap or self.distributed or s.world.n_agents == 1:
            return None
        held = np.zeros(s.world.n_agents, dtype=bool)
        held[np.arange(s.world.n_agents) != s.trainee] = True
        return held

    def _step(self) -> None:
        s = self._require()
        s.step(hold=self._held())
        self.frame_dirty = True

    def tick(self, dt: float) -> bool:
        """Advance the world for ``dt`` seconds of wall time at the current speed.

        Returns:
            whether the session view changed (the trainee's selected state can change by itself:
            a flag state returns to start).
        """
        if self.paused or self.session is None:
            self._budget = 0.0
            return False
        # Owed steps accumulate for at most a quarter of a second, and one tick steps for at
        # most STEP_SLICE seconds: when the world cannot keep up with the speed asked for, it
        # runs slower rather than starving the page of frames and answers.
        self._budget = min(self._budget + dt * self.speed, max(1.0, self.speed / 4))
        deadline = time.perf_counter() + STEP_SLICE
        while self._budget >= 1.0:
            self._step()
            self._budget -= 1.0
            if time.perf_counter() > deadline:
                break
        return False

    # -- commands -------------------------------------------------------------------------------

    def handle(self, msg: BaseModel) -> list[Reply]:
        """Carry out one validated client message and say what to send back."""
        handler = getattr(self, f"_on_{getattr(msg, 'type', '')}", None)
        if handler is None:
            raise HitabError(f"message type {msg.__class__.__name__} is not handled")
        out: list[Reply] = handler(msg)
        return out

    def _session_reply(self) -> list[Reply]:
        self.frame_dirty = True
        return [("all", {"type": "session", "session": self.session_view()}), ("all", self.frame())]

    def _on_pause(self, msg: p.Pause) -> list[Reply]:
        self.paused = True
        self.frame_dirty = True
        return [("all", self.frame())]

    def _on_resume(self, msg: p.Resume) -> list[Reply]:
        self.paused = False
        self.frame_dirty = True
        return []

    def _on_step(self, msg: p.StepN) -> list[Reply]:
        for _ in range(msg.n):
            self._step()
        return [("all", self.frame())]

    def _on_speed(self, msg: p.Speed) -> list[Reply]:
        self.speed = msg.steps_per_second
        return []

    def _on_reset(self, msg: p.Reset) -> list[Reply]:
        s = self._require()
        self.seed = msg.seed
        world = s.base_world
        s.reset_world(get_domain(world.name).new_world(world.n_agents, msg.seed))
        self._save_settings()
        return self._session_reply()

    def _on_select_agent(self, msg: p.SelectAgent) -> list[Reply]:
        s = self._require()
        index = msg.index
        if msg.level == 0:
            index = s.member_of(index)  # a click on an agent selects its controller
        elif msg.level != self.level:
            raise HitabError(f"the trainee is at level {self.level}, not {msg.level}")
        if index >= s.world.n_agents:
            raise HitabError(f"index must be below {s.world.n_agents}, got {index}")
        s.set_trainee(index)
        return self._session_reply()

    def _on_drag(self, msg: p.Drag) -> list[Reply]:
        world = self.base_world()
        kind = msg.kind if msg.kind == "agent" else world.drawing.draggable or msg.kind
        world.place(kind, msg.index, msg.x, msg.y)
        self.frame_dirty = True
        return [("all", self.frame())]

    def _on_select_state(self, msg: p.SelectState) -> list[Reply]:
        s = self._require()
        s.select(msg.state)
        if self.paused:
            # Paused, the choice would only show at the next step; take it now so the
            # demonstrator sees the agent act (examples are recorded at the selection).
            self._step()
        return self._session_reply()

    def _on_keep_doing(self, msg: p.KeepDoing) -> list[Reply]:
        self._require().keep_doing()
        return self._session_reply()

    def _on_undo(self, msg: p.Undo) -> list[Reply]:
        self._require().undo()
        return self._session_reply()

    def _on_delete_example(self, msg: p.DeleteExample) -> list[Reply]:
        self._require().delete(msg.id)
        return self._session_reply()

    def _on_set_mode(self, msg: p.SetMode) -> list[Reply]:
        self._require().mode = Mode(msg.mode)
        return self._session_reply()

    def _on_set_features(self, msg: p.SetFeatures) -> list[Reply]:
        self._require().set_features(msg.features)
        return self._session_reply()

    def _on_new_session(self, msg: p.NewSession) -> list[Reply]:
        structure = parse_structure(msg.structure)
        if msg.level != len(structure):
            raise HitabError(
                f"the trainer trains the top level of a team: structure {msg.structure!r} has "
                f"{len(structure)} controller level(s), so level must be {len(structure)}, "
                f"got {msg.level}"
            )
        team = self._team(msg.world, msg.agents, structure)
        library = team_library(self.db, team)
        states = [State("start", StateKind.START)]
        lib = library.catalog()
        for sd in msg.states:
            if sd.name == "start":
                continue
            if sd.kind is not None:
                states.append(State(sd.name, StateKind(sd.kind)))
            elif sd.run is not None:
                ref = Ref.parse(sd.run)
                states.append(State(sd.name, lib.resolve_run(ref), ref))
            else:
                raise HitabError(f"state {sd.name!r} needs 'run' or 'kind'")
        draft = Automaton(
            msg.name,
            tuple(states),
            tuple(Ref.parse(f) for f in msg.features),
            tuple(msg.params),
            classifier=ClassifierSpec(msg.classifier),
        )
        self.session = TeamSession(team, draft, library=library)
        self.structure = structure
        self.distributed = False
        self._save_settings()
        return self._session_reply()

    def _on_continue(self, msg: p.Continue) -> list[Reply]:
        s = self._require()
        world = s.base_world
        agents = world.n_agents if self.structure else msg.agents
        team = self._team(world.name, agents, self.structure)
        library = team_library(self.db, team)
        self.session = TeamSession(
            team,
            library.get(msg.name),
            library=library,
            base_version=library.latest_version(msg.name),
        )
        self.distributed = False
        self._save_settings()
        return self._session_reply()

    def _on_save(self, msg: p.Save) -> list[Reply]:
        saved = self._require().save(msg.name)
        info = (
            f"saved {saved.automaton.name} v{saved.version} ({saved.counts.total} examples, "
            f"{saved.counts.provided} provided)"
        )
        return [
            ("all", {"type": "library", "items": self.library_items()}),
            ("me", {"type": "info", "message": info}),
        ]

    def _on_library(self, msg: p.ListLibrary) -> list[Reply]:
        return [("me", {"type": "library", "items": self.library_items()})]

    def _on_export(self, msg: p.Export) -> list[Reply]:
        doc = self._require().library.export(msg.name)
        return [("me", {"type": "exported", "name": msg.name, "document": doc})]

    def _on_import(self, msg: p.Import) -> list[Reply]:
        done = self._require().library.import_document(msg.document)
        names = ", ".join(f"{i.name} v{i.version}" for i in done) or "nothing new"
        return [
            ("all", {"type": "library", "items": self.library_items()}),
            ("me", {"type": "info", "message": f"imported {names}"}),
        ]

    def _on_distribute(self, msg: p.Distribute) -> list[Reply]:
        s = self._require()
        s.learn()
        self.distributed = True
        who = "controllers" if self.level else "agents"
        return [("me", {"type": "info", "message": f"all {s.world.n_agents} {who} run it"})]

    def _on_bootstrap(self, msg: p.Bootstrap) -> list[Reply]:
        self.bootstrap = msg.on
        return self._session_reply()

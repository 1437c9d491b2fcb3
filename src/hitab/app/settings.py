"""The trainer's settings in the database: what a restart, or a return to a session, rebuilds.

Two keys of the database's ``settings`` table, each validated when read (a value of the wrong
type is reported and ignored, never trusted):

- ``trainer`` (:class:`Settings`): the current session and its team (agents, seed, structure);
- ``trainer-teams`` (:class:`Teams`): the team each session was trained in, so that the page's
  list of sessions can return to one as it was (a controller session needs its structure).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hitab.errors import HitabError

MAX_AGENTS = 5_000

SETTINGS_KEY = "trainer"
"""The key of the trainer's settings in the database's ``settings`` table."""

TEAMS_KEY = "trainer-teams"
"""The key of the sessions' teams in the database's ``settings`` table."""

MAX_TEAMS = 500
"""Sessions whose team is remembered (the newest)."""


def _whole(raw: dict[str, Any], key: str, low: int, high: int, default: int) -> int:
    value = raw.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise HitabError(f"{key!r} must be a whole number in [{low}, {high}], got {value!r}")
    return value


def _structure(raw: dict[str, Any]) -> tuple[int, ...]:
    structure = raw.get("structure", [])
    if not isinstance(structure, list) or not all(
        isinstance(b, int) and not isinstance(b, bool) and 1 <= b <= MAX_AGENTS for b in structure
    ):
        raise HitabError(f"'structure' must be a list of branching factors, got {structure!r}")
    return tuple(structure)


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
        session = raw.get("session")
        if session is not None:
            session = _whole(raw, "session", 1, 2**62, 1)
        return cls(
            session,
            _whole(raw, "agents", 1, MAX_AGENTS, 1),
            _whole(raw, "seed", 0, 2**32 - 1, 0),
            _structure(raw),
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form, as stored."""
        return {
            "session": self.session,
            "agents": self.agents,
            "seed": self.seed,
            "structure": list(self.structure),
        }


@dataclass(frozen=True)
class Team:
    """The team a session was trained in.

    Attributes:
        agents: agents in the team.
        structure: the controller structure (``()``: a flat team).
    """

    agents: int = 1
    structure: tuple[int, ...] = ()


@dataclass(frozen=True)
class Teams:
    """The team of each session, by session id (the newest :data:`MAX_TEAMS`)."""

    by_session: tuple[tuple[int, Team], ...] = ()

    def get(self, session: int) -> Team | None:
        """The team of ``session``, if it was recorded."""
        return dict(self.by_session).get(session)

    def with_team(self, session: int, team: Team) -> Teams:
        """These records with ``session``'s team set (the oldest forgotten past the limit)."""
        records = dict(self.by_session)
        records[session] = team
        return Teams(tuple(sorted(records.items()))[-MAX_TEAMS:])

    @classmethod
    def parse(cls, raw: Any) -> Teams:
        """Validate stored records: ``{"<session id>": {"agents": n, "structure": [...]}}``.

        Raises:
            HitabError: a key or value of the wrong type (the message names it).
        """
        if not isinstance(raw, dict):
            raise HitabError(f"expected an object, got {type(raw).__name__}")
        out = []
        for key, value in raw.items():
            if not (isinstance(key, str) and key.isdigit() and len(key) <= 18):
                raise HitabError(f"session ids must be whole numbers, got {key!r}")
            if not isinstance(value, dict):
                raise HitabError(f"session {key}: expected an object, got {type(value).__name__}")
            team = Team(_whole(value, "agents", 1, MAX_AGENTS, 1), _structure(value))
            out.append((int(key), team))
        return cls(tuple(sorted(out))[-MAX_TEAMS:])

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form, as stored."""
        return {
            str(i): {"agents": t.agents, "structure": list(t.structure)} for i, t in self.by_session
        }

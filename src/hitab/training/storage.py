"""Storage: one SQLite database for training sessions, their examples and the library.

SQLite through the standard library's :mod:`sqlite3` is the embedded default (design section 8):
one file, no server, atomic transactions. A file database runs in WAL mode (readers never block
the recording process) with ``synchronous=FULL``, and every recorded example is written in a
transaction of its own that is committed before :meth:`Database.add_examples` returns. That
return is the *acknowledgement*: an example acknowledged to the demonstrator survives the process
being killed at any moment, and (with ``FULL``) a power cut.

Schema, versioned by ``PRAGMA user_version`` (currently 1):

- ``sessions(id, world, name, draft, base_version, created)``: one row per training session;
  ``draft`` is the automaton being trained, without examples, as ``hitab.automaton/1`` data.
- ``examples(id, session, action, from_state, to_state, vals, provided, deleted, created)``: one
  row per recorded example; ``vals`` is the JSON object of every feature value recorded;
  ``action`` groups the examples one demonstrator action recorded (the unit of undo; 0 for
  examples a session inherited from the library); ``deleted`` marks deleted examples, which are
  kept so that a deletion can be undone.
- ``automata(world, name, version, created, session, n_examples, n_provided, document)``: one row
  per saved version of a library automaton; ``document`` is the self-contained
  ``hitab.automaton/1`` document written when it was saved.

This module only reads and writes rows; :mod:`hitab.training.library` gives them meaning.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from types import TracebackType
from typing import Any

from hitab.errors import FormatError, HitabError
from hitab.model.automaton import Example

SCHEMA_VERSION = 1
"""The schema version this hitab writes (``PRAGMA user_version``)."""

DEFAULT_DB = "hitab.sqlite"
"""File name of the database the command line uses when neither ``--db`` nor ``HITAB_DB`` is set."""

_SCHEMA = """
CREATE TABLE sessions (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    world TEXT NOT NULL,
    name TEXT NOT NULL,
    draft TEXT NOT NULL,
    base_version INTEGER,
    created TEXT NOT NULL
);
CREATE TABLE examples (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    session INTEGER NOT NULL REFERENCES sessions(id),
    action INTEGER NOT NULL,
    from_state TEXT NOT NULL,
    to_state TEXT NOT NULL,
    vals TEXT NOT NULL,
    provided INTEGER NOT NULL CHECK (provided IN (0, 1)),
    deleted INTEGER NOT NULL DEFAULT 0 CHECK (deleted IN (0, 1)),
    created TEXT NOT NULL
);
CREATE INDEX examples_by_session ON examples(session, id);
CREATE TABLE automata (
    world TEXT NOT NULL,
    name TEXT NOT NULL,
    version INTEGER NOT NULL CHECK (version >= 1),
    created TEXT NOT NULL,
    session INTEGER REFERENCES sessions(id),
    n_examples INTEGER NOT NULL,
    n_provided INTEGER NOT NULL,
    document TEXT NOT NULL,
    PRIMARY KEY (world, name, version)
);
"""


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


@dataclass(frozen=True)
class SessionRow:
    """One training session as stored.

    Attributes:
        id: the session's id.
        world: the world's registry name.
        name: the automaton being trained.
        draft: the draft automaton without examples, as ``hitab.automaton/1`` automaton data.
        base_version: the library version the session continues, or None for a new automaton.
        created: ISO 8601 UTC time.
    """

    id: int
    world: str
    name: str
    draft: Mapping[str, Any]
    base_version: int | None
    created: str


@dataclass(frozen=True)
class StoredExample:
    """One recorded example as stored.

    Attributes:
        id: the example's id, unique in the database (the acknowledgement the recorder gets).
        session: the session that recorded it.
        action: the demonstrator action that recorded it (0: inherited from the library).
        example: the example itself.
        deleted: True once deleted (kept so that the deletion can be undone).
    """

    id: int
    session: int
    action: int
    example: Example
    deleted: bool


@dataclass(frozen=True)
class AutomatonRow:
    """One saved version of a library automaton.

    Attributes:
        world: the world's registry name.
        name: the automaton's name.
        version: 1, 2, ... per (world, name).
        created: ISO 8601 UTC time.
        session: the session that saved it, or None (imported).
        n_examples: number of examples, default ones included.
        n_provided: number of demonstrator-provided examples.
        document: the self-contained ``hitab.automaton/1`` document text.
    """

    world: str
    name: str
    version: int
    created: str
    session: int | None
    n_examples: int
    n_provided: int
    document: str


class Database:
    """The SQLite database holding sessions, examples and library automata.

    Args:
        path: a file path, or ``":memory:"`` for a private in-memory database (tests, demos).
        timeout: seconds to wait for another process's write lock.

    One object may be handed from thread to thread (the web trainer creates it in one thread
    and serves from its event loop's), but must not be used by two threads at once.

    Raises:
        FormatError: the file is not a hitab database, or its schema is newer than this hitab.
    """

    def __init__(self, path: str | Path = ":memory:", *, timeout: float = 30.0) -> None:
        self.path = str(path)
        try:
            self._conn = sqlite3.connect(
                self.path, timeout=timeout, isolation_level=None, check_same_thread=False
            )
            self._conn.execute("PRAGMA foreign_keys = ON")
            self.journal_mode = str(self._conn.execute("PRAGMA journal_mode = WAL").fetchone()[0])
            self._conn.execute("PRAGMA synchronous = FULL")
            self._migrate()
        except sqlite3.DatabaseError as e:
            raise FormatError(f"{self.path} is not a usable hitab database: {e}") from None

    def _migrate(self) -> None:
        version = int(self._conn.execute("PRAGMA user_version").fetchone()[0])
        if version == SCHEMA_VERSION:
            return
        if version > SCHEMA_VERSION:
            raise FormatError(
                f"{self.path} has schema version {version}, this hitab reads up to {SCHEMA_VERSION}"
            )
        tables = self._conn.execute("SELECT count(*) FROM sqlite_master").fetchone()[0]
        if tables:
            raise FormatError(f"{self.path} is an SQLite database, but not a hitab database")
        # executescript() would commit on its own; the statements run one by one instead, so
        # that a schema is created completely or not at all.
        with self._transaction() as c:
            for statement in _SCHEMA.split(";"):
                if statement.strip():
                    c.execute(statement)
            c.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: BEGIN IMMEDIATE ... COMMIT, rolled back on any error."""
        c = self._conn
        c.execute("BEGIN IMMEDIATE")
        try:
            yield c
        except BaseException:
            c.execute("ROLLBACK")
            raise
        c.execute("COMMIT")

    def close(self) -> None:
        """Close the connection (committed data is already on disk)."""
        self._conn.close()

    def __enter__(self) -> Database:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    @property
    def schema_version(self) -> int:
        """``PRAGMA user_version`` of the open database."""
        return int(self._conn.execute("PRAGMA user_version").fetchone()[0])

    def pragma(self, name: str) -> str:
        """The value of a read-only pragma such as ``synchronous`` or ``journal_mode``."""
        if not name.replace("_", "").isalpha():
            raise HitabError(f"not a pragma name: {name!r}")
        return str(self._conn.execute(f"PRAGMA {name}").fetchone()[0])

    def integrity_check(self) -> str:
        """``PRAGMA integrity_check``: ``"ok"`` for a sound database."""
        rows = self._conn.execute("PRAGMA integrity_check").fetchall()
        return "; ".join(str(r[0]) for r in rows)

    # -- sessions -----------------------------------------------------------------------------

    def new_session(
        self, world: str, name: str, draft: Mapping[str, Any], base_version: int | None = None
    ) -> int:
        """Record a new training session and return its id."""
        text = json.dumps(draft, sort_keys=True, allow_nan=False)
        with self._transaction() as c:
            cur = c.execute(
                "INSERT INTO sessions (world, name, draft, base_version, created) "
                "VALUES (?, ?, ?, ?, ?)",
                (world, name, text, base_version, _now()),
            )
        return int(cur.lastrowid or 0)

    def session(self, session_id: int) -> SessionRow:
        """The stored session ``session_id``."""
        row = self._conn.execute(
            "SELECT id, world, name, draft, base_version, created FROM sessions WHERE id = ?",
            (session_id,),
        ).fetchone()
        if row is None:
            raise HitabError(f"no training session {session_id} in {self.path}")
        return SessionRow(
            int(row[0]), row[1], row[2], _json(row[3], f"session {row[0]}"), row[4], row[5]
        )

    def sessions(self) -> list[SessionRow]:
        """Every stored session, oldest first."""
        ids = [int(r[0]) for r in self._conn.execute("SELECT id FROM sessions ORDER BY id")]
        return [self.session(i) for i in ids]

    # -- examples -----------------------------------------------------------------------------

    def add_examples(self, session: int, action: int, examples: Sequence[Example]) -> list[int]:
        """Record examples of one demonstrator action in one transaction; return their ids.

        The transaction is committed (and, for a file, synced) before this returns.
        """
        rows = []
        now = _now()
        for e in examples:
            values = {str(k): float(v) for k, v in e.values.items()}
            if not all(math.isfinite(v) for v in values.values()):
                raise HitabError(f"example {e.from_state} -> {e.to_state} has non-finite values")
            rows.append(
                (
                    session,
                    action,
                    e.from_state,
                    e.to_state,
                    json.dumps(values, sort_keys=True, allow_nan=False),
                    int(e.provided),
                    now,
                )
            )
        ids: list[int] = []
        with self._transaction() as c:
            for r in rows:
                cur = c.execute(
                    "INSERT INTO examples (session, action, from_state, to_state, vals, provided, "
                    "created) VALUES (?, ?, ?, ?, ?, ?, ?)",
                    r,
                )
                ids.append(int(cur.lastrowid or 0))
        return ids

    def set_deleted(self, ids: Sequence[int], deleted: bool) -> None:
        """Mark examples deleted (or restore them) in one transaction."""
        with self._transaction() as c:
            c.executemany(
                "UPDATE examples SET deleted = ? WHERE id = ?", [(int(deleted), i) for i in ids]
            )

    def examples(self, session: int, *, include_deleted: bool = False) -> list[StoredExample]:
        """The examples of one session in recording order."""
        sql = (
            "SELECT id, session, action, from_state, to_state, vals, provided, deleted "
            "FROM examples WHERE session = ?"
        )
        if not include_deleted:
            sql += " AND deleted = 0"
        out = []
        for r in self._conn.execute(sql + " ORDER BY id", (session,)):
            values = _json(r[5], f"example {r[0]}")
            out.append(
                StoredExample(
                    int(r[0]),
                    int(r[1]),
                    int(r[2]),
                    Example(r[3], r[4], values, bool(r[6])),
                    bool(r[7]),
                )
            )
        return out

    # -- library automata ---------------------------------------------------------------------

    def add_version(
        self,
        world: str,
        name: str,
        document: str,
        *,
        n_examples: int,
        n_provided: int,
        session: int | None = None,
    ) -> int:
        """Store a new version of a library automaton; return its version number."""
        with self._transaction() as c:
            last = c.execute(
                "SELECT max(version) FROM automata WHERE world = ? AND name = ?", (world, name)
            ).fetchone()[0]
            version = 1 + int(last or 0)
            c.execute(
                "INSERT INTO automata (world, name, version, created, session, n_examples, "
                "n_provided, document) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (world, name, version, _now(), session, n_examples, n_provided, document),
            )
        return version

    _AUTOMATON_COLUMNS = "world, name, version, created, session, n_examples, n_provided, document"

    def version(self, world: str, name: str, version: int | None = None) -> AutomatonRow | None:
        """One version of a library automaton (the latest when ``version`` is None), or None."""
        if version is None:
            row = self._conn.execute(
                f"SELECT {self._AUTOMATON_COLUMNS} FROM automata WHERE world = ? AND name = ? "
                "ORDER BY version DESC LIMIT 1",
                (world, name),
            ).fetchone()
        else:
            row = self._conn.execute(
                f"SELECT {self._AUTOMATON_COLUMNS} FROM automata "
                "WHERE world = ? AND name = ? AND version = ?",
                (world, name, version),
            ).fetchone()
        return None if row is None else AutomatonRow(*row)

    def versions(self, world: str, name: str) -> list[AutomatonRow]:
        """Every version of one automaton, oldest first."""
        rows = self._conn.execute(
            f"SELECT {self._AUTOMATON_COLUMNS} FROM automata WHERE world = ? AND name = ? "
            "ORDER BY version",
            (world, name),
        )
        return [AutomatonRow(*r) for r in rows]

    def latest(self, world: str | None = None) -> list[AutomatonRow]:
        """The latest version of every automaton (of one world, or of all), ordered by name."""
        where = "" if world is None else "WHERE world = ?"
        args: tuple[str, ...] = () if world is None else (world,)
        rows = self._conn.execute(
            f"SELECT {self._AUTOMATON_COLUMNS} FROM automata AS a {where} "
            f"{'AND' if where else 'WHERE'} version = (SELECT max(version) FROM automata AS b "
            "WHERE b.world = a.world AND b.name = a.name) ORDER BY world, name",
            args,
        )
        return [AutomatonRow(*r) for r in rows]

    def count_versions(self, world: str, name: str) -> int:
        """How many versions of one automaton are stored."""
        return int(
            self._conn.execute(
                "SELECT count(*) FROM automata WHERE world = ? AND name = ?", (world, name)
            ).fetchone()[0]
        )


def _json(text: str, where: str) -> Any:
    try:
        return json.loads(text)
    except (ValueError, TypeError) as e:
        raise FormatError(f"database row {where} holds malformed JSON: {e}") from None

"""Storage: one SQLite database for training sessions, their examples and the library.

SQLite through the standard library's :mod:`sqlite3` is the embedded default (design section 8):
one file, no server, atomic transactions. A file database runs in WAL mode (readers never block
the recording process) with ``synchronous=FULL``, and every recorded example is written in a
transaction of its own that is committed before :meth:`Database.add_examples` returns. That
return is the *acknowledgement*: an example acknowledged to the demonstrator survives the process
being killed at any moment, and (with ``FULL``) a power cut.

Schema, versioned by ``PRAGMA user_version`` (currently 2; a version-1 file is upgraded in place
by adding the ``settings`` table):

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
- ``settings(key, value)``: small JSON values of the programs using the database (the web
  trainer keeps its team size, seed and current session there, not in a side file).

A file that is not a hitab database is refused before anything is written to it (it is not even
switched to WAL). A damaged file is refused when opened (SQLite's ``quick_check``) and, should
damage show later, every query turns SQLite's error into a :class:`~hitab.errors.FormatError`
that says so, instead of a traceback.

**A damaged row** (a hand edit, a program that wrote a wrong type: a sound file, a row that does
not read) is skipped by the listings that meet it, reported once in :attr:`Database.damaged`, and
left in the file as it is; asking for that row itself (:meth:`Database.session`) is a
:class:`~hitab.errors.FormatError` naming it. One bad row never hides the others.

**The file** (:mod:`hitab.training.dbfile`): only a regular file is opened, a new one is
created ``0600`` (its journals follow), and before a write is acknowledged the path is checked
to still lead to the file opened (device and inode): a database removed or replaced under a
running program refuses every write from then on, instead of acknowledging examples into a file
that is gone.

This module only reads and writes rows (each read into its typed record by
:mod:`hitab.training.rows`); :mod:`hitab.training.library` gives them meaning.
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager, suppress
from datetime import UTC, datetime
from pathlib import Path
from types import TracebackType
from typing import Any

from hitab.errors import FormatError, HitabError
from hitab.model.automaton import Example
from hitab.training import columns
from hitab.training.dbfile import DatabaseLock, FileIdentity, prepare
from hitab.training.rows import (
    AUTOMATON_COLUMNS,
    EXAMPLE_COLUMNS,
    SESSION_COLUMNS,
    AutomatonRow,
    SessionRow,
    StoredExample,
)

__all__ = [
    "DEFAULT_DB",
    "SCHEMA_VERSION",
    "AutomatonRow",
    "Database",
    "DatabaseLock",
    "FileLostError",
    "SessionRow",
    "StoredExample",
]

SCHEMA_VERSION = 2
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
CREATE TABLE settings (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
"""
_UPGRADES = {
    1: """
CREATE TABLE settings (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
""",
}
"""Statements that bring a database of schema version ``k`` to version ``k + 1``."""
_TABLES = {"sessions", "examples", "automata", "settings", "sqlite_sequence"}


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


def _inspect(c: sqlite3.Connection, path: str) -> int:
    """The schema version of the file ``c`` has open, after checking it is a sound hitab
    database (nothing is written to it).

    Raises:
        FormatError: damaged, foreign, or newer than this hitab.
    """
    version = int(c.execute("PRAGMA user_version").fetchone()[0])
    tables = {str(r[0]) for r in c.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    if version > SCHEMA_VERSION:
        raise FormatError(
            f"{path} has schema version {version}, this hitab reads up to {SCHEMA_VERSION}"
        )
    if (version == 0 and tables) or not tables <= _TABLES:
        raise FormatError(f"{path} is an SQLite database, but not a hitab database")
    if path != ":memory:" and tables:
        found = [str(r[0]) for r in c.execute("PRAGMA quick_check")]
        if found != ["ok"]:
            raise FormatError(
                f"{path} is damaged (SQLite's quick_check: {'; '.join(found[:3])}); "
                "restore it from a backup, or move it away to start a new database"
            )
    return version


def _upgrade(version: int) -> list[str]:
    """The statements that bring a database of schema ``version`` to :data:`SCHEMA_VERSION`
    (none for a database already there)."""
    if version == SCHEMA_VERSION:
        return []
    scripts = [_SCHEMA] if version == 0 else [_UPGRADES[v] for v in range(version, SCHEMA_VERSION)]
    statements = [st for script in scripts for st in script.split(";") if st.strip()]
    return [*statements, f"PRAGMA user_version = {SCHEMA_VERSION}"]


@contextmanager
def _sqlite_errors(path: str) -> Iterator[None]:
    """Turn SQLite's errors (a file damaged or replaced under us) into a FormatError naming
    ``path``."""
    try:
        yield
    except sqlite3.OperationalError as e:
        if "locked" in str(e) or "busy" in str(e):
            raise HitabError(f"{path} is busy (another process holds it): {e}") from None
        raise FormatError(f"{path} cannot be read or written: {e}") from None
    except sqlite3.DatabaseError as e:
        raise FormatError(
            f"{path} is damaged ({e}); restore it from a backup, or move it away to "
            "start a new database"
        ) from None


class FileLostError(HitabError):
    """The database's path no longer leads to the file it opened: nothing more is written."""


class Database:
    """The SQLite database holding sessions, examples and library automata.

    Args:
        path: a file path, or ``":memory:"`` for a private in-memory database (tests, demos).
        timeout: seconds to wait for another process's write lock.

    One object may be handed from thread to thread (the web trainer creates it in one thread
    and serves from its event loop's), but must not be used by two threads at once.

    Raises:
        FormatError: the file is not a hitab database, its schema is newer than this hitab, or
            the path is not a regular file (:func:`~hitab.training.dbfile.prepare`).
    """

    def __init__(self, path: str | Path = ":memory:", *, timeout: float = 30.0) -> None:
        self.path = str(path)
        self.damaged: dict[str, str] = {}
        """Rows skipped because they do not read: what each is, and why (in the order found;
        each once). The rows stay in the file as they are."""
        self._lost: str | None = None
        self.versions_added = 0
        """Library versions stored through this connection so far (libraries reading it see
        when their cached catalog is out of date)."""
        prepare(self.path)
        try:
            self._conn = sqlite3.connect(
                self.path,
                timeout=timeout,
                isolation_level=None,
                check_same_thread=False,
            )
        except sqlite3.Error as e:
            raise FormatError(f"cannot open {self.path} as a database: {e}") from None
        self.identity = None if self.path == ":memory:" else FileIdentity.of(self.path)
        """The device and inode of the file opened (None in memory)."""
        try:
            # Whether this is a hitab database is settled before anything is written to the
            # file: a foreign one must be left exactly as it was (not even switched to WAL).
            version = _inspect(self._conn, self.path)
            self._conn.execute("PRAGMA foreign_keys = ON")
            self.journal_mode = str(self._conn.execute("PRAGMA journal_mode = WAL").fetchone()[0])
            self._conn.execute("PRAGMA synchronous = FULL")
            upgrade = _upgrade(version)
            if upgrade:
                # executescript() would commit on its own; the statements run one by one
                # instead, so that a schema is created (or upgraded) completely or not at all.
                with self._transaction() as c:
                    for statement in upgrade:
                        c.execute(statement)
        except sqlite3.DatabaseError as e:
            self._conn.close()
            raise FormatError(f"{self.path} is not a usable hitab database: {e}") from None
        except FormatError:
            self._conn.close()
            raise

    def check_file(self) -> str | None:
        """Whether the path still leads to the file opened: None if so, else why not (and from
        then on nothing more is written: :attr:`lost`).

        When it no longer does, this connection's write-ahead log is checkpointed into the file
        it opened and emptied: the ``-wal`` file at the path would otherwise be replayed into
        whatever database is put there next (SQLite cannot tell whose journal it is).
        """
        if self._lost is None and self.identity is not None:
            change = self.identity.change()
            if change is not None:
                self._lost = (
                    f"{change} while this program had it open: nothing more is recorded, this "
                    "change included. Stop this program (what it recorded before is in the "
                    "file it opened, which the system deletes when the program ends if it was "
                    "removed), and restore the database from a backup or a copy"
                )
                self._empty_journal()
        return self._lost

    def _empty_journal(self) -> None:
        if self._conn.in_transaction:
            return  # done once the transaction is rolled back (_transaction)
        with suppress(sqlite3.Error):
            self._conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")

    def _check_file(self) -> None:
        """Refuse to write once the path no longer leads to the file opened.

        Raises:
            FileLostError: it was removed or replaced (now or before).
        """
        lost = self.check_file()
        if lost is not None:
            raise FileLostError(lost)

    @property
    def lost(self) -> str | None:
        """Why nothing more is written (the file was removed or replaced), or None."""
        return self._lost

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: BEGIN IMMEDIATE ... COMMIT, rolled back on any error.

        The file is checked to be the one opened before the transaction, before its commit
        (a write into a removed file is rolled back) and after it (a commit that raced a
        removal is not acknowledged: the caller gets :class:`FileLostError`).
        """
        c = self._conn
        self._check_file()
        with _sqlite_errors(self.path):
            c.execute("BEGIN IMMEDIATE")
            try:
                yield c
                self._check_file()
            except BaseException:
                if c.in_transaction:
                    c.execute("ROLLBACK")
                if self._lost is not None:
                    self._empty_journal()
                raise
            c.execute("COMMIT")
        self._check_file()

    def report_damage(self, where: str, why: str) -> None:
        """Note a row skipped because it does not read (once per row: see :attr:`damaged`)."""
        self.damaged.setdefault(where, why)

    def _rows(self, sql: str, params: Sequence[Any] = ()) -> list[Any]:
        """The rows of one query, every SQLite error turned into a clear one
        (:func:`_sqlite_errors`)."""
        with _sqlite_errors(self.path):
            return self._conn.execute(sql, params).fetchall()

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
        return int(self._rows("PRAGMA user_version")[0][0])

    def pragma(self, name: str) -> str:
        """The value of a read-only pragma such as ``synchronous`` or ``journal_mode``."""
        if not name.replace("_", "").isalpha():
            raise HitabError(f"not a pragma name: {name!r}")
        return str(self._rows(f"PRAGMA {name}")[0][0])

    def integrity_check(self) -> str:
        """``PRAGMA integrity_check``: ``"ok"`` for a sound database."""
        rows = self._rows("PRAGMA integrity_check")
        return "; ".join(str(r[0]) for r in rows)

    # -- sessions -----------------------------------------------------------------------------

    def new_session(
        self,
        world: str,
        name: str,
        draft: Mapping[str, Any],
        base_version: int | None = None,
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
        """The stored session ``session_id``.

        Raises:
            HitabError: no such session.
            FormatError: its row does not read (it is reported in :attr:`damaged` too).
        """
        rows = self._rows(f"SELECT {SESSION_COLUMNS} FROM sessions WHERE id = ?", (session_id,))
        if not rows:
            raise HitabError(f"no training session {session_id} in {self.path}")
        try:
            return SessionRow.read(rows[0])
        except FormatError as e:
            self.report_damage(f"session {session_id}", str(e))
            raise FormatError(
                f"session {session_id} cannot be read (its row in {self.path} is damaged: {e})"
            ) from None

    def sessions(self) -> list[SessionRow]:
        """Every stored session that reads, oldest first (the others are skipped and
        reported in :attr:`damaged`)."""
        out = []
        for r in self._rows(f"SELECT {SESSION_COLUMNS} FROM sessions ORDER BY id"):
            try:
                out.append(SessionRow.read(r))
            except FormatError as e:
                self.report_damage(f"session {r[0]!r:.40}", str(e))
        return out

    def example_counts(self, sessions: Sequence[int]) -> dict[int, int]:
        """Live (not deleted) examples per session, counted without reading them."""
        marks = ", ".join("?" * len(sessions))
        rows = self._rows(
            f"SELECT session, count(*) FROM examples WHERE deleted = 0 AND session IN ({marks}) "
            "GROUP BY session",
            list(sessions),
        )
        return {int(r[0]): int(r[1]) for r in rows}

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
                "UPDATE examples SET deleted = ? WHERE id = ?",
                [(int(deleted), i) for i in ids],
            )

    def examples(self, session: int, *, include_deleted: bool = False) -> list[StoredExample]:
        """The examples of one session in recording order."""
        sql = f"SELECT {EXAMPLE_COLUMNS} FROM examples WHERE session = ?"
        if not include_deleted:
            sql += " AND deleted = 0"
        out = []
        for r in self._rows(sql + " ORDER BY id", (session,)):
            where = f"example {r[0]!r:.40} of session {session}"
            try:
                out.append(StoredExample.read(r, where))
            except FormatError as e:
                self.report_damage(where, str(e))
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
                "SELECT max(version) FROM automata WHERE world = ? AND name = ?",
                (world, name),
            ).fetchone()[0]
            version = 1 + int(last or 0)
            c.execute(
                "INSERT INTO automata (world, name, version, created, session, n_examples, "
                "n_provided, document) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (
                    world,
                    name,
                    version,
                    _now(),
                    session,
                    n_examples,
                    n_provided,
                    document,
                ),
            )
        self.versions_added += 1
        return version

    def _automaton_rows(self, rows: Sequence[Sequence[Any]]) -> list[AutomatonRow]:
        """The library rows that read; the others are skipped and reported."""
        out = []
        for r in rows:
            try:
                out.append(AutomatonRow.read(r))
            except FormatError as e:
                self.report_damage(f"library automaton {r[1]!r:.60} version {r[2]!r:.20}", str(e))
        return out

    def version(self, world: str, name: str, version: int | None = None) -> AutomatonRow | None:
        """One version of a library automaton (the latest when ``version`` is None), or None."""
        if version is None:
            rows = self._rows(
                f"SELECT {AUTOMATON_COLUMNS} FROM automata WHERE world = ? AND name = ? "
                "ORDER BY version DESC LIMIT 1",
                (world, name),
            )
        else:
            rows = self._rows(
                f"SELECT {AUTOMATON_COLUMNS} FROM automata "
                "WHERE world = ? AND name = ? AND version = ?",
                (world, name, version),
            )
        if not rows:
            return None
        try:
            return AutomatonRow.read(rows[0])
        except FormatError as e:
            self.report_damage(f"library automaton {name!r:.60} version {rows[0][2]!r:.20}", str(e))
            raise

    def versions(self, world: str, name: str) -> list[AutomatonRow]:
        """Every version of one automaton, oldest first."""
        rows = self._rows(
            f"SELECT {AUTOMATON_COLUMNS} FROM automata WHERE world = ? AND name = ? "
            "ORDER BY version",
            (world, name),
        )
        return self._automaton_rows(rows)

    def latest(self, world: str | None = None) -> list[AutomatonRow]:
        """The latest version of every automaton (of one world, or of all), ordered by name."""
        where = "" if world is None else "WHERE world = ?"
        args: tuple[str, ...] = () if world is None else (world,)
        rows = self._rows(
            f"SELECT {AUTOMATON_COLUMNS} FROM automata AS a {where} "
            f"{'AND' if where else 'WHERE'} version = (SELECT max(version) FROM automata AS b "
            "WHERE b.world = a.world AND b.name = a.name) ORDER BY world, name",
            args,
        )
        return self._automaton_rows(rows)

    def count_versions(self, world: str, name: str) -> int:
        """How many versions of one automaton are stored."""
        rows = self._rows(
            "SELECT count(*) FROM automata WHERE world = ? AND name = ?", (world, name)
        )
        return int(rows[0][0])

    # -- settings -----------------------------------------------------------------------------

    def get_setting(self, key: str) -> Any:
        """The JSON value stored under ``key``, or None (also for a row that does not read:
        it is skipped and reported in :attr:`damaged`)."""
        rows = self._rows("SELECT value FROM settings WHERE key = ?", (key,))
        if not rows:
            return None
        try:
            return columns.json_text(
                columns.text(rows[0][0], f"setting {key!r}"), f"setting {key!r}"
            )
        except FormatError as e:
            self.report_damage(f"setting {key!r}", str(e))
            return None

    def set_setting(self, key: str, value: Any) -> None:
        """Store a JSON value under ``key`` (replacing any), in one committed transaction."""
        text = json.dumps(value, sort_keys=True, allow_nan=False)
        with self._transaction() as c:
            c.execute(
                "INSERT INTO settings (key, value) VALUES (?, ?) "
                "ON CONFLICT(key) DO UPDATE SET value = excluded.value",
                (key, text),
            )

"""What a training session records and returns: its mode, its examples with their ids and undo
history (:class:`ExampleLog`), saves.

Kept apart from :mod:`hitab.training.session` so that the session module stays readable; the
session module re-exports the public names.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Example
from hitab.training.library import SampleCounts
from hitab.training.storage import Database
from hitab.training.trim import TrimResult


class Mode(StrEnum):
    """Who decides the trainee's state."""

    TRAINING = "training"
    """The demonstrator chooses the state; examples are recorded on every change."""
    TESTING = "testing"
    """The trainee runs the learned automaton while the demonstrator watches."""


@dataclass(frozen=True)
class Recorded:
    """An example of the session with its database id.

    Attributes:
        id: the id the database acknowledged.
        example: the example.
        action: the demonstrator action that recorded it (0: inherited from the library).
    """

    id: int
    example: Example
    action: int


@dataclass(frozen=True)
class Saved:
    """The result of :meth:`TrainingSession.save`.

    Attributes:
        automaton: the automaton as stored (trimmed).
        version: its library version.
        trimmed: what trimming removed.
        counts: its sample counts.
    """

    automaton: Automaton
    version: int
    trimmed: TrimResult
    counts: SampleCounts


@dataclass
class _Action:
    kind: str  # "record" or "delete"
    items: list[Recorded]


class ExampleLog:
    """The live examples of one stored training session, and the undo history of its actions.

    Every change is written to the database in its own transaction before the method returns
    (a recorded example is acknowledged with its id; a deletion marks the row deleted, so undo
    can restore it). Examples stay in recording order, ids increasing.

    Args:
        db: the database holding the session.
        session: the stored session's id.
    """

    def __init__(self, db: Database, session: int) -> None:
        self.db = db
        self.session = session
        self._live: dict[int, Recorded] = {}
        self._undo: list[_Action] = []
        self._next_action = 1

    def load(self) -> None:
        """Take the session's live examples from the database (continuing a stored session)."""
        for row in self.db.examples(self.session):
            self._live[row.id] = Recorded(row.id, row.example, row.action)
            self._next_action = max(self._next_action, row.action + 1)

    def inherit(self, examples: Sequence[Example]) -> None:
        """Store the examples a session starts with (action 0: not undoable)."""
        if not examples:
            return
        ids = self.db.add_examples(self.session, 0, examples)
        for i, e in zip(ids, examples, strict=True):
            self._live[i] = Recorded(i, e, 0)

    @property
    def records(self) -> list[Recorded]:
        """The live examples with their ids, in recording order."""
        return list(self._live.values())

    def record(self, examples: Sequence[Example]) -> list[int]:
        """Record the examples of one demonstrator action (undoable); return their ids."""
        action = self._next_action
        self._next_action += 1
        ids = self.db.add_examples(self.session, action, examples)
        items = [Recorded(i, e, action) for i, e in zip(ids, examples, strict=True)]
        for r in items:
            self._live[r.id] = r
        self._undo.append(_Action("record", items))
        return ids

    def delete(self, ids: Sequence[int]) -> None:
        """Delete live examples in one undoable action.

        Raises:
            HitabError: an id that is not a live example of the session.
        """
        unknown = [i for i in ids if i not in self._live]
        if unknown:
            raise HitabError(
                f"session {self.session} has no example {', '.join(map(str, unknown))} "
                f"(ids: {', '.join(map(str, self._live)) or 'none'})"
            )
        items = [self._live[i] for i in ids]
        self.db.set_deleted(list(ids), True)
        for i in ids:
            del self._live[i]
        self._undo.append(_Action("delete", items))

    def undo(self) -> list[int]:
        """Revert the last recording or deletion; return the ids touched.

        Raises:
            HitabError: nothing to undo.
        """
        if not self._undo:
            raise HitabError("nothing to undo")
        action = self._undo.pop()
        ids = [r.id for r in action.items]
        if action.kind == "record":
            self.db.set_deleted(ids, True)
            for i in ids:
                self._live.pop(i, None)
        else:
            self.db.set_deleted(ids, False)
            for r in action.items:
                self._live[r.id] = r
            self._live = dict(sorted(self._live.items()))
        return ids

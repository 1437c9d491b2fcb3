"""What a training session records and returns: its mode, its examples with their ids, saves.

Kept apart from :mod:`hitab.training.session` so that the session module stays readable; the
session module re-exports every name.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from hitab.model.automaton import Automaton, Example
from hitab.training.library import SampleCounts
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

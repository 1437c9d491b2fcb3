"""The episodes a keepaway world has completed: their fields, lengths, passes and ends, as rows
of arrays (what :meth:`hitab.domains.keepaway.world.Keepaway.episodes` returns and the
measurements select from and concatenate)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hitab.model.features import FloatArray, IntArray

BoolArray = NDArray[np.bool_]


@dataclass(frozen=True)
class Episodes:
    """The episodes a world has completed, in the order they ended.

    Attributes:
        field: array of shape (m,), the field each was played in.
        seconds: array of shape (m,), its length (cycles x 0.1 s, as the referee's log).
        passes: array of shape (m,), passes completed (the ball, last kicked by a keeper,
            came within another keeper's kickable distance).
        taken: array of shape (m,), True if the takers took the ball, False if it went out (or
            the episode was cut).
        ended_at: array of shape (m,), the world's time when it ended.
        cut: array of shape (m,), True if a measurement cut it at a length cap
            (:meth:`Keepaway.cut_episodes`; the referee never does).
    """

    field: IntArray
    seconds: FloatArray
    passes: IntArray
    taken: BoolArray
    ended_at: IntArray
    cut: BoolArray

    def __len__(self) -> int:
        return len(self.field)

    def select(self, keep: BoolArray | IntArray | slice) -> Episodes:
        """The episodes ``keep`` picks (a mask, indices or a slice)."""
        return Episodes(
            self.field[keep],
            self.seconds[keep],
            self.passes[keep],
            self.taken[keep],
            self.ended_at[keep],
            self.cut[keep],
        )

    @classmethod
    def empty(cls) -> Episodes:
        """No episodes."""
        i = np.zeros(0, dtype=np.intp)
        b = np.zeros(0, dtype=bool)
        return cls(i, np.zeros(0), i, b, i, b)

    @classmethod
    def concatenate(cls, parts: Sequence[Episodes], offsets: Sequence[int]) -> Episodes:
        """Episodes of several worlds one after the other, each world's fields numbered from
        its offset."""
        if not parts:
            return cls.empty()
        return cls(
            np.concatenate([e.field + o for e, o in zip(parts, offsets, strict=True)]),
            np.concatenate([e.seconds for e in parts]),
            np.concatenate([e.passes for e in parts]),
            np.concatenate([e.taken for e in parts]),
            np.concatenate([e.ended_at for e in parts]),
            np.concatenate([e.cut for e in parts]),
        )


__all__ = ["Episodes"]

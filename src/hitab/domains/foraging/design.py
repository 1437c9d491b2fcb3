"""The controllers' design choices of box foraging, as named options (issue 13).

Section 7.4 of the dissertation describes the controllers in a few sentences, and two of its
choices can be read more than one way or are not workable as written here. Each reading is an
option of :class:`Design`; the default is the one the text states where it is clear:

- ``gather``: what a controller commands its agents to do once one of them holds a box.
  ``"goto"`` (default): the text's "the controller directs the subsidiary agents to
  *Goto(closest-attached-agent)*" (level 1) and "directs agents to Goto(biggest-attached-agent)"
  (levels >= 2). ``"join"``: the ``join(X)`` automaton, which first lets go of a box held away
  from X (an agent holding a box too heavy for it cannot walk, so under ``goto`` it never
  arrives and its group waits).
- ``help``: when ``someone-needs-help`` is true at levels >= 2. ``"any"`` (default): the text's
  "true when a subsidiary agent knows of a box which requires more agents to push it than are
  available to the controller agent", read as: an agent under me holds a box needing more agents
  than one of my subordinates commands ("subsidiary controllers unable to manage the box
  themselves"). ``"lacking"``: the same, and fewer agents than it needs hold the box now (a box
  that moves needs no help), which the text does not say.

:func:`hitab.domains.foraging.teachers.controller_spec`, the drafts and the scripts take a
:class:`Design`; :class:`~hitab.domains.foraging.teams.ForagingBehaviors` records the one it was
made with.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from hitab.errors import HitabError

GATHER = ("goto", "join")
"""The readings of what controllers command when someone holds a box (default first)."""
HELP = ("any", "lacking")
"""The readings of ``someone-needs-help`` (default first)."""


@dataclass(frozen=True)
class Design:
    """The controllers' design (see the module docstring).

    Attributes:
        gather: ``"goto"`` or ``"join"``.
        help: ``"any"`` or ``"lacking"``.
    """

    gather: str = GATHER[0]
    help: str = HELP[0]

    def __post_init__(self) -> None:
        for name, value, allowed in (("gather", self.gather, GATHER), ("help", self.help, HELP)):
            if value not in allowed:
                raise HitabError(
                    f"foraging design: {name} must be one of {', '.join(allowed)}, got {value!r}"
                )

    @property
    def label(self) -> str:
        """``gather=goto,help=any``: the form :meth:`parse` reads."""
        return f"gather={self.gather},help={self.help}"

    def to_dict(self) -> dict[str, str]:
        """JSON-able form."""
        return {"gather": self.gather, "help": self.help}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Design:
        """Inverse of :meth:`to_dict`; unknown keys are refused."""
        extra = set(d) - {"gather", "help"}
        if extra:
            raise HitabError(f"foraging design: unknown option(s) {', '.join(sorted(extra))}")
        return cls(str(d.get("gather", GATHER[0])), str(d.get("help", HELP[0])))

    @classmethod
    def parse(cls, text: str) -> Design:
        """A design from ``"gather=join,help=lacking"`` (options left out keep their default;
        ``""`` or ``"default"`` is the default design)."""
        text = text.strip()
        if text in ("", "default"):
            return cls()
        values: dict[str, str] = {}
        for part in text.split(","):
            key, sep, value = part.partition("=")
            if not sep or not key.strip() or not value.strip():
                raise HitabError(
                    f"foraging design: expected option=value pairs like gather=join, got {part!r}"
                )
            values[key.strip()] = value.strip()
        return cls.from_dict(values)


LEGACY = Design("join", "lacking")
"""The design of behaviors saved before the options existed (and of the Mesa model)."""

__all__ = ["GATHER", "HELP", "LEGACY", "Design"]

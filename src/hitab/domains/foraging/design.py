"""The controllers' design choices of box foraging, as named options.

Section 7.4 of the dissertation describes the controllers in a few sentences, and three of its
choices can be read more than one way or are not workable as written here. Each reading is an
option of :class:`Design`; the default is the one the text states where it is clear (the rules
of the world the text leaves open are :class:`~hitab.domains.foraging.rules.Rules`):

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
- ``until``: when a gathering ends (the controller moves from gathering to ``return-with-box``).
  The text's level-1 controller has the features *SomeoneIsAttachedToABox* and
  *SomeoneIsFinished* only (line 1587): nothing tells it that its agents have arrived, and it
  says "once agents where close to the attached agent, they would grab the box". ``"everyone"``
  (default): every agent under me is done (``everyone-is-done``: each one's goto or join raised
  ``done``). ``"enough"``: that, or the agents at the box I gather at (mine that have arrived,
  and every agent of any group that holds it) are at least as many as it needs
  (``enough-at-the-box``). A number ``T``: that, or an agent under me has held a box that lacks
  holders for ``T`` steps (``someone-waited``: a timeout).

:func:`hitab.domains.foraging.teachers.controller_spec`, the drafts and the scripts take a
:class:`Design`; :class:`~hitab.domains.foraging.teams.ForagingBehaviors` records the one it was
made with.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from hitab.domains.foraging.rules import parse_pairs
from hitab.errors import HitabError

GATHER = ("goto", "join")
"""The readings of what controllers command when someone holds a box (default first)."""
HELP = ("any", "lacking")
"""The readings of ``someone-needs-help`` (default first)."""
UNTIL = ("everyone", "enough")
"""The named readings of when a gathering ends (default first); a number of steps is the
third, a timeout."""


@dataclass(frozen=True)
class Design:
    """The controllers' design (see the module docstring).

    Attributes:
        gather: ``"goto"`` or ``"join"``.
        help: ``"any"`` or ``"lacking"``.
        until: ``"everyone"``, ``"enough"`` or a number of steps (a timeout), as text.
    """

    gather: str = GATHER[0]
    help: str = HELP[0]
    until: str = UNTIL[0]

    def __post_init__(self) -> None:
        for name, value, allowed in (("gather", self.gather, GATHER), ("help", self.help, HELP)):
            if value not in allowed:
                raise HitabError(
                    f"foraging design: {name} must be one of {', '.join(allowed)}, got {value!r}"
                )
        if self.until not in UNTIL and not (self.until.isdigit() and int(self.until) >= 1):
            raise HitabError(
                f"foraging design: until must be one of {', '.join(UNTIL)} or a number of "
                f"steps >= 1, got {self.until!r}"
            )

    @property
    def timeout(self) -> int | None:
        """The steps of ``until=T``; None when a gathering has no timeout."""
        return int(self.until) if self.until.isdigit() else None

    @property
    def label(self) -> str:
        """``gather=goto,help=any``: the form :meth:`parse` reads (``until`` only when it is
        not the default, so that labels and run keys made before it existed still hold)."""
        return ",".join(f"{k}={v}" for k, v in self.to_dict().items())

    @property
    def changes(self) -> str:
        """The options that differ from the default design, as :attr:`label` writes them (""
        for the default design)."""
        mine = {"gather": self.gather, "help": self.help, "until": self.until}
        default = {"gather": GATHER[0], "help": HELP[0], "until": UNTIL[0]}
        return ",".join(f"{k}={v}" for k, v in mine.items() if v != default[k])

    def to_dict(self) -> dict[str, str]:
        """JSON-able form (``until`` only when it is not the default)."""
        out = {"gather": self.gather, "help": self.help}
        if self.until != UNTIL[0]:
            out["until"] = self.until
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Design:
        """Inverse of :meth:`to_dict`; unknown keys are refused."""
        extra = set(d) - {"gather", "help", "until"}
        if extra:
            raise HitabError(f"foraging design: unknown option(s) {', '.join(sorted(extra))}")
        return cls(
            str(d.get("gather", GATHER[0])),
            str(d.get("help", HELP[0])),
            str(d.get("until", UNTIL[0])),
        )

    @classmethod
    def parse(cls, text: str) -> Design:
        """A design from ``"gather=join,help=lacking"`` (options left out keep their default;
        ``""`` or ``"default"`` is the default design)."""
        values = parse_pairs(text, "foraging design", "gather=join")
        return cls() if values is None else cls.from_dict(values)


LEGACY = Design("join", "lacking")
"""The design of behaviors saved before the options existed (and of the Mesa model)."""

__all__ = ["GATHER", "HELP", "LEGACY", "UNTIL", "Design"]

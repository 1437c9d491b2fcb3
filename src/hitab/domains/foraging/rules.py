"""The world rules of box foraging that the dissertation leaves open, as named options.

Section 7.4 of the dissertation gives the boxes' needs (5, 25, 125 agents), the grab range (5
units), the vision range (10) and the agents' speed (0.1 per step), and says nothing about the
rules below. Each is an option of :class:`Rules`, with the rule this reproduction used first as
the default, so that the ablation (:mod:`hitab.experiments.foraging.ablation`) can measure what
each reading does to each claim:

- ``radius``: how big a box needing ``k`` agents is. The text says only "The large grey circles
  are the boxes" (Figure 7.6, line 1583). ``"0.6sqrt"`` (default): ``0.6 sqrt(k)`` (1.3, 3.0 and
  6.7 for 5, 25 and 125: an area proportional to the need). ``"2sqrt"``: ``2 sqrt(k)`` (4.5, 10.0,
  22.4). ``"linear"``: ``k / (2 pi)`` (0.8, 4.0, 19.9: a rim of ``k`` units, one unit of rim per
  holder). Vision and grabbing are measured to a box's edge, so a bigger box is found from
  farther away.
- ``leave``: whether a holder of a box that lacks holders may walk away, letting go of it. The
  text says nothing of it; it says of independent agents that they "could become stranded at
  boxes waiting for other agents to help pull" (line 1611). ``0`` (default, ``"never"``): such a
  holder can turn but never walk, and holds on until the box has its holders or is delivered.
  ``N >= 1``: a holder that has tried to step forward on ``N`` steps one after the other during
  one wait (since its box last had its holders, or since it grabbed it) lets go and steps. A
  holder commanded to walk somewhere else turns to face it once and then keeps trying, so it
  leaves; one whose servo wiggles at its target (turning now and then) stays. A puller waiting
  for helpers also keeps trying to step, so it lets go after ``N`` steps too, and grabs the box
  again when its behavior brings it back (it is still next to it).
- ``pull``: how a box moves once it has its holders. The text says only that the boxes "require
  different numbers of agents (5, 25, 125) to pull them" (line 1556). ``"mean"`` (default): by
  the mean of all its holders' intended steps (a holder that turns intends no step, so it slows
  the box). ``"walkers"``: by the mean of the intended steps of the holders that step (a box
  with its holders moves at an agent's speed while any of them pulls).

The world (:class:`~hitab.domains.foraging.world.Foraging`) takes a :class:`Rules`; the compiled
physics (:func:`hitab.domains.foraging.kernels.advance`) reads the same options from the world's
compiled state, so both backends follow the same rules. When a gathering of a controller ends
is a choice of the controllers, not of the world:
:attr:`hitab.domains.foraging.design.Design.until`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hitab.errors import HitabError

RADIUS = ("0.6sqrt", "2sqrt", "linear")
"""The readings of a box's radius (default first)."""
PULL = ("mean", "walkers")
"""The readings of how a box with its holders moves (default first)."""
NEVER = 0
"""``leave=never``: a holder of a box that lacks holders never lets go on its own."""
ROOT_FACTORS = {"0.6sqrt": 0.6, "2sqrt": 2.0}
"""The radii that grow with the root of the need: ``factor * sqrt(k)``."""


def parse_pairs(text: str, what: str, example: str) -> dict[str, str] | None:
    """``{"a": "1", "b": "x"}`` from ``"a=1,b=x"``; None for ``""`` or ``"default"``.

    Args:
        text: the options as typed.
        what: what they are, for the error ("foraging rules").
        example: a pair to show in the error ("leave=100").

    Raises:
        HitabError: a part is not ``option=value``.
    """
    text = text.strip()
    if text in ("", "default"):
        return None
    values: dict[str, str] = {}
    for part in text.split(","):
        key, sep, value = part.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise HitabError(f"{what}: expected option=value pairs like {example}, got {part!r}")
        values[key.strip()] = value.strip()
    return values


@dataclass(frozen=True)
class Rules:
    """The open world rules of box foraging (see the module docstring).

    Attributes:
        radius: ``"0.6sqrt"``, ``"2sqrt"`` or ``"linear"``.
        leave: steps of trying to walk, one after the other, after which a holder of a box
            that lacks holders lets go; 0 (:data:`NEVER`): never.
        pull: ``"mean"`` or ``"walkers"``.
    """

    radius: str = RADIUS[0]
    leave: int = NEVER
    pull: str = PULL[0]

    def __post_init__(self) -> None:
        for name, value, allowed in (("radius", self.radius, RADIUS), ("pull", self.pull, PULL)):
            if value not in allowed:
                raise HitabError(
                    f"foraging rules: {name} must be one of {', '.join(allowed)}, got {value!r}"
                )
        if isinstance(self.leave, bool) or not isinstance(self.leave, int) or self.leave < 0:
            raise HitabError(
                f"foraging rules: leave must be 'never' or a number of steps >= 1, "
                f"got {self.leave!r}"
            )

    def box_radius(self, need: ArrayLike) -> NDArray[np.float64]:
        """Radius of boxes needing ``need`` agents: array of the same shape as ``need``."""
        k = np.asarray(need, dtype=np.float64)
        if self.radius == "linear":
            return np.asarray(k / (2.0 * math.pi), dtype=np.float64)
        return np.asarray(ROOT_FACTORS[self.radius] * np.sqrt(k), dtype=np.float64)

    @property
    def pull_code(self) -> int:
        """:attr:`pull` as the compiled physics reads it (its index in :data:`PULL`)."""
        return PULL.index(self.pull)

    def options(self) -> dict[str, str]:
        """Every option as text, in the form :meth:`parse` reads."""
        leave = "never" if self.leave == NEVER else str(self.leave)
        return {"radius": self.radius, "leave": leave, "pull": self.pull}

    @property
    def label(self) -> str:
        """``radius=0.6sqrt,leave=never,pull=mean``: every option."""
        return ",".join(f"{k}={v}" for k, v in self.options().items())

    @property
    def changes(self) -> str:
        """The options that differ from the default, as :attr:`label` writes them ("" for the
        default rules)."""
        default = Rules().options()
        return ",".join(f"{k}={v}" for k, v in self.options().items() if default[k] != v)

    def to_dict(self) -> dict[str, str]:
        """JSON-able form: only the options that differ from the default (``{}`` for the
        default rules, so that what was stored before the options existed keeps its keys)."""
        default = Rules().options()
        return {k: v for k, v in self.options().items() if default[k] != v}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Rules:
        """Inverse of :meth:`to_dict` (missing options keep their default); unknown keys and
        bad values are refused."""
        extra = set(d) - {"radius", "leave", "pull"}
        if extra:
            raise HitabError(f"foraging rules: unknown option(s) {', '.join(sorted(extra))}")
        leave = str(d.get("leave", "never")).strip()
        if leave == "never":
            steps = NEVER
        elif leave.isdigit() and int(leave) >= 1:
            steps = int(leave)
        else:
            raise HitabError(
                f"foraging rules: leave must be 'never' or a number of steps >= 1, got {leave!r}"
            )
        return cls(str(d.get("radius", RADIUS[0])), steps, str(d.get("pull", PULL[0])))

    @classmethod
    def parse(cls, text: str) -> Rules:
        """Rules from ``"radius=2sqrt,leave=100"`` (options left out keep their default; ``""``
        or ``"default"`` are the default rules)."""
        values = parse_pairs(text, "foraging rules", "leave=100")
        return cls() if values is None else cls.from_dict(values)


__all__ = ["NEVER", "PULL", "RADIUS", "ROOT_FACTORS", "Rules", "parse_pairs"]

"""The fields of the dissertation's box-foraging experiments (section 7.4), and the trainer's.

A :class:`Field` is the scene of an experiment: how many agents, the field's size, and what
each box needs. The experiments (:mod:`hitab.experiments.foraging`) and the trainer build their
worlds from these, so both use the same scenes.
"""

from __future__ import annotations

from dataclasses import dataclass

from hitab.domains.foraging.rules import Rules
from hitab.domains.foraging.world import Foraging


@dataclass(frozen=True)
class Field:
    """The scene of one experiment.

    Args:
        agents: number of agents.
        size: the field's width and height.
        boxes: the need of each box (agents that must hold it before it moves).
    """

    agents: int
    size: tuple[float, float]
    boxes: tuple[int, ...]

    def world(self, seed: int, n_agents: int | None = None, rules: Rules | None = None) -> Foraging:
        """A world of this field (``n_agents`` agents, default :attr:`agents`) under ``rules``
        (default: the default rules)."""
        n = self.agents if n_agents is None else n_agents
        return Foraging(n, seed, size=self.size, boxes=self.boxes, rules=rules)


FIELDS: dict[str, Field] = {
    # The dissertation does not give exp1's boxes: ten boxes that each need five agents (the
    # second experiment's count, all small), as docs/foraging.md says; "exp1-mixed" is the other
    # reading, the second experiment's boxes.
    "exp1": Field(50, (200.0, 200.0), (5,) * 10),
    "exp1-mixed": Field(50, (200.0, 200.0), (5,) * 8 + (25,) * 2),
    "exp2": Field(50, (200.0, 200.0), (5,) * 8 + (25,) * 2),
    # "the environment expanded to 255x225" (line 1631); "exp3-square" is the 225 x 225 field
    # used before (a square, as the other experiments' fields are).
    "exp3": Field(625, (255.0, 225.0), (5,) * 25 + (25,) * 5 + (125,)),
    "exp3-square": Field(625, (225.0, 225.0), (5,) * 25 + (25,) * 5 + (125,)),
}
"""The experiments' fields by name (dissertation section 7.4), and their variants."""


def trainer_world(n_agents: int, seed: int) -> Foraging:
    """The world the trainer builds for a team of ``n_agents``: the third experiment's field
    for 625 agents or more, else the default 200 x 200 field with ten 5-agent boxes."""
    big = FIELDS["exp3"]
    if n_agents >= big.agents:
        return big.world(seed, n_agents)
    return Foraging(n_agents, seed)

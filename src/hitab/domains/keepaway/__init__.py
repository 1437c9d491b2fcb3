"""Keepaway 3 v 2 (dissertation chapter 6): the world, its takers, the keepers' vocabulary, the
keepaway framework's baselines and their measurement, both decompositions' demonstrators and
their training with behavior bootstrapping (``docs/keepaway.md``)."""

import math

from hitab.domains.keepaway import vocabulary as _vocabulary  # noqa: F401  (sets VOCABULARY)
from hitab.domains.keepaway.episodes import Episodes
from hitab.domains.keepaway.physics import ServerParams
from hitab.domains.keepaway.training import CURRICULUM
from hitab.domains.keepaway.world import KEEPERS, Keepaway
from hitab.domains.spec import DomainSpec
from hitab.model.automaton import Automaton, State, StateKind
from hitab.model.refs import Ref

TRAINER_TAKER_SPEED = 0.25
"""The takers' speed in the trainer: a quarter, as the dissertation slowed them "to ease the
collection of training examples" (line 1420)."""


def trainer_world(n_agents: int, seed: int) -> Keepaway:
    """The trainer's world: whole fields of three keepers (at least one field), so that every
    keeper is an agent that can run the behavior being trained (the trainee's teammates run
    the current version), with slow takers."""
    fields = max(1, math.ceil(n_agents / KEEPERS))
    return Keepaway(fields * KEEPERS, seed, taker_speed=TRAINER_TAKER_SPEED)


def trainer_draft() -> Automaton:
    """A keeper to drive from the framework's basic behaviors: get open, intercept the ball,
    hold it, pass it (and yell), wait for a pass; reading who is closest to the ball, whether
    I have it, whether a taker is close and whether I was yelled at."""
    b = StateKind.BEHAVIOR
    return Automaton(
        "keeper",
        (
            State("start", StateKind.START),
            State("get-open", b, Ref("get-open")),
            State("intercept", b, Ref("intercept")),
            State("hold", b, Ref("hold-ball")),
            State("pass", b, Ref("pass-and-yell")),
            State("receive", b, Ref("receive")),
        ),
        (
            Ref("closest-to-ball"),
            Ref("possess-ball"),
            Ref("defender-close"),
            Ref("i-was-yelled-at"),
        ),
    )


DOMAIN = DomainSpec(
    Keepaway,
    "three keepers keep the ball from two takers in the soccer server's keepaway (chapter 6)",
    make=trainer_world,
    draft=trainer_draft,
    curriculum=CURRICULUM,
)

__all__ = ["DOMAIN", "Episodes", "Keepaway", "ServerParams", "trainer_draft", "trainer_world"]

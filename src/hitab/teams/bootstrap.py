"""Behavior bootstrapping (dissertation section 6.1): training coordination in a flat team.

A homogeneous behavior that needs coordination is trained one agent at a time, in the context of
the others: "an agent is initially trained to perform a rudimentary version of the desired
behavior in the context of do-nothing teammates. The rudimentary behavior is then distributed to
all other agents, and another randomly chosen agent is trained on a slightly more capable
behavior in the context of the teammates performing the rudimentary behavior" (lines
1374-1376). And "the primary difference [from training one agent] is waiting for the non-training
agents to be in a relevant state before collecting a new example" (line 1383).

:class:`Bootstrap` runs that protocol on a :class:`~hitab.training.session.TrainingSession` (or a
flat :class:`~hitab.teams.session.TeamSession`) whose world holds the whole team:

- round 0: the trainee's teammates are held in ``start`` (they do nothing);
- :meth:`Bootstrap.distribute` ends a round: the automaton is learned, every agent runs it, and
  a teammate drawn at random becomes the trainee of the next round;
- :attr:`Bootstrap.relevant` is the demonstrator's recording condition (the session's
  ``record_when``): while it is false, the trainee is still driven but nothing is recorded.

:func:`bootstrap` drives the rounds with scripted teachers, as a human demonstrator would, each
round with its own teacher and condition (the order of lines 1416 and 1465).

**Choice** (the text does not say): the session holds one automaton for the whole team, so the
teammates run the version learned last: the one distributed when the round began, and, within a
round, each version the corrections of testing mode relearn. A round demonstrated in training
mode only keeps the teammates on the distributed version throughout.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from hitab.errors import HitabError
from hitab.model.features import IntArray
from hitab.model.world import World
from hitab.training.library import SampleCounts
from hitab.training.session import TrainingSession
from hitab.training.teacher import Teacher, TeacherRun, View, coach, run_teacher

Relevant = Callable[[TrainingSession], bool]
"""``relevant(session)``: whether the other agents are in a state worth recording now."""


class Bootstrap:
    """Behavior bootstrapping on one session (see the module docstring).

    Args:
        session: the session; its world's agents are the team, ``session.trainee`` the first
            trainee.
        seed: seed of the draw of each round's trainee.
        relevant: the recording condition of the first round (None: always record).

    Raises:
        HitabError: a team of one agent (there is nobody to bootstrap with).
    """

    def __init__(
        self, session: TrainingSession, *, seed: int = 0, relevant: Relevant | None = None
    ) -> None:
        if session.world.n_agents < 2:
            raise HitabError("behavior bootstrapping needs a team of at least two agents")
        self.session = session
        self.rng = np.random.default_rng(seed)
        self.round = 0
        """The current round: 0 among do-nothing teammates, k after k distributions."""
        self.trainees: list[int] = [session.trainee]
        """The trainee of every round so far."""
        self.relevant = relevant
        session.held = self._teammates_mask()

    @property
    def relevant(self) -> Relevant | None:
        """The recording condition (the session's ``record_when``)."""
        return self.session.record_when

    @relevant.setter
    def relevant(self, condition: Relevant | None) -> None:
        self.session.record_when = condition

    def teammates(self) -> IntArray:
        """The agents other than the trainee."""
        n = self.session.world.n_agents
        return np.flatnonzero(np.arange(n) != self.session.trainee)

    def _teammates_mask(self) -> np.ndarray:
        mask = np.ones(self.session.world.n_agents, dtype=bool)
        mask[self.session.trainee] = False
        return mask

    def set_trainee(self, agent: int) -> None:
        """Train ``agent`` instead (the demonstrator's pick, not the draw): in round 0 the held
        teammates follow, so the new trainee is free and the old one idles with the others."""
        self.session.set_trainee(agent)
        self.trainees[-1] = agent
        if self.round == 0:
            self.session.held = self._teammates_mask()

    def distribute(self) -> int:
        """End the round: learn the automaton, let every agent run it, pick the next trainee.

        Returns:
            the next round's trainee, drawn uniformly from the teammates.
        """
        s = self.session
        s.learn()
        s.held = None  # from now on the teammates run the current version
        nxt = int(self.rng.choice(self.teammates()))
        s.set_trainee(nxt)
        self.round += 1
        self.trainees.append(nxt)
        return nxt


@dataclass(frozen=True)
class BootstrapRound:
    """One round of :func:`bootstrap`: who demonstrates what, when it is worth recording.

    Args:
        teacher: the round's demonstrator.
        episodes: episodes in the round.
        steps: at most this many steps per episode.
        relevant: the round's recording condition (None: always record).
        corrections: whether episodes after the demonstrations are in testing mode, the
            teacher correcting the learned automaton (True), or demonstrations too (False).
        stop: ends an episode early.
        demonstrations: episodes in training mode at the start of the round; 0 makes the
            round correct the distributed behavior from its first episode (the demonstrator
            watches the team and steps in only where the new transition is needed).
        place: sets up this round's episodes instead of :func:`bootstrap`'s ``place``.
    """

    teacher: Teacher
    episodes: int
    steps: int
    relevant: Relevant | None = None
    corrections: bool = True
    stop: Callable[[View], bool] | None = None
    demonstrations: int = 1
    place: Callable[[World, int], None] | None = None


@dataclass(frozen=True)
class RoundLog:
    """What one round of :func:`bootstrap` did.

    Attributes:
        round: its index.
        trainee: the agent trained.
        runs: one :class:`~hitab.training.teacher.TeacherRun` per episode.
        counts: the session's sample counts at the end of the round.
    """

    round: int
    trainee: int
    runs: tuple[TeacherRun, ...]
    counts: SampleCounts


def bootstrap(
    session: TrainingSession,
    rounds: Sequence[BootstrapRound],
    place: Callable[[World, int], None],
    *,
    seed: int = 0,
    after_round: Callable[[Bootstrap, RoundLog], None] | None = None,
) -> list[RoundLog]:
    """Train by behavior bootstrapping: each round among the previous round's behavior.

    Every episode starts with ``place(world, episode)`` (the demonstrator sets the scene; a
    global episode counter; a round's own ``place`` wins) and :meth:`TrainingSession.restart`.
    The round's first ``demonstrations`` episodes (one by default) are in training mode; the
    others are corrections (testing mode) unless the round says not. After each round but the
    last the behavior is distributed.

    Args:
        session: the session (its world holds the team).
        rounds: the rounds, in training order.
        place: sets up each episode.
        seed: seed of the trainees' draw.
        after_round: called after every round (e.g. to measure the team).

    Returns:
        one log per round.
    """
    boot = Bootstrap(session, seed=seed)
    logs: list[RoundLog] = []
    episode = 0
    for k, r in enumerate(rounds):
        boot.relevant = r.relevant
        runs = []
        for e in range(r.episodes):
            (r.place or place)(session.world, episode)
            episode += 1
            session.restart()
            r.teacher.reset()
            correcting = r.corrections and e >= r.demonstrations
            drive = coach if correcting else run_teacher
            runs.append(drive(session, r.teacher, r.steps, stop=r.stop))
        log = RoundLog(k, session.trainee, tuple(runs), session.counts)
        logs.append(log)
        if after_round is not None:
            after_round(boot, log)
        if k + 1 < len(rounds):
            boot.distribute()
    boot.relevant = None
    return logs


__all__ = ["Bootstrap", "BootstrapRound", "Relevant", "RoundLog", "bootstrap"]

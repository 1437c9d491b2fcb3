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

A curriculum lesson with rounds (:class:`~hitab.training.curriculum.Round`) drives the rounds
with scripted teachers, as a human demonstrator would, each round with its own teacher and
condition (the order of lines 1416 and 1465); the web trainer drives them by hand.

The protocol needs a session only, not a team of controllers, which is why it lives here, beside
the session, and not in :mod:`hitab.teams`.

**Choice** (the text does not say): the session holds one automaton for the whole team, so the
teammates run the version learned last: the one distributed when the round began, and, within a
round, each version the corrections of testing mode relearn. A round demonstrated in training
mode only keeps the teammates on the distributed version throughout.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hitab.errors import HitabError
from hitab.model.features import IntArray
from hitab.training.session import TrainingSession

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


__all__ = ["Bootstrap", "Relevant"]

"""The ball-servoing curriculum (dissertation section 4.2.1): four behaviors, four lessons.

Each behavior is taught by its scripted teacher (:mod:`~hitab.domains.servo.teachers`) driving a
:class:`~hitab.training.session.TrainingSession` exactly as a human would: one short
demonstration in training mode (at most :data:`DEMONSTRATION_STEPS` steps), then episodes in
testing mode in which the teacher corrects the learned automaton, until it has had nothing to
correct for :data:`QUIET_EPISODES` episodes (at most :data:`MAX_EPISODES`). Every episode starts
from a random pose 60 to 200 cm from the ball (:func:`~hitab.domains.servo.world.training_pose`);
none starts from the test positions. An episode ends when the behavior's goal (:data:`GOALS`) is
met: the robot reaches the ball, or has stood in ``stop`` for half of :data:`HOLD_STEPS` (or
walked into the pillar).

- ``servo``: the stateful automaton of Figure 4.5 (left, right, forwardL, forwardR);
- ``servo-stateless``: the same behaviors with one forward state, a policy of the features alone;
- ``approach-stop-flat``: approach the ball and stop when it is close, in one automaton;
- ``approach-stop``: the same, hierarchically: a state running the saved ``servo`` automaton and
  a ``stop`` state, reading only the ball's size.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from hitab.domains.servo.teachers import (
    MonolithicTeacher,
    StatefulTeacher,
    StatelessTeacher,
    StopTeacher,
)
from hitab.domains.servo.world import (
    REACH,
    Servo,
    hierarchical_draft,
    monolithic_draft,
    stateful_draft,
    stateless_draft,
    training_pose,
)
from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.model.world import World
from hitab.training.curriculum import Curriculum, Episode, Lesson, Over, agent_session
from hitab.training.teacher import Teacher, View

MAX_STEPS = 480
"""Steps per trial and per training episode: 120 simulated seconds."""
HOLD_STEPS = 8
"""An approach-and-stop trial ends once the robot has stayed in ``stop`` this long (2 s)."""
DEMONSTRATION_STEPS = 40
"""The first episode is a demonstration of at most this many steps (10 s) in training mode."""
QUIET_EPISODES = 3
"""Training ends after this many correction episodes in a row without a correction."""
MAX_EPISODES = 40

GOALS: Mapping[str, str] = {
    "servo": "reach",
    "servo-stateless": "reach",
    "approach-stop-flat": "stop",
    "approach-stop": "stop",
}
"""What each behavior must do: ``"reach"`` (get within 15 cm) or ``"stop"`` (stop within 15 cm)."""


def _servo(world: World) -> Servo:
    if not isinstance(world, Servo):
        raise HitabError(f"the servo curriculum needs a servo world, got {world.name!r}")
    return world


def reached(view: View, ep: Episode) -> bool:
    """The trainee is within :data:`~hitab.domains.servo.world.REACH` of the ball."""
    return bool(_servo(view.world).distance(np.array([view.agent]))[0] <= REACH)


def stopped(view: View, ep: Episode) -> bool:
    """The trainee walked into the pillar, or has stood in ``stop`` for half of
    :data:`HOLD_STEPS`."""
    touched = bool(_servo(view.world).touched[view.agent])
    return touched or (view.state == "stop" and view.steps_in_state >= HOLD_STEPS // 2)


def _place(ep: Episode) -> None:
    _servo(ep.world).set_pose(0, training_pose(ep.rng, ep.index))


def _lesson(
    name: str, summary: str, draft: Callable[[], Automaton], teacher: Callable[[], Teacher]
) -> Lesson:
    over: Over = reached if GOALS[name] == "reach" else stopped
    return Lesson(
        name,
        draft,
        agent_session(lambda s: Servo(1, s.lesson_seed)),
        lambda _: teacher(),
        summary=summary,
        episodes=MAX_EPISODES,
        steps=MAX_STEPS,
        demonstration_steps=DEMONSTRATION_STEPS,
        place=_place,
        over=over,
        quiet=QUIET_EPISODES,
        rng=lambda seed: np.random.default_rng([seed, 1]),
    )


LESSONS: tuple[Lesson, ...] = (
    _lesson("servo", "stateful (Figure 4.5)", stateful_draft, StatefulTeacher),
    _lesson("servo-stateless", "stateless", stateless_draft, StatelessTeacher),
    _lesson(
        "approach-stop-flat", "approach then stop, monolithic", monolithic_draft, MonolithicTeacher
    ),
    _lesson(
        "approach-stop",
        "approach then stop, hierarchical",
        lambda: hierarchical_draft("servo"),
        StopTeacher,
    ),
)
"""The lessons, in training order (``approach-stop`` runs the ``servo`` the first one saved)."""

CURRICULUM = Curriculum(
    "servo", LESSONS, summary="the four ball-servoing behaviors of section 4.2.1"
)
"""The servo curriculum (``hitab train servo``)."""

__all__ = [
    "CURRICULUM",
    "DEMONSTRATION_STEPS",
    "GOALS",
    "HOLD_STEPS",
    "LESSONS",
    "MAX_EPISODES",
    "MAX_STEPS",
    "QUIET_EPISODES",
    "reached",
    "stopped",
]

"""The ball-servoing experiment's design: the behaviors trained, the trials and their settings."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hitab.domains.servo.teachers import (
    MonolithicTeacher,
    StatefulTeacher,
    StatelessTeacher,
    StopTeacher,
)
from hitab.domains.servo.world import (
    START_POSES,
    Servo,
    hierarchical_draft,
    monolithic_draft,
    stateful_draft,
    stateless_draft,
)
from hitab.model.automaton import Automaton
from hitab.training.teacher import Teacher

MAX_STEPS = 480
"""Steps per trial and per training episode: 120 simulated seconds."""
HOLD_STEPS = 8
"""An approach-and-stop trial ends once the robot has stayed in ``stop`` this long (2 s)."""
EVAL_SEED = 421
"""Seed of the test trials (distinct from every training seed)."""
DEMONSTRATION_STEPS = 40
"""The first episode is a demonstration of at most this many steps (10 s) in training mode."""
QUIET_EPISODES = 3
"""Training ends after this many correction episodes in a row without a correction."""
MAX_EPISODES = 40


@dataclass(frozen=True)
class Task:
    """One behavior the experiment trains.

    Attributes:
        name: its library name.
        title: how the report calls it.
        draft: builds the automaton's structure.
        teacher: builds its scripted demonstrator.
        kind: ``"reach"`` (get within 15 cm) or ``"stop"`` (stop within 15 cm).
        reuses: the library automaton it runs as a state, if any.
    """

    name: str
    title: str
    draft: Callable[[], Automaton]
    teacher: Callable[[], Teacher]
    kind: str
    reuses: str | None = None


TASKS: dict[str, Task] = {
    t.name: t
    for t in (
        Task("servo", "stateful (Figure 4.5)", stateful_draft, StatefulTeacher, "reach"),
        Task("servo-stateless", "stateless", stateless_draft, StatelessTeacher, "reach"),
        Task(
            "approach-stop-flat",
            "approach then stop, monolithic",
            monolithic_draft,
            MonolithicTeacher,
            "stop",
        ),
        Task(
            "approach-stop",
            "approach then stop, hierarchical",
            lambda: hierarchical_draft("servo"),
            StopTeacher,
            "stop",
            reuses="servo",
        ),
    )
}
"""The behaviors, in training order (``approach-stop`` reuses ``servo``)."""


@dataclass(frozen=True)
class Trials:
    """Results of running one behavior from the three starting positions.

    Attributes:
        kind: ``"reach"`` or ``"stop"``.
        success: array of shape (3, trials), whether each trial succeeded.
        seconds: array of shape (3, trials), time to the ball (reach) or to stopping (stop), NaN
            where the trial failed.
    """

    kind: str
    success: np.ndarray
    seconds: np.ndarray

    @property
    def trials(self) -> int:
        """Trials per starting position."""
        return int(self.success.shape[1])

    @property
    def successes(self) -> int:
        """Successful trials over all positions."""
        return int(self.success.sum())

    def per_start(self) -> list[int]:
        """Successful trials per starting position."""
        return [int(k) for k in self.success.sum(axis=1)]

    def times(self, start: int | None = None) -> np.ndarray:
        """Seconds of the successful trials, from one position or from all."""
        t = self.seconds if start is None else self.seconds[start]
        out: np.ndarray = t[np.isfinite(t)]
        return out


def _trial_world(trials: int, seed: int) -> Servo:
    w = Servo(3 * trials, seed)
    for i in range(3 * trials):
        w.set_pose(i, START_POSES[i // trials])
    return w


__all__ = [
    "DEMONSTRATION_STEPS",
    "EVAL_SEED",
    "HOLD_STEPS",
    "MAX_EPISODES",
    "MAX_STEPS",
    "QUIET_EPISODES",
    "TASKS",
    "Task",
    "Trials",
]

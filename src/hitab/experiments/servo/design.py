"""The ball-servoing experiment's design: the behaviors trained, the trials and their settings."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hitab.domains.servo.training import (
    CURRICULUM,
    DEMONSTRATION_STEPS,
    GOALS,
    HOLD_STEPS,
    MAX_EPISODES,
    MAX_STEPS,
    QUIET_EPISODES,
)
from hitab.domains.servo.world import START_POSES, Servo

EVAL_SEED = 421
"""Seed of the test trials (distinct from every training seed)."""


@dataclass(frozen=True)
class Task:
    """One behavior the experiment measures (the lesson of :mod:`hitab.domains.servo.training`
    that trains it has the same name).

    Attributes:
        name: its library name.
        title: how the report calls it.
        kind: ``"reach"`` (get within 15 cm) or ``"stop"`` (stop within 15 cm).
    """

    name: str
    title: str
    kind: str


TASKS: dict[str, Task] = {
    lesson.name: Task(lesson.name, lesson.summary, GOALS[lesson.name])
    for lesson in CURRICULUM.plan()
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

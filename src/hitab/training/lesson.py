"""What a lesson of a curriculum says: :class:`Lesson` and its bootstrapping :class:`Round`, and
what their hooks see (:class:`Setup` before a lesson, :class:`Episode` during one).

:mod:`hitab.training.curriculum` describes curricula and re-exports every name; the episode loop
that runs a lesson is :mod:`hitab.training.teaching`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.model.world import World
from hitab.training.bootstrap import Relevant
from hitab.training.library import Library
from hitab.training.session import TrainingSession
from hitab.training.teacher import Teacher, View


@dataclass(frozen=True)
class Setup:
    """What a lesson's factories see before it starts.

    Attributes:
        library: the curriculum's library (the lessons before this one saved into it).
        seed: the curriculum's seed.
        lesson_seed: this lesson's seed.
        trained: what the lessons run before it in this run trained, by name (as trained:
            before trimming).
    """

    library: Library
    seed: int
    lesson_seed: int
    trained: Mapping[str, Automaton]

    def automaton(self, name: str, library: Library | None = None) -> Automaton:
        """The automaton ``name`` an earlier lesson trains: as this run trained it, else (that
        lesson was not run this time) the latest version in ``library`` (default: the
        curriculum's).

        Raises:
            HitabError: neither has it (naming the lesson to run first).
        """
        if name in self.trained:
            return self.trained[name]
        lib = library if library is not None else self.library
        if name not in lib:
            raise HitabError(
                f"this lesson needs {name!r}, which is not in the library {lib.world!r}: "
                f"run the lesson {name!r} first"
            )
        return lib.get(name)


@dataclass
class Episode:
    """One episode of a lesson, as the lesson's hooks see it (they may change the scene).

    Attributes:
        session: the session being taught.
        rng: the lesson's generator, one per lesson run, shared by all its hooks.
        seed: the curriculum's seed.
        index: the episode's index in the lesson (counted across rounds).
        round: the bootstrapping round (0 in a lesson without rounds).
        start: the world's time when the episode's runs began (after ``place``).
        notes: the hooks' own memory, kept for the whole lesson run (e.g. a counter).
    """

    session: TrainingSession
    rng: np.random.Generator
    seed: int
    index: int = 0
    round: int = 0
    start: int = 0
    notes: dict[str, Any] = field(default_factory=dict)

    @property
    def world(self) -> World:
        """The session's world (the agents' world of a team)."""
        return self.session.base_world


Hook = Callable[[Episode], None]
"""``hook(episode)``: the demonstrator changes the scene (places a robot, drags a target)."""
Over = Callable[[View, Episode], bool]
"""``over(view, episode)``: whether the episode is done (checked before every step)."""
Steps = int | Callable[[Episode], int]
"""Steps of a run: a number, or drawn by the lesson (``steps(episode)``, before each run)."""
TeacherFn = Callable[[int], Teacher]
"""``teacher(lesson_seed)``: builds the lesson's (or a round's) demonstrator."""
SessionFn = Callable[[Setup, Automaton], TrainingSession]
"""``session(setup, draft)``: the session a lesson is taught in."""


def agent_session(
    world: Callable[[Setup], World], *, bindings: Mapping[str, str] | None = None
) -> SessionFn:
    """A lesson's session on ``world(setup)``, agent 0 the trainee, in the curriculum's library.

    Args:
        world: builds the lesson's world (usually from ``setup.lesson_seed``).
        bindings: the target each parameter of the draft is bound to while training.
    """

    def make(setup: Setup, draft: Automaton) -> TrainingSession:
        return TrainingSession(world(setup), draft, library=setup.library, bindings=bindings)

    return make


@dataclass(frozen=True)
class Round:
    """One round of behavior bootstrapping in a :class:`Lesson` (section 6.1).

    Every field left None is the lesson's; the others override it for the round's episodes.
    Before the first round the trainee's teammates are held in ``start``; after each round but
    the last the behavior is distributed and another trainee is drawn
    (:meth:`~hitab.training.bootstrap.Bootstrap.distribute`).

    Attributes:
        episodes: episodes in the round.
        steps: at most this many steps per run.
        demonstrations: episodes in training mode at the start of the round; 0 makes the round
            correct the distributed behavior from its first episode.
        teacher: the round's demonstrator.
        teaches: the from-states whose decisions the demonstrator corrects (one new transition
            per round, line 1416).
        relevant: when an example is worth recording: "waiting for the non-training agents to
            be in a relevant state before collecting a new example" (line 1383).
        place: sets up each of the round's episodes.
        over: ends each of the round's episodes.
    """

    episodes: int
    steps: Steps | None = None
    demonstrations: int | None = None
    teacher: TeacherFn | None = None
    teaches: frozenset[str] | None = None
    relevant: Relevant | None = None
    place: Hook | None = None
    over: Over | None = None


@dataclass(frozen=True)
class Lesson:
    """How one automaton is taught (:mod:`hitab.training.curriculum` says how an episode goes).

    Attributes:
        name: the automaton's library name.
        draft: builds its structure: the states and features it trains.
        session: builds the session it is taught in (:func:`agent_session` for an agent).
        teacher: builds its demonstrator from the lesson's seed.
        summary: one line for humans.
        episodes: at most this many episodes.
        steps: at most this many steps per run.
        demonstrations: the first episodes, in training mode; the others correct.
        demonstration_steps: at most this many steps per run of a demonstration (default:
            ``steps``).
        runs: runs per episode (the demonstrator changes something between them).
        place: sets up each episode (its preconditions), before the automata restart.
        restart: restart every automaton after ``place`` (False: go on where the last episode
            ended, or where ``place`` put the team).
        before_run: called before each run of an episode.
        scene: called before every step (e.g. the demonstrator takes a box away).
        over: ends an episode early.
        teaches: the from-states whose decisions the demonstrator corrects (None: all).
        relevant: when an example is worth recording (None: always).
        quiet: the lesson is done once this many correction episodes in a row needed no
            correction (None: it runs all its episodes).
        enough: the lesson is done once this holds (checked before every episode).
        rounds: rounds of behavior bootstrapping (:class:`Round`); empty: none.
        seed: the lesson's seed offset (default: its index in the curriculum).
        rng: makes the hooks' generator from the lesson's seed.
    """

    name: str
    draft: Callable[[], Automaton]
    session: SessionFn
    teacher: TeacherFn
    summary: str = ""
    episodes: int = 1
    steps: Steps = 100
    demonstrations: int = 1
    demonstration_steps: int | None = None
    runs: int = 1
    place: Hook | None = None
    restart: bool = True
    before_run: Hook | None = None
    scene: Hook | None = None
    over: Over | None = None
    teaches: frozenset[str] | None = None
    relevant: Relevant | None = None
    quiet: int | None = None
    enough: Callable[[TrainingSession], bool] | None = None
    rounds: tuple[Round, ...] = ()
    seed: int | None = None
    rng: Callable[[int], np.random.Generator] = np.random.default_rng

    def __post_init__(self) -> None:
        for what in ("episodes", "runs"):
            if getattr(self, what) < 1:
                raise HitabError(
                    f"lesson {self.name!r}: {what} must be at least 1, got {getattr(self, what)}"
                )

    def outline(self) -> dict[str, Any]:
        """The lesson as JSON-able data for listings: name, summary, what it trains, how long."""
        draft = self.draft()
        return {
            "name": self.name,
            "summary": self.summary,
            "states": [s.name for s in draft.states],
            "features": [str(f) for f in draft.features],
            "episodes": sum(r.episodes for r in self.rounds) if self.rounds else self.episodes,
            "rounds": len(self.rounds),
        }


__all__ = [
    "Episode",
    "Hook",
    "Lesson",
    "Over",
    "Round",
    "SessionFn",
    "Setup",
    "Steps",
    "TeacherFn",
    "agent_session",
]

"""Curricula: how a world's behaviors are taught, lesson by lesson, by scripted demonstrators.

Every trained behavior of an experiment is produced by a script anyone can rerun (design section
4). This module is the one way to write that script, for every world. A :class:`Curriculum` is
an ordered set of :class:`Lesson` (built from options, if it has any); each lesson trains one
automaton and says, as data:

- **what** it trains: the automaton's library ``name`` and its ``draft`` (the states and the
  features the demonstrator chose);
- **where**: ``session`` builds the session it is taught in, a
  :class:`~hitab.training.session.TrainingSession` on a world for an agent (:func:`agent_session`)
  or a :class:`~hitab.teams.session.TeamSession` on a team for a controller: the one session
  protocol, so a controller's lesson reads like an agent's;
- **who** teaches: ``teacher`` builds the :class:`~hitab.training.teacher.Teacher`; ``teaches``
  limits its corrections to decisions from some states (the states a round trains);
- **how an episode goes**: ``place`` sets up its scene (the lesson's preconditions), the
  automata restart (``restart``), then ``runs`` runs of at most ``steps`` steps each, every run
  after ``before_run``, every step after ``scene``, a run ending early when ``over`` says the
  episode is done. The first ``demonstrations`` episodes are demonstrations in training mode
  (:func:`~hitab.training.teacher.run_teacher`), the others corrections in testing mode
  (:func:`~hitab.training.teacher.coach`), the train, test, correct cycle of section 4.1;
- **when the lesson is done**: after ``episodes`` episodes, or once ``quiet`` correction
  episodes in a row needed no correction, or once ``enough`` holds;
- **rounds** of behavior bootstrapping (section 6.1, :class:`Round`): each round overrides some
  of the above (its teacher, focus, recording condition, episodes, scene); between rounds the
  behavior is distributed to the whole team (:class:`~hitab.training.bootstrap.Bootstrap`).

:meth:`Curriculum.run` teaches the lessons in order into a library and saves each automaton
there (trimmed; the examples whole). A lesson's seed is ``SEED_STRIDE * seed + lesson.seed``
(its index by default), and its hooks share one generator drawn from it (``lesson.rng``), so the
same seed trains the same automata. Worlds declare their curriculum in their
:class:`~hitab.domains.spec.DomainSpec`; ``hitab train DOMAIN`` and the web trainer run it through
:meth:`~hitab.domains.spec.DomainSpec.train`.

The parts: what a lesson says is :mod:`hitab.training.lesson`, the episode loop that teaches one
:mod:`hitab.training.teaching`; this module orders lessons and offers options, and re-exports
every public name of the other two, so a world imports its curriculum from here alone.

Written here because a curriculum of demonstrations is what HiTAB adds; no library schedules a
demonstrator's episodes, corrections and bootstrapping rounds.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.training.lesson import (
    Episode,
    Hook,
    Lesson,
    Over,
    Round,
    SessionFn,
    Setup,
    Steps,
    TeacherFn,
    agent_session,
)
from hitab.training.library import Library
from hitab.training.teaching import (
    AfterEpisode,
    AfterRound,
    EpisodeLog,
    RoundLog,
    Taught,
    teach_lesson,
)

SEED_STRIDE = 1000
"""A lesson's seed is ``SEED_STRIDE * seed + offset``: lessons of one run never share a seed."""


@dataclass(frozen=True)
class Option:
    """A choice a curriculum offers (``hitab train DOMAIN --NAME VALUE``).

    Attributes:
        name: the option's name (a Python identifier; ``--name`` on the command line, with
            ``-`` for ``_``).
        help: one line for humans.
        default: its value when not given.
        parse: reads a value given as text (raising :class:`~hitab.errors.HitabError` with a
            message naming what is expected).
        repeatable: given several times, the values form a tuple.
    """

    name: str
    help: str
    default: Any
    parse: Callable[[str], Any] = str
    repeatable: bool = False


LessonsFn = Callable[..., tuple[Lesson, ...]]
"""``lessons(**options)``: a curriculum's lessons for its options' values."""


@dataclass(frozen=True)
class Curriculum:
    """A world's lessons, in training order (dependencies first).

    Attributes:
        name: the curriculum's name (usually its world's).
        lessons: the lessons, or a function of the options' values that builds them.
        options: the choices it offers (:class:`Option`).
        summary: one line for humans.
        export: ``export(library, taught, options)``, the trained behaviors as the JSON
            document the world's experiments read (``hitab train DOMAIN --out FILE``); None:
            the library holds everything.
    """

    name: str
    lessons: tuple[Lesson, ...] | LessonsFn
    options: tuple[Option, ...] = ()
    summary: str = ""
    export: Callable[[Library, Mapping[str, Taught], Mapping[str, Any]], dict[str, Any]] | None = (
        None
    )

    def values(self, **given: Any) -> dict[str, Any]:
        """Every option's value: ``given`` (already parsed), else its default.

        Raises:
            HitabError: an option the curriculum does not offer.
        """
        known = {o.name: o for o in self.options}
        bad = sorted(set(given) - set(known))
        if bad:
            offered = ", ".join(known) or "none"
            raise HitabError(
                f"curriculum {self.name!r} has no option {', '.join(bad)} (options: {offered})"
            )
        return {n: given.get(n, o.default) for n, o in known.items()}

    def parse(self, given: Mapping[str, Sequence[str]]) -> dict[str, Any]:
        """Options given as text (each option's values in order) read with their ``parse``.

        Raises:
            HitabError: an unknown option, a value that does not parse, or an option that is
                not repeatable given twice.
        """
        known = {o.name: o for o in self.options}
        self.values(**dict.fromkeys(given))  # names first
        out: dict[str, Any] = {}
        for n, texts in given.items():
            o = known[n]
            if not o.repeatable and len(texts) > 1:
                raise HitabError(f"option --{n.replace('_', '-')} is given more than once")
            parsed = [o.parse(t) for t in texts]
            out[n] = tuple(parsed) if o.repeatable else parsed[0]
        return out

    def plan(self, **options: Any) -> tuple[Lesson, ...]:
        """The lessons for these option values (see :meth:`values`).

        Raises:
            HitabError: an unknown option, or two lessons of one name.
        """
        values = self.values(**options)
        lessons = self.lessons if isinstance(self.lessons, tuple) else self.lessons(**values)
        names = [lesson.name for lesson in lessons]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise HitabError(f"curriculum {self.name!r} teaches {', '.join(twice)} twice")
        return tuple(lessons)

    def select(self, names: Sequence[str] | None = None, **options: Any) -> tuple[Lesson, ...]:
        """The lessons to teach, in training order: all, or those ``names`` names.

        Raises:
            HitabError: an unknown lesson or option.
        """
        plan = self.plan(**options)
        known = [lesson.name for lesson in plan]
        unknown = [n for n in names or () if n not in known]
        if unknown:
            raise HitabError(
                f"curriculum {self.name!r} has no lesson {', '.join(unknown)} "
                f"(lessons: {', '.join(known)})"
            )
        return plan if names is None else tuple(x for x in plan if x.name in names)

    def run(
        self,
        library: Library,
        seed: int = 0,
        *,
        options: Mapping[str, Any] | None = None,
        lessons: Sequence[str] | None = None,
        after_episode: AfterEpisode | None = None,
        after_round: AfterRound | None = None,
        progress: Callable[[Lesson], None] | None = None,
    ) -> dict[str, Taught]:
        """Teach the lessons in order into ``library``; save each automaton there.

        Args:
            library: the library of the world's agents; a lesson on a team saves where its
                session's library says (a controller level's library in the same database).
            seed: the curriculum's seed (lesson ``k`` is seeded ``SEED_STRIDE * seed + k``
                unless it names its own offset).
            options: the options' values (see :meth:`values`).
            lessons: teach only these (by name; the others' automata are the library's).
            after_episode: called after every episode.
            after_round: called after every round of bootstrapping.
            progress: called with each lesson before it is taught.

        Returns:
            what each lesson taught, by name, in training order.

        Raises:
            HitabError: an unknown lesson or option, or a lesson that cannot be taught (e.g.
                its prerequisites are neither taught in this run nor in the library).
        """
        plan = self.plan(**dict(options or {}))
        wanted = {lesson.name for lesson in self.select(lessons, **dict(options or {}))}
        out: dict[str, Taught] = {}
        trained: dict[str, Automaton] = {}
        for k, lesson in enumerate(plan):
            if lesson.name not in wanted:
                continue
            if progress is not None:
                progress(lesson)
            offset = k if lesson.seed is None else lesson.seed
            setup = Setup(library, seed, SEED_STRIDE * seed + offset, dict(trained))
            taught = teach_lesson(lesson, setup, after_episode, after_round)
            trained[lesson.name] = taught.automaton
            out[lesson.name] = taught
        return out


__all__ = [
    "SEED_STRIDE",
    "AfterEpisode",
    "AfterRound",
    "Curriculum",
    "Episode",
    "EpisodeLog",
    "Hook",
    "Lesson",
    "Option",
    "Over",
    "Round",
    "RoundLog",
    "SessionFn",
    "Setup",
    "Steps",
    "Taught",
    "TeacherFn",
    "agent_session",
]

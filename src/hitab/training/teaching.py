"""How a lesson is taught: the episode loop, written once for every lesson and round, and what it
reports (:class:`Taught`, :class:`EpisodeLog`, :class:`RoundLog`).

:func:`teach_lesson` runs one :class:`~hitab.training.lesson.Lesson` as
:mod:`hitab.training.curriculum` describes (that module re-exports the records here): its
episodes, or its rounds of bootstrapping with the behavior distributed between them, each
episode set up, restarted and run by the lesson's teacher (demonstrations in training mode,
then corrections in testing mode); then it saves the automaton.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, fields, replace
from typing import Any

from hitab.model.automaton import Automaton
from hitab.training.bootstrap import Bootstrap
from hitab.training.lesson import Episode, Lesson, Setup
from hitab.training.library import SampleCounts
from hitab.training.session import Saved, TrainingSession
from hitab.training.teacher import Teacher, TeacherRun, View, coach, run_teacher


@dataclass(frozen=True)
class EpisodeLog:
    """One episode of a lesson.

    Attributes:
        episode: its index in the lesson.
        kind: ``"demonstration"`` (training mode) or ``"correction"`` (testing mode).
        run: what the teacher did (its runs summed).
        counts: the session's sample counts after the episode.
        round: its bootstrapping round (0 without rounds).
    """

    episode: int
    kind: str
    run: TeacherRun
    counts: SampleCounts
    round: int = 0


@dataclass(frozen=True)
class RoundLog:
    """One round of bootstrapping.

    Attributes:
        round: its index.
        trainee: the agent trained in it.
        episodes: its episodes.
        counts: the session's sample counts at the end of the round.
    """

    round: int
    trainee: int
    episodes: tuple[EpisodeLog, ...]
    counts: SampleCounts

    @property
    def corrections(self) -> int:
        """How often the demonstrator stepped in during the round."""
        return sum(e.run.corrections for e in self.episodes)


@dataclass(frozen=True)
class Taught:
    """One lesson, taught.

    Attributes:
        lesson: the lesson.
        automaton: the automaton as trained (the session's, before trimming).
        saved: what the library stored (trimmed), its version and sample counts.
        library: the name of that library (a controller level's is ``"<world>:L<level>"``).
        episodes: every episode.
        rounds: every bootstrapping round (empty without rounds).
        seconds: wall-clock time.
    """

    lesson: Lesson
    automaton: Automaton
    saved: Saved
    library: str
    episodes: tuple[EpisodeLog, ...]
    rounds: tuple[RoundLog, ...] = ()
    seconds: float = 0.0

    @property
    def counts(self) -> SampleCounts:
        """The saved automaton's sample counts."""
        return self.saved.counts

    @property
    def corrections(self) -> int:
        """Corrections over all episodes."""
        return sum(e.run.corrections for e in self.episodes)

    def describe(self) -> str:
        """One line, e.g. ``servo v1: 23 samples, 12 provided, 8 episodes, 10 corrections``
        (``control-forage-1 v1 (foraging:L1): ...`` for a controller level's library)."""
        where = f" ({self.library})" if ":" in self.library else ""
        c = self.counts
        return (
            f"{self.lesson.name} v{self.saved.version}{where}: {c.total} samples, "
            f"{c.provided} provided, {len(self.episodes)} episodes, {self.corrections} corrections"
        )


AfterEpisode = Callable[[Lesson, TrainingSession, EpisodeLog], None]
"""``after_episode(lesson, session, log)``: called after every episode (a learning curve)."""
AfterRound = Callable[[Lesson, TrainingSession, RoundLog], None]
"""``after_round(lesson, session, log)``: called after every round, before the behavior is
distributed (the top level as it stood then)."""


class _Focused(Teacher):
    """A teacher that corrects only decisions from the states in ``teaches``."""

    def __init__(self, teacher: Teacher, teaches: frozenset[str]) -> None:
        self.teacher = teacher
        self.teaches = teaches

    def choose(self, view: View) -> str:
        return self.teacher.choose(view)

    def accepts(self, view: View, state: str) -> bool:
        return view.state not in self.teaches or self.teacher.accepts(view, state)

    def keep_doing(self, view: View) -> bool:
        return self.teacher.keep_doing(view)

    def keeps_default(self, view: View, state: str) -> bool:
        return self.teacher.keeps_default(view, state)

    def reset(self) -> None:
        self.teacher.reset()


class _Teaching:
    """One run of one lesson: the episode loop, written once for every lesson and round."""

    def __init__(
        self,
        lesson: Lesson,
        setup: Setup,
        after_episode: AfterEpisode | None,
        after_round: AfterRound | None,
    ) -> None:
        self.lesson = lesson
        self.setup = setup
        self.session = lesson.session(setup, lesson.draft())
        self.rng = lesson.rng(setup.lesson_seed)
        self.notes: dict[str, Any] = {}
        self.after_episode = after_episode
        self.after_round = after_round
        self.episodes: list[EpisodeLog] = []
        self.rounds: list[RoundLog] = []

    def teacher(self, plan: Lesson) -> Teacher:
        t = plan.teacher(self.setup.lesson_seed)
        return t if plan.teaches is None else _Focused(t, plan.teaches)

    def run(self) -> None:
        lesson, s = self.lesson, self.session
        if not lesson.rounds:
            if lesson.relevant is not None:
                s.record_when = lesson.relevant
            self.stretch(lesson, 0)
            return
        boot = Bootstrap(s, seed=self.setup.lesson_seed)
        for k, r in enumerate(lesson.rounds):
            overrides = {f.name: getattr(r, f.name) for f in fields(r)}
            plan = replace(lesson, **{n: v for n, v in overrides.items() if v is not None})
            boot.relevant = plan.relevant
            first = len(self.episodes)
            self.stretch(plan, k)
            log = RoundLog(k, s.trainee, tuple(self.episodes[first:]), s.counts)
            self.rounds.append(log)
            if self.after_round is not None:
                self.after_round(lesson, s, log)
            if k + 1 < len(lesson.rounds):
                boot.distribute()
        boot.relevant = None

    def stretch(self, plan: Lesson, round_: int) -> None:
        """The episodes of a lesson, or of one round of it."""
        s = self.session
        teacher = self.teacher(plan)
        calm = 0
        for e in range(plan.episodes):
            if plan.enough is not None and plan.enough(s):
                break
            ep = Episode(s, self.rng, self.setup.seed, len(self.episodes), round_, 0, self.notes)
            if plan.place is not None:
                plan.place(ep)
            if plan.restart:
                s.restart()
            teacher.reset()
            ep.start = ep.world.t
            demonstrating = e < plan.demonstrations
            run = self.episode(plan, ep, teacher, demonstrating)
            kind = "demonstration" if demonstrating else "correction"
            log = EpisodeLog(ep.index, kind, run, s.counts, round_)
            self.episodes.append(log)
            if self.after_episode is not None:
                self.after_episode(self.lesson, s, log)
            if not demonstrating and plan.quiet is not None:
                calm = calm + 1 if run.corrections == 0 else 0
                if calm >= plan.quiet:
                    break

    def episode(self, plan: Lesson, ep: Episode, teacher: Teacher, demo: bool) -> TeacherRun:
        """The runs of one episode, their teacher runs summed."""
        runs = [self.one_run(plan, ep, teacher, demo) for _ in range(plan.runs)]
        total = runs[0]
        for run in runs[1:]:
            total = total + run
        return total

    def one_run(self, plan: Lesson, ep: Episode, teacher: Teacher, demo: bool) -> TeacherRun:
        over, scene = plan.over, plan.scene
        if plan.before_run is not None:
            plan.before_run(ep)
        if demo and plan.demonstration_steps is not None:
            steps = plan.demonstration_steps
        else:
            steps = plan.steps if isinstance(plan.steps, int) else plan.steps(ep)
        drive = run_teacher if demo else coach
        return drive(
            self.session,
            teacher,
            steps,
            stop=None if over is None else (lambda v: over(v, ep)),
            scene=None if scene is None else (lambda _: scene(ep)),
        )


def teach_lesson(
    lesson: Lesson,
    setup: Setup,
    after_episode: AfterEpisode | None = None,
    after_round: AfterRound | None = None,
) -> Taught:
    """Teach ``lesson`` in the session it builds from ``setup``; save the automaton there.

    Raises:
        HitabError: the lesson cannot be taught (e.g. an automaton it runs is not in the
            library), or there is nothing to save.
    """
    t0 = time.perf_counter()
    teaching = _Teaching(lesson, setup, after_episode, after_round)
    teaching.run()
    automaton = teaching.session.automaton
    saved = teaching.session.save()
    return Taught(
        lesson,
        automaton,
        saved,
        teaching.session.library.world,
        tuple(teaching.episodes),
        tuple(teaching.rounds),
        time.perf_counter() - t0,
    )


__all__ = ["AfterEpisode", "AfterRound", "EpisodeLog", "RoundLog", "Taught", "teach_lesson"]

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

Written here because a curriculum of demonstrations is what HiTAB adds; no library schedules a
demonstrator's episodes, corrections and bootstrapping rounds.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.model.world import World
from hitab.training.bootstrap import Bootstrap, Relevant
from hitab.training.library import Library, SampleCounts
from hitab.training.session import Saved, TrainingSession
from hitab.training.teacher import Teacher, TeacherRun, View, coach, run_teacher

SEED_STRIDE = 1000
"""A lesson's seed is ``SEED_STRIDE * seed + offset``: lessons of one run never share a seed."""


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
    """How one automaton is taught (see the module docstring for how an episode goes).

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
            t0 = time.perf_counter()
            offset = k if lesson.seed is None else lesson.seed
            setup = Setup(library, seed, SEED_STRIDE * seed + offset, dict(trained))
            teaching = _Teaching(lesson, setup, after_episode, after_round)
            teaching.run()
            automaton = teaching.session.automaton
            saved = teaching.session.save()
            trained[lesson.name] = automaton
            out[lesson.name] = Taught(
                lesson,
                automaton,
                saved,
                teaching.session.library.world,
                tuple(teaching.episodes),
                tuple(teaching.rounds),
                time.perf_counter() - t0,
            )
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

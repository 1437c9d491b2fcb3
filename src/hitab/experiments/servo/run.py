"""Training the ball-servoing behaviors with their teachers, and measuring them in trials."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hitab import stats
from hitab.domains.servo.training import CURRICULUM
from hitab.domains.servo.world import REACH, STEP_SECONDS, Servo
from hitab.errors import HitabError
from hitab.experiments.servo.design import (
    EVAL_SEED,
    HOLD_STEPS,
    MAX_STEPS,
    TASKS,
    Task,
    Trials,
    _trial_world,
)
from hitab.model.automaton import Automaton, Catalog
from hitab.model.refs import Ref
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.training.curriculum import EpisodeLog, Lesson
from hitab.training.library import Library, SampleCounts
from hitab.training.session import Saved, TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import View


def evaluate(
    root: Automaton | Ref | str,
    catalog: Catalog,
    kind: str,
    *,
    trials: int = 10,
    seed: int = EVAL_SEED,
    max_steps: int = MAX_STEPS,
) -> Trials:
    """Run a behavior from the three starting positions, ``trials`` robots from each at once.

    The robots of one world do not see or hinder each other, so each row of the world is an
    independent trial; the whole batch is reproducible from ``seed``.

    Args:
        root: the automaton (or a library reference).
        catalog: resolves it.
        kind: ``"reach"`` or ``"stop"`` (see the module docstring).
        trials: trials per starting position.
        seed: the world's seed.
        max_steps: a trial that has not succeeded by then fails.
    """
    if kind not in ("reach", "stop"):
        raise HitabError(f"kind must be 'reach' or 'stop', got {kind!r}")
    world = _trial_world(trials, seed)
    rt = VectorisedRuntime(world, root, catalog)
    n = world.n_agents
    end = np.full(n, -1)
    ok = np.zeros(n, dtype=bool)
    held = np.zeros(n, dtype=np.intp)
    stop_index = rt.program.root.state_names.index("stop") if kind == "stop" else -1
    for t in range(1, max_steps + 1):
        rt.step()
        open_ = end < 0
        if kind == "reach":
            new = open_ & (world.distance() <= REACH)
            ok |= new
        else:
            held = np.where(rt.stacks()[:, 0] == stop_index, held + 1, 0)
            new = open_ & (held >= HOLD_STEPS)
            ok |= new & (world.distance() <= REACH) & ~world.touched
        end[new] = t
        if (end >= 0).all():
            break
    seconds = np.where(ok, end * STEP_SECONDS, np.nan)
    return Trials(kind, ok.reshape(3, trials), seconds.reshape(3, trials))


def evaluate_teacher(
    task: Task, *, trials: int = 10, seed: int = EVAL_SEED, max_steps: int = MAX_STEPS
) -> Trials:
    """Run the scripted demonstrator itself as the controller (a hand-coded baseline)."""
    world = _trial_world(trials, seed)
    if task.kind != "reach":
        raise HitabError("the teacher baseline is measured for the servo behaviors only")
    lesson = {lesson.name: lesson for lesson in CURRICULUM.plan()}[task.name]
    draft = lesson.draft()
    teacher = lesson.teacher(seed)
    vocab = world.vocabulary()
    states = ["start"] * world.n_agents
    end = np.full(world.n_agents, -1)
    for t in range(1, max_steps + 1):
        world.begin_step()
        for i in range(world.n_agents):
            f = {
                "ball-x": float(world.obs_x[i]),
                "ball-size": float(world.obs_size[i]),
                "ball-visible": float(world.obs_visible[i]),
            }
            states[i] = teacher.choose(View(world.t, states[i], f, world, i, 0))
            run = draft.state(states[i]).run
            if run is not None:
                vocab.behaviors[run.name].step(world, np.array([i]), ())
        world.advance()
        new = (end < 0) & (world.distance() <= REACH)
        end[new] = t
        if (end >= 0).all():
            break
    ok = end >= 0
    seconds = np.where(ok, end * STEP_SECONDS, np.nan)
    return Trials("reach", ok.reshape(3, trials), seconds.reshape(3, trials))


@dataclass(frozen=True)
class CurvePoint:
    """The learning curve after one training episode.

    Attributes:
        episode: the episode.
        counts: the automaton's sample counts after it.
        successes: successful test trials of the automaton as it was then.
    """

    episode: int
    counts: SampleCounts
    successes: int


@dataclass
class Trained:
    """One trained behavior.

    Attributes:
        task: what was trained.
        saved: the stored automaton, its version and sample counts.
        logs: the training episodes.
        curve: the learning curve (empty unless measured).
        seconds: wall-clock training time.
    """

    task: Task
    saved: Saved
    logs: list[EpisodeLog]
    curve: list[CurvePoint] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def corrections(self) -> int:
        """Corrections over all episodes."""
        return sum(log.run.corrections for log in self.logs)


def train_all(
    library: Library,
    seed: int = 0,
    *,
    curve_trials: int | None = 10,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Trained]:
    """Train the four behaviors of :data:`TASKS` into ``library`` with the servo curriculum
    (:data:`~hitab.domains.servo.training.CURRICULUM`, as ``hitab train servo`` does).

    Args:
        library: a ``servo`` library.
        seed: the curriculum's seed (behavior ``k`` is trained with seed ``1000 * seed + k``).
        curve_trials: test trials per position after every episode for the learning curve;
            None measures no curve.
        progress: called with each behavior's name before it is trained.
    """
    if library.world != Servo.name:
        raise HitabError(f"the servo behaviors need a servo library, got {library.world!r}")
    curves: dict[str, list[CurvePoint]] = {name: [] for name in TASKS}

    def measure(lesson: Lesson, s: TrainingSession, log: EpisodeLog) -> None:
        if curve_trials is None:
            return
        res = evaluate(s.automaton, s.catalog, TASKS[lesson.name].kind, trials=curve_trials)
        curves[lesson.name].append(CurvePoint(log.episode, log.counts, res.successes))

    taught = CURRICULUM.run(
        library,
        seed,
        after_episode=measure,
        progress=None if progress is None else (lambda lesson: progress(lesson.name)),
    )
    return {
        name: Trained(TASKS[name], t.saved, list(t.episodes), curves[name], t.seconds)
        for name, t in taught.items()
    }


def examples_to_reach(curve: Sequence[CurvePoint], successes: int) -> CurvePoint | None:
    """The first point of a learning curve with at least ``successes`` successful trials."""
    for p in curve:
        if p.successes >= successes:
            return p
    return None


@dataclass
class SeedRun:
    """The four behaviors trained with one seed, and their test trials.

    Attributes:
        seed: the training seed.
        trained: the trained behaviors by name.
        tests: their test trials by name.
    """

    seed: int
    trained: dict[str, Trained]
    tests: dict[str, Trials]

    def same_rate(self) -> tuple[int, CurvePoint | None, CurvePoint | None]:
        """The success rate both approach-and-stop versions reach, and where each first does.

        Returns:
            ``(successes, flat, hierarchical)``: the best test successes the weaker version
            reached on its learning curve, and the curve point where each version first reached
            it.
        """
        flat = self.trained["approach-stop-flat"].curve
        hier = self.trained["approach-stop"].curve
        best = [max((p.successes for p in c), default=0) for c in (flat, hier)]
        rate = min(best)
        return rate, examples_to_reach(flat, rate), examples_to_reach(hier, rate)

    def fewer_for_hierarchy(self, *, with_reused: bool) -> bool:
        """Whether the hierarchical version reached the common success rate with fewer samples
        (optionally counting the samples of the reused ``servo`` automaton)."""
        _, flat, hier = self.same_rate()
        if flat is None or hier is None:
            return False
        extra = self.trained["servo"].saved.counts.total if with_reused else 0
        return hier.counts.total + extra < flat.counts.total


def _train_and_test(
    library: Library, seed: int, trials: int, progress: Callable[[str], None] | None
) -> SeedRun:
    trained = train_all(library, seed, curve_trials=trials, progress=progress)
    tests = {}
    for name, tr in trained.items():
        if progress is not None:
            progress(f"test {name}")
        tests[name] = evaluate(
            Ref(tr.saved.automaton.name), library.catalog(), tr.task.kind, trials=trials
        )
    return SeedRun(seed, trained, tests)


@dataclass
class Result:
    """Everything :func:`run` measured.

    Attributes:
        main: the run with the training seed the report is about.
        trials: trials per starting position.
        teachers: the scripted demonstrators' own test trials (servo behaviors).
        sweep: the same training and tests with further seeds.
        seconds: wall-clock time of the whole run.
    """

    main: SeedRun
    trials: int
    teachers: dict[str, Trials]
    sweep: list[SeedRun] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def seed(self) -> int:
        """The main training seed."""
        return self.main.seed

    @property
    def trained(self) -> dict[str, Trained]:
        """The main run's trained behaviors."""
        return self.main.trained

    @property
    def tests(self) -> dict[str, Trials]:
        """The main run's test trials."""
        return self.main.tests

    def same_rate(self) -> tuple[int, CurvePoint | None, CurvePoint | None]:
        """:meth:`SeedRun.same_rate` of the main run."""
        return self.main.same_rate()

    def summary(self) -> dict[str, Any]:
        """The headline figures as JSON-able data."""
        out: dict[str, Any] = {"seed": self.seed, "trials_per_start": self.trials}
        for name, res in self.tests.items():
            saved = self.trained[name].saved
            m, h = stats.mean_ci(res.times())
            out[name] = {
                "examples": saved.counts.total,
                "provided": saved.counts.provided,
                "successes_per_start": res.per_start(),
                "mean_seconds": round(m, 3),
                "ci95": round(h, 3),
            }
        rate, flat, hier = self.same_rate()
        reuse = self.trained["servo"].saved.counts.total
        out["same_rate"] = {
            "successes": rate,
            "flat_examples": flat.counts.total if flat else None,
            "hierarchical_examples": hier.counts.total if hier else None,
            "hierarchical_examples_with_servo": hier.counts.total + reuse if hier else None,
        }
        if self.sweep:
            runs = [self.main, *self.sweep]
            out["seeds"] = {
                "count": len(runs),
                "servo_at_most_15_provided": sum(
                    r.trained["servo"].saved.counts.provided <= 15 for r in runs
                ),
                "servo_all_trials": sum(
                    r.tests["servo"].successes == 3 * self.trials for r in runs
                ),
                "stateful_faster": sum(_faster(r) for r in runs),
                "hierarchy_fewer": sum(r.fewer_for_hierarchy(with_reused=False) for r in runs),
                "hierarchy_fewer_with_servo": sum(
                    r.fewer_for_hierarchy(with_reused=True) for r in runs
                ),
            }
        return out


def _faster(r: SeedRun) -> bool:
    stateful, stateless = r.tests["servo"].times(), r.tests["servo-stateless"].times()
    return bool(stats.mean_ci(stateful)[0] < stats.mean_ci(stateless)[0])


def run(
    library: Library | None = None,
    *,
    seed: int = 0,
    trials: int = 10,
    sweep: int = 0,
    progress: Callable[[str], None] | None = None,
) -> Result:
    """Train the four behaviors, test them and their teachers, optionally over more seeds.

    Args:
        library: where to store the behaviors; default a private in-memory library.
        seed: the training seed.
        trials: test trials per starting position.
        sweep: also train and test with seeds ``seed + 1 .. seed + sweep`` (each in a private
            library), to show how much the figures depend on the training seed.
        progress: called with a short label before each piece of work.
    """
    t0 = time.perf_counter()
    if library is None:
        library = Library(Database(":memory:"), Servo)
    main = _train_and_test(library, seed, trials, progress)
    teachers = {
        name: evaluate_teacher(TASKS[name], trials=trials) for name in ("servo", "servo-stateless")
    }
    result = Result(main, trials, teachers)
    for s in range(seed + 1, seed + 1 + sweep):
        if progress is not None:
            progress(f"seed {s}")
        result.sweep.append(_train_and_test(Library(Database(":memory:"), Servo), s, trials, None))
    result.seconds = time.perf_counter() - t0
    return result


__all__ = [
    "Result",
    "SeedRun",
    "Trained",
    "evaluate",
    "evaluate_teacher",
    "run",
    "train_all",
]

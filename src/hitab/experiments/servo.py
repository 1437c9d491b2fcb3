"""Ball servoing (dissertation section 4.2.1): trained by scripted demonstrators, then measured.

Four behaviors are trained on the simulated :mod:`~hitab.domains.servo.world` world, each by its
scripted teacher (:mod:`~hitab.domains.servo.teachers`) driving a
:class:`~hitab.training.session.TrainingSession` exactly as a human would: one short
demonstration in training mode, then episodes in testing mode in which the teacher corrects the
learned automaton, until it has had nothing to correct for three episodes. Every episode starts
from a random pose 60 to 200 cm from the ball; none starts from the test positions.

- ``servo``: the stateful automaton of Figure 4.5 (left, right, forwardL, forwardR);
- ``servo-stateless``: the same behaviors with one forward state, a policy of the features alone;
- ``approach-stop-flat``: approach the ball and stop when it is close, in one automaton;
- ``approach-stop``: the same, hierarchically: a state running the saved ``servo`` automaton and a
  ``stop`` state, reading only the ball's size.

Each is then run from the three starting positions of Figure 4.6 in seeded trials (10 per
position by default). A servo trial succeeds when the robot gets within 15 cm of the ball; an
approach-and-stop trial when the robot stops (stays in ``stop`` for 2 s) within 15 cm without
having walked into the pillar. Times are reported with 95% t confidence intervals. After every
training episode the current automaton is also run on the trials, which gives each behavior's
learning curve: how many examples it took to reach a success rate.

Entry points: :func:`train_all` (``hitab train servo``) stores the four behaviors in a library;
:func:`run` trains and measures them and :func:`write_report` writes ``docs/results/servo.md`` and
one histogram per starting position (``hitab experiment servo``, or
``python -m hitab.experiments.servo``, which prints its figures as JSON on the last line).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hitab.domains.servo.teachers import (
    MonolithicTeacher,
    StatefulTeacher,
    StatelessTeacher,
    StopTeacher,
)
from hitab.domains.servo.world import (
    REACH,
    START_POSES,
    STEP_SECONDS,
    Servo,
    hierarchical_draft,
    monolithic_draft,
    stateful_draft,
    stateless_draft,
    training_pose,
)
from hitab.errors import HitabError
from hitab.model.automaton import Automaton, Catalog
from hitab.model.refs import Ref
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.training.library import Library, SampleCounts
from hitab.training.session import Saved, TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import EpisodeLog, Teacher, View, teach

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


def mean_ci(values: Sequence[float] | np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Mean and half-width of its two-sided ``level`` Student-t confidence interval.

    Returns:
        ``(mean, half_width)``; the half-width is NaN for fewer than two values (and both are NaN
        for none).
    """
    from scipy import stats

    x = np.asarray(values, dtype=np.float64)
    if x.size == 0:
        return math.nan, math.nan
    m = float(x.mean())
    if x.size < 2:
        return m, math.nan
    sem = float(x.std(ddof=1)) / math.sqrt(x.size)
    return m, float(stats.t.ppf(0.5 + level / 2, x.size - 1)) * sem


def _trial_world(trials: int, seed: int) -> Servo:
    w = Servo(3 * trials, seed)
    for i in range(3 * trials):
        w.set_pose(i, START_POSES[i // trials])
    return w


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
    draft = task.draft()
    if task.kind != "reach":
        raise HitabError("the teacher baseline is measured for the servo behaviors only")
    teacher = task.teacher()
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


def _episode_over(kind: str) -> Callable[[View], bool]:
    def reach(view: View) -> bool:
        w = view.world
        return isinstance(w, Servo) and bool(w.distance(np.array([view.agent]))[0] <= REACH)

    def stop(view: View) -> bool:
        w = view.world
        touched = isinstance(w, Servo) and bool(w.touched[view.agent])
        return touched or (view.state == "stop" and view.steps_in_state >= HOLD_STEPS // 2)

    return reach if kind == "reach" else stop


def train(
    library: Library,
    task: Task,
    seed: int,
    *,
    curve_trials: int | None = 10,
) -> Trained:
    """Train one behavior with its teacher and save it in ``library``.

    Args:
        library: a ``servo`` library (holding ``task.reuses`` if the task reuses an automaton).
        task: what to train.
        seed: seeds the training world and the episodes' starting poses.
        curve_trials: test trials per position after every episode for the learning curve;
            None measures no curve.
    """
    t0 = time.perf_counter()
    world = Servo(1, seed)
    poses = np.random.default_rng([seed, 1])
    session = TrainingSession(world, task.draft(), library=library)
    curve: list[CurvePoint] = []

    def place(w: Any, k: int) -> None:
        w.set_pose(0, training_pose(poses, k))

    def measure(s: TrainingSession, log: EpisodeLog) -> None:
        if curve_trials is None:
            return
        res = evaluate(s.automaton, s.catalog, task.kind, trials=curve_trials)
        curve.append(CurvePoint(log.episode, log.counts, res.successes))

    logs = teach(
        session,
        task.teacher(),
        place,
        steps=MAX_STEPS,
        demonstration_steps=DEMONSTRATION_STEPS,
        quiet=QUIET_EPISODES,
        max_episodes=MAX_EPISODES,
        stop=_episode_over(task.kind),
        after_episode=measure,
    )
    saved = session.save()
    return Trained(task, saved, logs, curve, time.perf_counter() - t0)


def train_all(
    library: Library,
    seed: int = 0,
    *,
    curve_trials: int | None = 10,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Trained]:
    """Train the four behaviors of :data:`TASKS` into ``library`` (``hitab train servo``).

    Task ``k`` is trained with seed ``1000 * seed + k``.
    """
    if library.world != Servo.name:
        raise HitabError(f"the servo behaviors need a servo library, got {library.world!r}")
    out = {}
    for k, task in enumerate(TASKS.values()):
        if progress is not None:
            progress(task.name)
        out[task.name] = train(library, task, 1000 * seed + k, curve_trials=curve_trials)
    return out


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


def welch_p(a: np.ndarray, b: np.ndarray) -> float:
    """Two-sided p-value of Welch's t-test that two samples have the same mean."""
    from scipy import stats

    if a.size < 2 or b.size < 2:
        return math.nan
    return float(stats.ttest_ind(a, b, equal_var=False).pvalue)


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
            m, h = mean_ci(res.times())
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
    return bool(
        mean_ci(r.tests["servo"].times())[0] < mean_ci(r.tests["servo-stateless"].times())[0]
    )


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


def _fmt_ci(values: np.ndarray) -> str:
    m, h = mean_ci(values)
    if math.isnan(m):
        return "–"
    return f"{m:.1f} ± {h:.1f}" if not math.isnan(h) else f"{m:.1f}"


def report_markdown(result: Result, figures: Sequence[str] = ()) -> str:
    """The report ``docs/results/servo.md`` (numbers measured by :func:`run`)."""
    tr, tests = result.trained, result.tests
    n = result.trials
    lines = [
        "# Ball servoing (dissertation section 4.2.1)",
        "",
        "Generated by `hitab experiment servo` (`hitab.experiments.servo`); every number below is",
        f"measured by that code (training seed {result.seed}, {n} seeded test trials per starting",
        f"position, test seed {EVAL_SEED}).",
        "",
        "## Setup",
        "",
        "A simulated humanoid on a 600 x 400 cm field walks to a 6.5 cm ball on a pillar at eye",
        "level. Its camera looks forward with a 60 degree field of view and a 320 px wide image;",
        "the features are the ball's x-coordinate in the image (`ball-x`), the number of pixels",
        "in its bounding box (`ball-size`) and whether it is seen (`ball-visible`), with noise",
        "(3 px, 10 %, and 3 % of frames in which a ball in view goes undetected). The basic",
        "behaviors are `turn-left` and `turn-right` (10 degrees a step), `walk-forward` (3 cm a",
        "step, veering) and `stop`; a step is 0.25 s. The three starting positions are about",
        "140 cm from the ball: (1) the ball near the left edge of the image, (2) facing away from",
        "it, (3) the ball near the right edge.",
        "",
        "Every behavior is trained by a scripted demonstrator through a training session, exactly",
        "as a human would train it: one demonstration of 10 s in training mode (examples only on",
        "changes of state), then episodes in testing mode in which the demonstrator watches the",
        "learned automaton and corrects it when it disagrees, until three episodes in a row need",
        "no correction. Training episodes start from random poses 60 to 200 cm from the ball,",
        "never from the test positions.",
        "",
        "## Sample counts (as in Table 4.3)",
        "",
        "| behavior | samples | provided samples | episodes | corrections | states | features |",
        "| --- | ---: | ---: | ---: | ---: | --- | --- |",
    ]
    for name, t in tr.items():
        a = t.saved.automaton
        lines.append(
            f"| `{name}` ({t.task.title}) | {t.saved.counts.total} | {t.saved.counts.provided} | "
            f"{len(t.logs)} | {t.corrections} | {', '.join(a.state_names)} | "
            f"{', '.join(str(f) for f in a.features)} |"
        )
    lines += [
        "",
        "*Samples* counts every example, the default examples recorded automatically after each",
        'change included; *provided samples* only the changes of state and explicit "keep doing',
        "this\" examples the demonstrator gave. The dissertation's Table 4.3 reports, for the",
        "humanoid trained at RoboCup 2012, 11 samples (11 provided) for *Servo On Ball* and 15",
        "(11 provided) for *Approach Ball*. States and features are those left after trimming.",
        "",
        "## Time to the ball (as in Figure 4.6)",
        "",
        f"Successful trials out of {n} and mean time to the ball in seconds with its 95 %",
        "confidence interval (Student t), per starting position and over all three.",
        "",
        "| behavior | position 1 | position 2 | position 3 | all |",
        "| --- | --- | --- | --- | --- |",
    ]
    rows = [
        ("`servo` (stateful, learned)", tests["servo"]),
        ("`servo-stateless` (learned)", tests["servo-stateless"]),
        ("stateful demonstrator driving", result.teachers["servo"]),
        ("stateless demonstrator driving", result.teachers["servo-stateless"]),
    ]
    for label, res in rows:
        cells = [f"{k}/{n}: {_fmt_ci(res.times(i))}" for i, k in enumerate(res.per_start())]
        lines.append(
            f"| {label} | {' | '.join(cells)} | {res.successes}/{3 * n}: {_fmt_ci(res.times())} |"
        )
    stateful, stateless = tests["servo"], tests["servo-stateless"]
    m1, _ = mean_ci(stateful.times())
    m2, _ = mean_ci(stateless.times())
    p = welch_p(stateful.times(), stateless.times())
    lines += [
        "",
        f"The stateful automaton reaches the ball in {stateful.successes} of {3 * n} trials "
        f"from {tr['servo'].saved.counts.provided} provided examples, and its mean time "
        f"({m1:.1f} s) is {'lower' if m1 < m2 else 'not lower'} than the stateless "
        f"version's ({m2:.1f} s; Welch's t-test over all trials: p = {p:.2g}). The "
        "stateless automaton can only turn one way when the ball leaves the image; from "
        "position 3 the ball leaves to the right, and it turns left almost all the way round "
        "to find it again. The stateful automaton remembers the side in forwardL and "
        "forwardR. The last two rows run the demonstrators' own policies directly, as "
        "hand-coded controllers: what each automaton was taught.",
        "",
    ]
    for fig in figures:
        lines.append(f"![time to the ball]({fig})")
    if figures:
        lines.append("")
    rate, flat, hier = result.same_rate()
    reuse = tr["servo"].saved.counts.total
    tf, th = tests["approach-stop-flat"], tests["approach-stop"]
    lines += [
        "## Approach, then stop: monolithic against hierarchical",
        "",
        "The hierarchical version runs the saved `servo` automaton as its `approach` state and",
        "learns only when to stop, from `ball-size`. The monolithic version learns everything in",
        "one automaton with all three features.",
        "",
        "| behavior | samples | provided | successes per position | time to stop (s) |",
        "| --- | ---: | ---: | --- | --- |",
        f"| monolithic | {tr['approach-stop-flat'].saved.counts.total} | "
        f"{tr['approach-stop-flat'].saved.counts.provided} | "
        f"{' / '.join(map(str, tf.per_start()))} | {_fmt_ci(tf.times())} |",
        f"| hierarchical | {tr['approach-stop'].saved.counts.total} (+{reuse} in `servo`) | "
        f"{tr['approach-stop'].saved.counts.provided} | "
        f"{' / '.join(map(str, th.per_start()))} | {_fmt_ci(th.times())} |",
        "",
        "Learning curves: sample count after each training episode, and the test successes of "
        f"the automaton at that point (out of {3 * n}).",
        "",
        "| version | (samples, successes) after each episode |",
        "| --- | --- |",
        "| monolithic | "
        + ", ".join(f"({p.counts.total}, {p.successes})" for p in tr["approach-stop-flat"].curve)
        + " |",
        "| hierarchical | "
        + ", ".join(f"({p.counts.total}, {p.successes})" for p in tr["approach-stop"].curve)
        + " |",
        "",
    ]
    if flat is not None and hier is not None:
        best_flat = max(p.successes for p in tr["approach-stop-flat"].curve)
        best_hier = max(p.successes for p in tr["approach-stop"].curve)
        lines += [
            f"At best the monolithic version succeeded in {best_flat} of {3 * n} trials, the "
            f"hierarchical one in {best_hier}. To reach {rate} of {3 * n}, the rate both reach, "
            f"the monolithic one needed {flat.counts.total} samples ({flat.counts.provided} "
            f"provided), the hierarchical one {hier.counts.total} ({hier.counts.provided} "
            f"provided), or {hier.counts.total + reuse} counting the {reuse} samples of the "
            "reused `servo` automaton.",
            "",
        ]
    if result.sweep:
        runs = [result.main, *result.sweep]
        lines += [
            "## How much depends on the training seed",
            "",
            f"The same training and tests with seeds {runs[0].seed} to {runs[-1].seed} (the first "
            "is the run above; each seed trains in a library of its own). Per behavior: provided "
            f"samples / samples / test successes out of {3 * n}; then the mean time to the ball "
            "of the two servo behaviors, and the samples each approach-and-stop version needed "
            "to reach the success rate both reached (hierarchical: its own, and with the reused "
            "`servo`).",
            "",
            "| seed | "
            + " | ".join(f"`{k}`" for k in TASKS)
            + " | time stateful / stateless (s) | same rate: flat / hierarchical (+servo) |",
            "| --- | " + " | ".join("---" for _ in TASKS) + " | --- | --- |",
        ]
        for r in runs:
            cells = []
            for name in TASKS:
                c = r.trained[name].saved.counts
                cells.append(f"{c.provided} / {c.total} / {r.tests[name].successes}")
            t1 = mean_ci(r.tests["servo"].times())[0]
            t2 = mean_ci(r.tests["servo-stateless"].times())[0]
            rate, flat, hier = r.same_rate()
            reuse = r.trained["servo"].saved.counts.total
            same = (
                f"{rate}: {flat.counts.total} / {hier.counts.total} ({hier.counts.total + reuse})"
                if flat is not None and hier is not None
                else "–"
            )
            lines.append(
                f"| {r.seed} | " + " | ".join(cells) + f" | {t1:.1f} / {t2:.1f} | {same} |"
            )
        seeds = result.summary()["seeds"]
        k = seeds["count"]
        lines += [
            "",
            f"Over these {k} seeds the stateful servo needed at most 15 provided samples in "
            f"{seeds['servo_at_most_15_provided']}, reached the ball in every trial in "
            f"{seeds['servo_all_trials']}, and was faster than the stateless one in "
            f"{seeds['stateful_faster']}; the hierarchical approach-and-stop needed fewer samples "
            f"than the monolithic one to reach the same success rate in "
            f"{seeds['hierarchy_fewer']} ({seeds['hierarchy_fewer_with_servo']} counting the "
            "reused automaton's samples).",
            "",
        ]
    lines += [
        "## Beside the dissertation",
        "",
        "- **Who trained.** In the dissertation five novice students trained a real humanoid for",
        "  five minutes each; four of the five behaviors reached the ball consistently, the fifth",
        "  never did (random behaviors had been demonstrated for a lost ball). Here a scripted",
        "  demonstrator trains a simulated robot, so there is one behavior per training seed and",
        "  the spread across people is replaced by the spread across seeds (previous section).",
        "- **Times.** Figure 4.6 shows histograms of the time to the ball per starting position",
        "  for the four successful behaviors: mostly quick, with some runs much slower, which",
        "  the dissertation puts down to sensor noise and poor training. It prints no means, and",
        "  its robot walked at its own speed, so our seconds compare in shape, not in value. Our",
        "  simulated robot's times are tightly grouped for one trained behavior; the spread",
        "  between behaviors shows across training seeds (previous section).",
        "- **Stateless version.** The dissertation argues, without measuring it, that a stateless",
        "  policy must turn one fixed way when the ball disappears and so is slow half the time;",
        "  here it is trained and measured, and the penalty shows from position 3.",
        "- **Monolithic against hierarchical.** The dissertation reports this only anecdotally",
        "  (the hierarchical one was much easier to train; the monolithic one needed significantly",
        "  more exemplars). Here both are trained by the same demonstrator and counted.",
        "- **Sample counts.** Table 4.3 comes from the RoboCup 2012 soccer behaviors, not from",
        "  the novice experiment: *Servo On Ball* (11 samples, all provided) and *Approach Ball*",
        "  (15, 11 provided) are the closest to ours, with other features (Table 4.2). Equal",
        "  columns there mean no default samples were counted for that behavior; ours include a",
        "  default example after every change of state, as section 4.1 describes, so *samples*",
        "  is close to twice *provided*. Our provided counts are of the same order as the",
        "  dissertation's.",
        "",
    ]
    return "\n".join(lines)


def plot_histograms(result: Result, out_dir: Path) -> list[Path]:
    """One histogram of the times to the ball per starting position (needs matplotlib).

    Returns:
        the files written; none if matplotlib is not installed.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    stateful, stateless = result.tests["servo"], result.tests["servo-stateless"]
    for i in range(len(START_POSES)):
        fig, ax = plt.subplots(figsize=(5.0, 3.2), dpi=100)
        a, b = stateful.times(i), stateless.times(i)
        hi = max([*a.tolist(), *b.tolist(), 1.0])
        bins = np.linspace(0.0, math.ceil(hi / 2.0) * 2.0, 25).tolist()
        ax.hist(a, bins=bins, alpha=0.7, label="stateful")
        ax.hist(b, bins=bins, alpha=0.7, label="stateless")
        ax.set_xlabel("time to the ball (s)")
        ax.set_ylabel("trials")
        ax.set_title(f"Starting position {i + 1}")
        ax.legend()
        fig.tight_layout()
        path = out_dir / f"servo-start-{i + 1}.png"
        fig.savefig(path, metadata={"Software": None})
        plt.close(fig)
        written.append(path)
    return written


def write_report(result: Result, out_dir: Path) -> list[Path]:
    """Write ``servo.md`` and the histograms into ``out_dir``; return the files written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = plot_histograms(result, out_dir)
    md = out_dir / "servo.md"
    md.write_text(report_markdown(result, [p.name for p in figures]), encoding="utf-8")
    return [md, *figures]


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m hitab.experiments.servo``: train, test, write the report, print JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--seed", type=int, default=0, help="training seed")
    parser.add_argument("--trials", type=int, default=10, help="test trials per position")
    parser.add_argument("--sweep", type=int, default=9, help="extra training seeds to report")
    parser.add_argument("--out", type=Path, default=Path("docs/results"), help="report folder")
    parser.add_argument("--db", type=Path, default=None, help="store the behaviors here")
    args = parser.parse_args(argv)
    library = None if args.db is None else Library(Database(args.db), Servo)
    result = run(library, seed=args.seed, trials=args.trials, sweep=args.sweep)
    for path in write_report(result, args.out):
        print(f"wrote {path}")
    print(json.dumps(result.summary()))


if __name__ == "__main__":
    main()

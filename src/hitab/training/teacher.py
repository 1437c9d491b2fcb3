"""Scripted demonstrators (teachers): policies that drive a training session as a human would.

A :class:`Teacher` says which state the demonstrator would choose now, given a :class:`View` of
the trainee (its state, every feature it can see, and the world itself, which a human demonstrator
can watch too). Teachers never record examples themselves: they call the session's ``select`` and
``keep_doing``, so examples are made exactly as a human's are, only on changes.

Two ways to drive a session, matching the two modes of section 4.1:

- :func:`run_teacher` (training mode): at every step the teacher chooses the state; the session
  records ``<S_t, f_t, S_t+1>`` and the default example on each change, and an explicit
  "keep doing this" when the teacher asks for one.
- :func:`coach` (testing mode): the learned automaton runs; whenever the decision it is about to
  make is one the teacher does not accept, the teacher switches to training mode, selects the
  state it wants (or says "keep doing this" if it wants the trainee to stay), steps once and
  switches back to testing, which relearns. This is the demonstrator's train/test turn-taking.

A lesson of a curriculum (:mod:`hitab.training.curriculum`) runs episodes of both
(demonstrations first, then corrections). Every example a teacher causes is either *provided* (a
change it made or an explicit keep-doing) or a *default* example, the two columns of Table 4.3 of
the dissertation (:class:`~hitab.training.library.SampleCounts`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from hitab.model.world import World
from hitab.runtime.policies import Script
from hitab.training.library import SampleCounts
from hitab.training.session import Mode, TrainingSession


@dataclass(frozen=True)
class View:
    """What the demonstrator sees at one moment.

    Attributes:
        t: the world's time.
        state: the trainee's current root state.
        features: every feature available to the trainee, keyed by reference text.
        world: the world (a human demonstrator watches it too; teachers may read it).
        agent: the trainee's index in the world.
        steps_in_state: steps since the trainee entered ``state``.
    """

    t: int
    state: str
    features: Mapping[str, float]
    world: World
    agent: int
    steps_in_state: int


class Teacher(ABC):
    """A scripted demonstrator.

    Subclasses implement :meth:`choose`; :meth:`accepts`, :meth:`keep_doing`,
    :meth:`keeps_default` and :meth:`reset` are optional hooks.
    """

    @abstractmethod
    def choose(self, view: View) -> str:
        """The state the demonstrator would have the trainee in now."""

    def accepts(self, view: View, state: str) -> bool:
        """Whether the demonstrator, watching in testing mode, lets the trainee go to ``state``.

        Called with the learned automaton's most likely decision; a rejection is corrected.
        The default accepts only :meth:`choose`'s answer; a teacher with tolerance (a threshold
        need not be met to the pixel) accepts more.
        """
        return state == self.choose(view)

    def keep_doing(self, view: View) -> bool:
        """In training mode, whether to add an explicit "keep doing this" example now."""
        return False

    def keeps_default(self, view: View, state: str) -> bool:
        """Whether the default example ``<state, f_t, state>`` that a change to ``state`` just
        recorded stays (the default: yes). A demonstrator who saw the trainee wiggle deletes it,
        as one who shows one-step turns of a random walk does."""
        return True

    def reset(self) -> None:  # noqa: B027 - an optional hook
        """Called at the start of every episode (for teachers that remember something)."""


class FunctionTeacher(Teacher):
    """A teacher made from a function ``policy(state, features) -> state``.

    Args:
        policy: the demonstrator's choice.
        keep_every: add an explicit "keep doing this" example every this many steps spent in
            one state (None: never).
    """

    def __init__(
        self,
        policy: Callable[[str, Mapping[str, float]], str],
        *,
        keep_every: int | None = None,
    ) -> None:
        self.policy = policy
        self.keep_every = keep_every

    def choose(self, view: View) -> str:
        return self.policy(view.state, view.features)

    def keep_doing(self, view: View) -> bool:
        k = self.keep_every
        return k is not None and view.steps_in_state > 0 and view.steps_in_state % k == 0


class ScriptTeacher(Teacher):
    """A :class:`~hitab.training.teacher.Teacher` that follows a :class:`Script`.

    Args:
        script: the script.
        seed: seed of the teacher's own generator (used by ``mix`` scripts only).
    """

    def __init__(self, script: Script, *, seed: int = 0) -> None:
        self.script = script
        self.rng = np.random.default_rng(seed)

    def choose(self, view: View) -> str:
        return self.script.choose(view.state, view.features, self.rng)

    def keep_doing(self, view: View) -> bool:
        k = self.script.keep_every
        return k is not None and view.steps_in_state > 0 and view.steps_in_state % k == 0


@dataclass(frozen=True)
class TeacherRun:
    """What one run of a teacher did.

    Attributes:
        steps: world steps taken.
        selections: changes of state the teacher made (each recorded one provided example).
        keep_doings: explicit "keep doing this" examples.
        corrections: in :func:`coach`, how often the teacher overruled the learned automaton.
        added: the examples the run added.
        stopped: True if the ``stop`` condition ended the run before ``steps``.
    """

    steps: int
    selections: int
    keep_doings: int
    corrections: int
    added: SampleCounts
    stopped: bool

    def __add__(self, other: TeacherRun) -> TeacherRun:
        """Two runs in a row (one episode of several runs): the sums, stopped if the last was."""
        return TeacherRun(
            self.steps + other.steps,
            self.selections + other.selections,
            self.keep_doings + other.keep_doings,
            self.corrections + other.corrections,
            self.added + other.added,
            other.stopped,
        )


class _Tracker:
    """Counts steps in the current state, to fill :attr:`View.steps_in_state`."""

    def __init__(self, session: TrainingSession) -> None:
        self.session = session
        self.state = session.state
        self.since = 0

    def view(self) -> View:
        s = self.session
        state = s.state
        if state != self.state:
            self.state, self.since = state, 0
        return View(s.world.t, state, s.features(), s.world, s.trainee, self.since)

    def stepped(self) -> None:
        state = self.session.state
        if state == self.state:
            self.since += 1
        else:
            self.state, self.since = state, 0


def _diff(after: SampleCounts, before: SampleCounts) -> SampleCounts:
    return SampleCounts(after.total - before.total, after.provided - before.provided)


def _select(session: TrainingSession, teacher: Teacher, view: View, want: str) -> None:
    """Select ``want``, deleting the default example if the teacher does not keep it."""
    ids = session.select(want)
    if len(ids) == 2 and not teacher.keeps_default(view, want):
        session.delete(ids[1])


Scene = Callable[[TrainingSession], None]
"""``scene(session)``: the demonstrator changing the scene before a step (e.g. taking a box
away, to show what to do when a box is lost); called before the teacher looks."""


def run_teacher(
    session: TrainingSession,
    teacher: Teacher,
    steps: int,
    *,
    stop: Callable[[View], bool] | None = None,
    scene: Scene | None = None,
) -> TeacherRun:
    """Drive ``session`` in training mode: the teacher chooses the state at every step.

    Args:
        session: the session (switched to training mode).
        teacher: the demonstrator.
        steps: at most this many world steps.
        stop: ends the run early when it returns True for the current view.
        scene: called before every step (see :data:`Scene`).
    """
    session.mode = Mode.TRAINING
    before = session.counts
    track = _Tracker(session)
    selections = keeps = taken = 0
    stopped = False
    for _ in range(steps):
        if scene is not None:
            scene(session)
        view = track.view()
        if stop is not None and stop(view):
            stopped = True
            break
        want = teacher.choose(view)
        if want != view.state:
            _select(session, teacher, view, want)
            selections += 1
        elif teacher.keep_doing(view):
            session.keep_doing()
            keeps += 1
        session.step()
        track.stepped()
        taken += 1
    return TeacherRun(taken, selections, keeps, 0, _diff(session.counts, before), stopped)


def coach(
    session: TrainingSession,
    teacher: Teacher,
    steps: int,
    *,
    stop: Callable[[View], bool] | None = None,
    scene: Scene | None = None,
) -> TeacherRun:
    """Watch the learned automaton in testing mode and correct it when the teacher objects.

    Before every step the teacher judges the learned automaton's most likely decision
    (:meth:`TrainingSession.proposal`). If it does not accept it, it switches to training mode,
    selects the state it wants (or adds "keep doing this" when it wants the trainee to stay),
    steps once, and switches back to testing mode, which relearns the classifiers.

    Args:
        session: the session (switched to testing mode).
        teacher: the demonstrator.
        steps: at most this many world steps.
        stop: ends the run early when it returns True for the current view.
        scene: called before every step (see :data:`Scene`).
    """
    session.mode = Mode.TESTING
    before = session.counts
    track = _Tracker(session)
    selections = keeps = corrections = taken = 0
    stopped = False
    for _ in range(steps):
        if scene is not None:
            scene(session)
        view = track.view()
        if stop is not None and stop(view):
            stopped = True
            break
        if not teacher.accepts(view, session.proposal()):
            corrections += 1
            want = teacher.choose(view)
            session.mode = Mode.TRAINING
            if want != view.state:
                _select(session, teacher, view, want)
                selections += 1
            else:
                session.keep_doing()
                keeps += 1
            session.step()
            session.mode = Mode.TESTING
        else:
            session.step()
        track.stepped()
        taken += 1
    return TeacherRun(taken, selections, keeps, corrections, _diff(session.counts, before), stopped)

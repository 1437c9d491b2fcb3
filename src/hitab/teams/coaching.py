"""Training controller agents by demonstration: the top level of a running hierarchy.

:class:`~hitab.training.session.TrainingSession` trains an agent of a world. A controller is not
embodied: its "world" is a :class:`~hitab.teams.hierarchy.ControllerLayer`, which only moves when
the whole hierarchy steps. :class:`ControllerSession` is the same demonstrator's loop for the top
level of a :class:`~hitab.teams.hierarchy.Hierarchy` (dissertation section 7.1: "a single Level-1
controller agent is trained, and the learned automata is copied to all other Level-1 controller
agents"), with the same recording rules as the agent session (design section 4):

- a change of state from ``S_t`` to ``S_t+1`` records ``<S_t, f_t, S_t+1>`` and, unless
  ``S_t+1`` is one-shot, the default example ``<S_t+1, f_t, S_t+1>``;
- :meth:`ControllerSession.keep_doing` records an explicit ``<S_t, f_t, S_t>``;
- ``f_t`` holds every feature available to the controller (:func:`available_features`).

The levels below run autonomously (their automata are already trained). :func:`demonstrate`
drives a session with a teacher in training mode and :func:`correct` in testing mode, where the
teacher overrules the learned automaton whenever it disagrees, exactly as
:func:`hitab.training.teacher.coach` does for agents.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hitab.errors import HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import START, Automaton, Catalog, Example, StateKind
from hitab.model.refs import Ref
from hitab.runtime.policies import Script
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.teams.hierarchy import Hierarchy
from hitab.training.library import SampleCounts
from hitab.training.session import available_features, one_shot

Builder = Callable[[Automaton, int], Hierarchy]
"""``build(top_automaton, episode) -> Hierarchy`` whose top level runs ``top_automaton``."""


class ControllerSession:
    """One demonstrator training the top-level controllers of a hierarchy.

    Args:
        build: makes the hierarchy of each episode around the automaton being trained (its
            levels below must be vectorised: the session reads the top runtime's counters).
        draft: the controller automaton's structure.
        trainee: index of the trained top-level controller; the others run the learned automaton.
    """

    def __init__(self, build: Builder, draft: Automaton, *, trainee: int = 0) -> None:
        self.build = build
        self.draft = draft.replace(examples=())
        self.trainee = trainee
        self.examples: list[Example] = []
        self.training = True
        self._learned: dict[str, TransitionClassifier] = {}
        self.hierarchy = build(self.draft, 0)
        self._check()
        self.catalog: Catalog = self._top().catalog
        self._features = available_features(self.catalog, self.draft)
        self.selected = START

    def _top(self) -> VectorisedRuntime:
        rt = self.hierarchy.runtimes[-1]
        if not isinstance(rt, VectorisedRuntime):
            raise HitabError("a controller session needs the vectorised runtime at the top")
        return rt

    def _check(self) -> None:
        h = self.hierarchy
        if h.n_levels == 0:
            raise HitabError("a controller session needs a hierarchy with controllers")
        if not 0 <= self.trainee < h.layers[-1].n_agents:
            raise HitabError(f"trainee must be in [0, {h.layers[-1].n_agents}), got {self.trainee}")

    @property
    def automaton(self) -> Automaton:
        """The draft with the examples recorded so far."""
        return self.draft.replace(examples=tuple(self.examples))

    @property
    def counts(self) -> SampleCounts:
        """Sample counts of the examples so far (provided, and with the default examples)."""
        return SampleCounts.of(self.automaton)

    @property
    def state(self) -> str:
        """The trainee's current top-level state (in training mode: the one selected)."""
        if self.training:
            return self.selected
        return self.draft.state_names[int(self._top().stacks()[self.trainee, 0])]

    def features(self) -> dict[str, float]:
        """Every feature available to the trainee now, keyed by reference text."""
        rt = self._top()
        layer = self.hierarchy.layers[-1]
        idx = np.array([self.trainee])
        child = rt.program.nodes[0].children.get(int(rt.stacks()[self.trainee, 0]))
        out: dict[str, float] = {}
        for ref in self._features:
            text = str(ref)
            if ref.name == "counter":
                out[text] = float(rt.counter[0, self.trainee])
            elif ref.name in ("done", "failed") and not ref.args:
                out[text] = float(rt.child_flag(ref.name)[self.trainee])
            elif ref.name == "flag":
                out[text] = float(rt.child_flag(ref.args[0])[self.trainee])
            elif ref.name == "child-counter":
                out[text] = float(rt.counter[child, self.trainee]) if child is not None else 0.0
            else:
                out[text] = float(layer.feature(Ref(ref.name, ref.args), idx)[0])
        return out

    def select(self, state: str) -> None:
        """Choose the trainee's state (training mode); records examples on a change."""
        target = self.draft.state(state).name
        if target == self.selected:
            return
        values = self.features()
        self.examples.append(Example(self.selected, target, values, True))
        if not one_shot(self.catalog, self.draft, target):
            self.examples.append(Example(target, target, values, False))
        self.selected = target

    def keep_doing(self) -> None:
        """Record an explicit "keep doing this" example for the current state."""
        self.examples.append(Example(self.selected, self.selected, self.features(), True))

    def learn(self) -> None:
        """Learn the classifiers from the examples; the top level uses them from now on."""
        a = self.automaton
        self._top().replace_root(a)
        self._learned = fit_transitions(self.catalog, a)

    def proposal(self) -> str:
        """The state the learned automaton would most likely choose now."""
        cur = self.state
        clf = self._learned.get(cur)
        if clf is None:
            return cur
        values = self.features()
        row = np.array([[values[str(f)] for f in self.draft.features]])
        return self.draft.state_names[int(clf.predict(row)[0])]

    def step(self) -> None:
        """Advance the hierarchy by one step (the trainee forced in training mode)."""
        forced = None
        if self.training:
            forced = np.full(self.hierarchy.layers[-1].n_agents, -1, dtype=np.intp)
            forced[self.trainee] = self.draft.index(self.selected)
        self.hierarchy.step(forced)
        if self.training:
            self.selected = self.draft.state_names[int(self._top().stacks()[self.trainee, 0])]

    def restart(self, episode: int) -> None:
        """A new episode: a fresh hierarchy (new scene) running the automaton learned so far."""
        a = self.automaton
        self.hierarchy = self.build(a, episode)
        self._check()
        self.catalog = self._top().catalog
        self._learned = fit_transitions(self.catalog, a) if a.examples else {}
        self.selected = START


def demonstrate(
    session: ControllerSession,
    script: Script,
    steps: int,
    rng: np.random.Generator,
    *,
    stop: Callable[[ControllerSession], bool] | None = None,
    scene: Callable[[ControllerSession], None] | None = None,
) -> int:
    """Training mode: the script chooses the trainee's state at every step.

    Args:
        session: the session (switched to training mode).
        script: the teacher.
        steps: at most this many steps.
        rng: the teacher's generator (for scripts with a ``mix``).
        stop: ends the run early when it returns True.
        scene: called before every step: the demonstrator changing the scene (e.g. taking a
            box away to show what to do when a box is lost).

    Returns:
        the number of steps taken.
    """
    session.training = True
    since = 0
    for taken in range(steps):
        if stop is not None and stop(session):
            return taken
        if scene is not None:
            scene(session)
        state = session.state
        want = script.choose(state, session.features(), rng)
        if want != state:
            session.select(want)
            since = 0
        else:
            since += 1
            k = script.keep_every
            if k is not None and since % k == 0 and state != START:
                session.keep_doing()
        session.step()
    return steps


def correct(
    session: ControllerSession,
    script: Script,
    steps: int,
    rng: np.random.Generator,
    *,
    stop: Callable[[ControllerSession], bool] | None = None,
    scene: Callable[[ControllerSession], None] | None = None,
) -> int:
    """Testing mode: the learned automaton runs; the script corrects each decision it rejects.

    A correction is one step in training mode (select the wanted state, or "keep doing this"
    when the script wants the trainee to stay), after which the classifiers are relearned.

    Args: as :func:`demonstrate`.

    Returns:
        the number of corrections.
    """
    session.learn()
    session.training = False
    corrections = 0
    for _ in range(steps):
        if stop is not None and stop(session):
            break
        if scene is not None:
            scene(session)
        state = session.state
        want = script.choose(state, session.features(), rng)
        if session.proposal() != want:
            corrections += 1
            session.training = True
            session.selected = state
            if want != state:
                session.select(want)
            elif session.draft.state(state).kind is not StateKind.FLAG:
                session.keep_doing()
            session.step()
            session.learn()
            session.training = False
        else:
            session.step()
    return corrections

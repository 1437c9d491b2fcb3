"""Training sessions: a demonstrator drives a trainee, hitab records examples and learns.

A :class:`TrainingSession` follows design section 4 and section 4.1 of the dissertation:

- **Training mode.** The demonstrator chooses the trainee's state with :meth:`~TrainingSession.
  select`; the state is entered at the next :meth:`~TrainingSession.step` exactly as a learned
  transition would enter it (automata below run autonomously). Each change from ``S_t`` to
  ``S_t+1`` records ``<S_t, f_t, S_t+1>`` and, unless ``S_t+1`` is one-shot (a one-shot behavior,
  a counter or a flag state), the default example ``<S_t+1, f_t, S_t+1>``. Selecting the state
  the trainee is already in records nothing; :meth:`~TrainingSession.keep_doing` records an
  explicit ``<S_t, f_t, S_t>``.
- **What is recorded.** ``f_t`` holds *every* feature available to the trainee (every world
  feature under every binding of its parameters to the world's targets and to the automaton's own
  parameters, and the built-ins), not only the selected ones, so the automaton's features are a
  projection that can change later (:meth:`~TrainingSession.set_features`) without
  demonstrating again.
- **Acknowledgement.** Every recorded example is committed to the database, in its own
  transaction, before ``select`` or ``keep_doing`` returns its id.
- **Delete and undo.** :meth:`~TrainingSession.delete` removes one example;
  :meth:`~TrainingSession.undo` reverts the last recording or deletion (examples only: the world
  is not rewound).
- **Testing mode.** Switching to it learns one classifier per state; the trainee then runs the
  learned automaton. Switching back to training lets the demonstrator correct it.
- **Saving.** :meth:`~TrainingSession.save` trims the states no example uses and the features no
  classifier reads (:func:`trim`), keeps the examples, and stores a new library version.
  :meth:`TrainingSession.resume` continues training a library automaton.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from hitab.errors import DefinitionError, HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import (
    START,
    Automaton,
    Catalog,
    Example,
    StateKind,
    builtin_domain,
)
from hitab.model.document import automaton_to_dict
from hitab.model.features import IntArray
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.runtime.base import Hook, Runtime, StepRecord
from hitab.runtime.vectorised import VectorisedRuntime
from hitab.training.library import Library, SampleCounts
from hitab.training.records import Mode, Recorded, Saved, _Action
from hitab.training.storage import Database
from hitab.training.trim import available_features, one_shot, trim

__all__ = ["Mode", "Recorded", "Saved", "TrainingSession"]

if TYPE_CHECKING:
    from hitab.training.unlearn import UnlearningResult


class TrainingSession:
    """One demonstrator training one automaton for one trainee agent of a world.

    Args:
        world: the world; agent ``trainee`` is trained, other agents (if any) run the learned
            automaton.
        draft: the automaton's structure (states, features, parameters, classifier); its examples,
            if any, are inherited (as when continuing a library automaton).
        library: where library automata come from and where :meth:`save` stores; default: a
            private in-memory database.
        trainee: index of the trained agent.
        bindings: the target each parameter of ``draft`` is bound to while training.
        base_version: the library version the draft continues (recorded with the session).
        session_id: record into this stored session instead of a new one; its live examples
            are loaded from the database (see :meth:`reopen`) and ``draft``'s are ignored.

    Raises:
        DefinitionError: the draft does not check against the library, or a parameter is not
            bound to a target.
    """

    def __init__(
        self,
        world: World,
        draft: Automaton,
        *,
        library: Library | None = None,
        trainee: int = 0,
        bindings: Mapping[str, str] | None = None,
        base_version: int | None = None,
        session_id: int | None = None,
    ) -> None:
        if library is None:
            library = Library(Database(":memory:"), type(world))
        if library.world != world.library_name():
            raise HitabError(
                f"the library is for world {library.world!r}, the session's world is "
                f"{world.library_name()!r}"
            )
        if not 0 <= trainee < world.n_agents:
            raise HitabError(f"trainee must be in [0, {world.n_agents}), got {trainee}")
        self.world = world
        self.library = library
        self.trainee = trainee
        bindings = dict(bindings or {})
        targets = library.vocabulary.targets
        for p in draft.params:
            if bindings.get(p) not in targets:
                raise DefinitionError(
                    f"parameter {p!r} of {draft.name!r} must be bound to a target for training, "
                    f"got {bindings.get(p)!r} (targets: {', '.join(sorted(targets))})"
                )
        self.bindings = {p: bindings[p] for p in draft.params}
        lib = library.catalog()
        deps: dict[str, Automaton] = {}
        for s in draft.states:
            if s.kind is StateKind.AUTOMATON and s.run is not None:
                child = lib[s.run.name]
                for x in [*lib.dependencies(child), child]:
                    if x.name != draft.name:
                        deps.setdefault(x.name, x)
        self._draft = draft.replace(examples=())
        self.catalog = Catalog(lib.vocabulary)
        """The session's private catalog: the draft and the library automata it runs."""
        self.catalog.add_all([*deps.values(), self._draft])
        self._root = Ref(draft.name, tuple(self.bindings[p] for p in draft.params))
        self._features = available_features(self.catalog, self._draft)
        self._hooks: list[Hook] = []
        self._rt = self._make_runtime()
        self._examples: dict[int, Recorded] = {}
        self._undo: list[_Action] = []
        self._next_action = 1
        self._automaton: Automaton | None = None
        self._learned: dict[str, TransitionClassifier] = {}
        self._mode = Mode.TRAINING
        self._selected = START
        self._held: np.ndarray | None = None
        self._record_when: Callable[[TrainingSession], bool] | None = None
        db = library.db
        if session_id is not None:
            self.id = db.session(session_id).id
            for row in db.examples(self.id):
                self._examples[row.id] = Recorded(row.id, row.example, row.action)
                self._next_action = max(self._next_action, row.action + 1)
            self.automaton  # noqa: B018 - checks the stored examples against the draft now
            return
        self.id = db.new_session(
            library.world, draft.name, automaton_to_dict(self._draft), base_version
        )
        if draft.examples:
            ids = db.add_examples(self.id, 0, draft.examples)
            for i, e in zip(ids, draft.examples, strict=True):
                self._examples[i] = Recorded(i, e, 0)

    @classmethod
    def resume(
        cls,
        world: World,
        library: Library,
        name: str,
        version: int | None = None,
        *,
        trainee: int = 0,
        bindings: Mapping[str, str] | None = None,
        structure: Automaton | None = None,
    ) -> TrainingSession:
        """Continue training a library automaton: a session whose draft is that version.

        The version's examples are inherited; :meth:`save` stores the next version.

        Args:
            world: the world to train in.
            library: the library holding the automaton.
            name: its name.
            version: the version to continue (default: the latest).
            trainee: the trained agent.
            bindings: targets for the automaton's parameters.
            structure: states, features, parameters and classifier to continue with instead of
                the saved (trimmed) ones, e.g. to bring back a state trimmed as unused; the saved
                examples must fit it.
        """
        draft = library.get(name, version)
        if structure is not None:
            draft = structure.replace(name=name, examples=draft.examples)
        base = version if version is not None else library.latest_version(name)
        return cls(
            world, draft, library=library, trainee=trainee, bindings=bindings, base_version=base
        )

    @classmethod
    def reopen(
        cls,
        world: World,
        library: Library,
        session_id: int,
        *,
        trainee: int = 0,
        bindings: Mapping[str, str] | None = None,
    ) -> TrainingSession:
        """Continue a stored session (after a crash, or another day) with its live examples.

        The examples are those the database holds for the session, every acknowledged one
        included; new examples are recorded into the same session. The world, the trainee's
        state and the undo history start afresh.

        Raises:
            HitabError: no such session, or it belongs to another world.
            FormatError: the stored draft is malformed.
        """
        return cls(
            world,
            library.session_draft(session_id),
            library=library,
            trainee=trainee,
            bindings=bindings,
            session_id=session_id,
        )

    # -- what the demonstrator sees -----------------------------------------------------------

    @property
    def runtime(self) -> VectorisedRuntime:
        """The runtime stepping the world (replaced by :meth:`restart`)."""
        return self._rt

    @property
    def mode(self) -> Mode:
        """Training or testing; setting it to testing learns the classifiers."""
        return self._mode

    @mode.setter
    def mode(self, mode: Mode | str) -> None:
        try:
            new = Mode(mode)
        except ValueError:
            raise HitabError(f"mode must be 'training' or 'testing', got {mode!r}") from None
        if new is Mode.TESTING:
            self.learn()
        else:
            self._selected = self._runtime_state()
        self._mode = new

    @property
    def state(self) -> str:
        """The trainee's current root state (in training mode: the one selected)."""
        if self._mode is Mode.TRAINING:
            return self._selected
        return self._runtime_state()

    def _runtime_state(self) -> str:
        index = int(self._rt.stacks()[self.trainee, 0])
        return self._draft.states[index].name

    @property
    def stack(self) -> list[str]:
        """The trainee's state names from the root down, as the runtime has them."""
        return self._rt.stack_names(self.trainee)

    @property
    def feature_refs(self) -> tuple[Ref, ...]:
        """Every feature recorded with each example (see :func:`available_features`)."""
        return tuple(self._features)

    def features(self) -> dict[str, float]:
        """The value of every available feature for the trainee now, keyed by reference text."""
        rt, agent = self._rt, self.trainee
        idx = np.array([agent])
        out: dict[str, float] = {}
        for ref in self._features:
            if builtin_domain(ref) is not None:
                value = rt.builtin_feature(ref)[agent]
            else:
                args = tuple(self.bindings.get(a, a) for a in ref.args)
                value = self.world.feature(Ref(ref.name, args), idx)[0]
            out[str(ref)] = float(value)
        return out

    @property
    def examples(self) -> list[Recorded]:
        """The session's live examples with their ids, in recording order."""
        return list(self._examples.values())

    @property
    def automaton(self) -> Automaton:
        """The draft with the session's examples (not trimmed)."""
        if self._automaton is None:
            self._automaton = self._draft.replace(
                examples=tuple(r.example for r in self._examples.values())
            )
        return self._automaton

    @property
    def counts(self) -> SampleCounts:
        """Sample counts of the session's examples (Table 4.3's two columns)."""
        return SampleCounts.of(self.automaton)

    def dead_ends(self) -> list[str]:
        """States the trainee can reach but never leave, by the examples so far.

        A state is reachable if it is ``start`` or an example goes to it; it is a dead end if no
        example leaves it (flag states return to ``start`` by themselves). Entering one, the
        trainee stays there for ever: right for a final "stay" behavior, a trap for a counter
        state or a behavior meant to end. The trainer warns about each.
        """
        a = self.automaton
        leaving = {e.from_state for e in a.examples}
        reached = {START} | {e.to_state for e in a.examples}
        return [
            s.name
            for s in a.states
            if s.name in reached and s.name not in leaving and s.kind is not StateKind.FLAG
        ]

    def one_shot(self, state: str) -> bool:
        """Whether ``state`` is one-shot (no default example is recorded on entering it)."""
        return one_shot(self.catalog, self._draft, state)

    def proposal(self) -> str:
        """The state the learned automaton would most likely choose now (its current state if
        that state has no classifier). Uses the classifiers of the last :meth:`learn`."""
        cur = self.state
        clf = self._learned.get(cur)
        if clf is None:
            return cur
        values = self.features()
        row = np.array([[values[str(f)] for f in self._draft.features]])
        return self._draft.states[int(clf.predict(row)[0])].name

    # -- what the demonstrator does -----------------------------------------------------------

    def _require_training(self, what: str) -> None:
        if self._mode is not Mode.TRAINING:
            raise HitabError(f"{what} needs training mode, the session is in {self._mode} mode")

    def _record(self, examples: Sequence[Example]) -> list[int]:
        action = self._next_action
        self._next_action += 1
        ids = self.library.db.add_examples(self.id, action, examples)
        items = [Recorded(i, e, action) for i, e in zip(ids, examples, strict=True)]
        for r in items:
            self._examples[r.id] = r
        self._undo.append(_Action("record", items))
        self._automaton = None
        return ids

    def select(self, state: str) -> list[int]:
        """The demonstrator chooses the trainee's state; it is entered at the next step.

        Records ``<S_t, f_t, state>`` and, unless ``state`` is one-shot, the default example
        ``<state, f_t, state>``; nothing if ``state`` is already the current state.

        Returns:
            the ids of the recorded examples, committed to the database.

        Raises:
            HitabError: not in training mode, or no such state.
        """
        self._require_training("select")
        target = self._draft.state(state).name
        cur = self._selected
        if target == cur:
            return []
        if not self._recording():  # the demonstrator drives, but the moment is not relevant
            self._selected = target
            return []
        values = self.features()
        examples = [Example(cur, target, values, True)]
        if not self.one_shot(target):
            examples.append(Example(target, target, values, False))
        ids = self._record(examples)
        self._selected = target
        return ids

    def keep_doing(self) -> int | None:
        """Record an explicit "keep doing this" example ``<S_t, f_t, S_t>``; return its id (None
        when :attr:`record_when` says this is not a moment to record)."""
        self._require_training("keep_doing")
        cur = self._selected
        if not self._recording():
            return None
        return self._record([Example(cur, cur, self.features(), True)])[0]

    def delete(self, example_id: int) -> None:
        """Delete one example of the session (undoable)."""
        item = self._examples.get(example_id)
        if item is None:
            raise HitabError(
                f"session {self.id} has no example {example_id} "
                f"(ids: {', '.join(map(str, self._examples)) or 'none'})"
            )
        self.library.db.set_deleted([example_id], True)
        del self._examples[example_id]
        self._undo.append(_Action("delete", [item]))
        self._automaton = None

    def undo(self) -> list[int]:
        """Revert the last recording (select or keep-doing) or deletion; return the ids touched.

        Only examples are reverted: the world and the trainee's state stay as they are.

        Raises:
            HitabError: nothing to undo.
        """
        if not self._undo:
            raise HitabError("nothing to undo")
        action = self._undo.pop()
        ids = [r.id for r in action.items]
        if action.kind == "record":
            self.library.db.set_deleted(ids, True)
            for i in ids:
                self._examples.pop(i, None)
        else:
            self.library.db.set_deleted(ids, False)
            for r in action.items:
                self._examples[r.id] = r
            self._examples = dict(sorted(self._examples.items()))
        self._automaton = None
        return ids

    def correct(
        self,
        state: str,
        corrective: Sequence[Example],
        *,
        method: str = "metric",
        preview: bool = False,
        **params: Any,
    ) -> UnlearningResult:
        """Apply a batch of corrective examples to one state's classifier (chapter 5).

        Runs metric or non-metric unlearning (:func:`~hitab.training.unlearn.apply_corrections`)
        on the state's examples. With ``preview`` nothing changes: the result lists the examples
        that would be removed. Otherwise those examples are deleted and the corrective ones
        recorded (two undoable actions, both committed to the database), and in testing mode the
        classifiers are learned again.

        Args:
            state: the state whose transitions were wrong.
            corrective: what the demonstrator says the state should have done.
            method: ``"metric"`` or ``"nonmetric"``.
            preview: only report what would be removed.
            **params: unlearning parameters (gamma, beta, alpha, mu, tau).
        """
        from hitab.training.unlearn import apply_corrections

        result = apply_corrections(
            self.automaton, self.catalog, state, corrective, method, preview, **params
        )
        if preview:
            return result
        ids = list(self._examples)  # aligned with self.automaton.examples
        removed = [self._examples[ids[i]] for i in result.removed_indices]
        if removed:
            self.library.db.set_deleted([r.id for r in removed], True)
            for r in removed:
                del self._examples[r.id]
            self._undo.append(_Action("delete", removed))
        dropped = set(result.dropped_corrective)
        kept = [e for i, e in enumerate(corrective) if i not in dropped]
        if kept:
            self._record(kept)
        self._automaton = None
        if self._mode is Mode.TESTING:
            self.learn()
        return result

    def set_features(self, features: Sequence[Ref | str]) -> None:
        """Change the selected features: a new projection of the recorded values.

        Raises:
            DefinitionError: a feature that is not available, or that an example lacks.
        """
        draft = self._draft.replace(features=tuple(Ref.parse(f) for f in features))
        available = {str(f) for f in self._features}
        for f in draft.features:
            if str(f) not in available:
                raise DefinitionError(
                    f"feature {str(f)!r} is not available to the trainee "
                    f"(available: {', '.join(sorted(available))})"
                )
        old = self._draft
        self._draft, self._automaton = draft, None
        try:
            self.learn()
        except HitabError:
            self._draft, self._automaton = old, None
            self.learn()
            raise

    def learn(self) -> dict[str, TransitionClassifier]:
        """Learn one classifier per state from the examples; the runtime uses them from now on.

        Returns:
            the classifier of each state that has examples.
        """
        a = self.automaton
        self.catalog.add(a, replace=True)
        self._rt.replace_root(self._root)
        self._learned = fit_transitions(self.catalog, a)
        return dict(self._learned)

    def step(self, hold: np.ndarray | None = None) -> StepRecord:
        """Advance the world by one step.

        In training mode the trainee is forced into the selected state (entered exactly as a
        learned transition would enter it); in testing mode it runs the learned automaton. Other
        agents run the learned automaton too, unless held.

        Args:
            hold: optional boolean array of shape (n_agents,): agents kept in the start state
                this step (idle), e.g. the rest of a team while only the trainee is trained. The
                trainee is never held in training mode. Default: :attr:`held`.
        """
        n = self.world.n_agents
        forced = np.full(n, -1, dtype=np.intp)
        if hold is None:
            hold = self.held
        if hold is not None:
            mask = np.asarray(hold, dtype=bool)
            if mask.shape != (n,):
                raise HitabError(f"hold must have shape ({n},), got {mask.shape}")
            forced[mask] = self._draft.index(START)
        if self._mode is Mode.TRAINING:
            forced[self.trainee] = self._draft.index(self._selected)
        record = self._advance(forced if (forced >= 0).any() else None)
        if self._mode is Mode.TRAINING:
            self._selected = self._runtime_state()  # a flag state returns to start at once
        return record

    @property
    def held(self) -> np.ndarray | None:
        """Agents every :meth:`step` keeps in ``start`` unless told otherwise: boolean array of
        shape (n_agents,), or None (nobody). Behavior bootstrapping's first round holds the
        trainee's teammates this way (:mod:`hitab.training.bootstrap`)."""
        return self._held

    @held.setter
    def held(self, mask: np.ndarray | None) -> None:
        if mask is not None:
            mask = np.asarray(mask, dtype=bool)
            if mask.shape != (self.world.n_agents,):
                raise HitabError(f"held must have shape ({self.world.n_agents},), got {mask.shape}")
        self._held = mask

    @property
    def record_when(self) -> Callable[[TrainingSession], bool] | None:
        """The demonstrator's recording condition, or None (always record).

        While it is false, :meth:`select` still changes the trainee's state but records no
        example, and :meth:`keep_doing` records nothing: behavior bootstrapping waits for the
        other agents to be in a relevant state before collecting an example (dissertation
        section 6.1), so that the features describe the coordination being taught.
        """
        return self._record_when

    @record_when.setter
    def record_when(self, condition: Callable[[TrainingSession], bool] | None) -> None:
        self._record_when = condition

    def _recording(self) -> bool:
        return self._record_when is None or bool(self._record_when(self))

    def set_trainee(self, agent: int) -> None:
        """Train another agent of the world from now on (its current state is kept)."""
        if not 0 <= agent < self.world.n_agents:
            raise HitabError(f"trainee must be in [0, {self.world.n_agents}), got {agent}")
        self.trainee = agent
        self._selected = self._runtime_state()

    @property
    def level(self) -> int:
        """The trainee's level: 0 for an agent, ``k`` for a level-``k`` controller."""
        return 0

    @property
    def base_world(self) -> World:
        """The world the agents live in (for a controller, the world under its team)."""
        return self.world

    @property
    def agents_runtime(self) -> Runtime:
        """The runtime of the world's agents (for a controller, the bottom of its team)."""
        return self._rt

    def trainee_agents(self) -> IntArray:
        """The agents of :attr:`base_world` the trainee is or commands: array of indices."""
        return np.array([self.trainee], dtype=np.intp)

    def member_of(self, agent: int) -> int:
        """The member of the trainee's level that agent ``agent`` of :attr:`base_world` is or
        is commanded by (what a click on that agent selects).

        Raises:
            HitabError: no such agent.
        """
        if not 0 <= agent < self.base_world.n_agents:
            raise HitabError(f"agent index must be in [0, {self.base_world.n_agents}), got {agent}")
        return agent

    def reset_world(self, world: World) -> None:
        """Replace the world (e.g. a fresh one with another seed); every agent restarts.

        Raises:
            HitabError: a world of another kind, or too few agents for the trainee.
        """
        if world.name != self.world.name:
            raise HitabError(f"reset_world needs a {self.world.name!r} world, got {world.name!r}")
        if self.trainee >= world.n_agents:
            raise HitabError(
                f"the trainee is agent {self.trainee}, the new world has {world.n_agents} agents"
            )
        self.world = world
        self.restart()

    def restart(self) -> None:
        """Put every agent back in the start state (as after repositioning the robot by hand).

        Records nothing; the world itself is left as it is.
        """
        self._rt = self._make_runtime()
        for h in self._hooks:
            self._rt.add_hook(h)
        self._selected = START

    def _make_runtime(self) -> VectorisedRuntime:
        """The runtime of the trainee's level (a subclass may build a whole hierarchy)."""
        return VectorisedRuntime(self.world, self._root, self.catalog)

    def _advance(self, forced: IntArray | None) -> StepRecord:
        """Step everything one timestep with the trainee's level forced as given."""
        return self._rt.step(forced)

    def add_hook(self, hook: Hook) -> None:
        """Call ``hook(runtime, record)`` after every step (kept across :meth:`restart`)."""
        self._hooks.append(hook)
        self._rt.add_hook(hook)

    def save(self, name: str | None = None) -> Saved:
        """Trim the automaton and store it in the library as a new version.

        Args:
            name: the library name; default: the draft's name.

        Returns:
            the stored automaton, its version, what was trimmed and its sample counts.

        Raises:
            HitabError: no example leaves the start state (the automaton would idle in
                ``start`` for ever: there is nothing to save yet).
        """
        a = self.automaton
        if not any(e.from_state == START for e in a.examples):
            raise HitabError(
                f"nothing to save: no example of {a.name!r} leaves 'start', so it would idle "
                "there for ever; demonstrate first (choose a state in training mode)"
            )
        if name is not None and name != a.name:
            a = a.replace(name=name)
        result = trim(a, self.catalog)
        version = self.library.save(result.automaton, session=self.id)
        return Saved(result.automaton, version, result, SampleCounts.of(result.automaton))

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

The session extends :class:`~hitab.training.trainee.TraineeWorld` (the world, the trainee, the
runtime stepping them, held agents, hooks) and holds an :class:`~hitab.training.records.ExampleLog`
(the stored examples and their undo history); this module records, learns, corrects and saves.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from hitab.errors import DefinitionError, HitabError
from hitab.learn.base import TransitionClassifier
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import START, Automaton, Example, StateKind
from hitab.model.document import automaton_to_dict
from hitab.model.refs import Ref
from hitab.model.world import World
from hitab.training.library import Library, SampleCounts
from hitab.training.records import ExampleLog, Mode, Recorded, Saved
from hitab.training.storage import Database
from hitab.training.trainee import TraineeWorld
from hitab.training.trim import one_shot, trim

__all__ = ["Mode", "Recorded", "Saved", "TrainingSession"]

if TYPE_CHECKING:
    from hitab.training.unlearn import UnlearningResult


class TrainingSession(TraineeWorld):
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
        bare = draft.replace(examples=())
        super().__init__(world, bare, library=library, trainee=trainee, bindings=bindings)
        self._automaton: Automaton | None = None
        self._learned: dict[str, TransitionClassifier] = {}
        self._record_when: Callable[[TrainingSession], bool] | None = None
        db = library.db
        if session_id is not None:
            self.id = db.session(session_id).id
            self._log = ExampleLog(db, self.id)
            self._log.load()
            self.automaton  # noqa: B018 - checks the stored examples against the draft now
            return
        self.id = db.new_session(library.world, draft.name, automaton_to_dict(bare), base_version)
        self._log = ExampleLog(db, self.id)
        self._log.inherit(draft.examples)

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
    def examples(self) -> list[Recorded]:
        """The session's live examples with their ids, in recording order."""
        return self._log.records

    @property
    def automaton(self) -> Automaton:
        """The draft with the session's examples (not trimmed)."""
        if self._automaton is None:
            self._automaton = self._draft.replace(
                examples=tuple(r.example for r in self._log.records)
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
        ids = self._log.record(examples)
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
        """Delete one example of the session (undoable).

        Raises:
            HitabError: no such example (naming the session's ids).
        """
        self._log.delete([example_id])
        self._automaton = None

    def undo(self) -> list[int]:
        """Revert the last recording (select or keep-doing) or deletion; return the ids touched.

        Only examples are reverted: the world and the trainee's state stay as they are.

        Raises:
            HitabError: nothing to undo.
        """
        ids = self._log.undo()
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
        ids = [r.id for r in self._log.records]  # aligned with self.automaton.examples
        removed = [ids[i] for i in result.removed_indices]
        if removed:
            self._log.delete(removed)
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

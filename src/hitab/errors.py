"""Exceptions raised by hitab.

Every error a user can cause (a bad definition, a malformed file, an unknown name) is raised as a
subclass of :class:`HitabError`, which is a :class:`ValueError`. The CLI catches ``HitabError`` and
prints its message without a traceback; anything else escaping is a bug in hitab.
"""

from __future__ import annotations


class HitabError(ValueError):
    """Base class of every user-facing hitab error."""


class DefinitionError(HitabError):
    """A feature, behavior, target or automaton definition is invalid."""


class FormatError(HitabError):
    """A serialised document (JSON automaton file, database row) is malformed."""


class NotFittedError(HitabError):
    """A classifier was used before ``fit`` was called."""


class FeatureValueError(HitabError):
    """A feature gave a value outside its domain while an automaton ran.

    Learning refuses such values (a boolean 0.7, a category 1.4, NaN); running refuses them
    too, by the same rule (:meth:`hitab.model.features.Domain.contains`), rather than rounding
    them silently.

    Attributes:
        feature: the feature's reference text, e.g. ``"near(home)"``.
        automaton: the name of the automaton whose state read it.
        state: the name of that state.
        agent: the index of the agent (row of the world) that read it.
        value: the value given.
    """

    def __init__(
        self, feature: str, automaton: str, state: str, agent: int, value: float, expected: str
    ) -> None:
        self.feature = feature
        self.automaton = automaton
        self.state = state
        self.agent = agent
        self.value = value
        super().__init__(
            f"feature {feature!r} gave {value!r} to agent {agent} in state {state!r} of "
            f"automaton {automaton!r}, expected {expected}"
        )

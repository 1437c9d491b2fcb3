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

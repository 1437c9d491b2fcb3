"""References: the canonical text form ``Name(arg, ...)`` of a bound behavior, automaton or feature.

``Goto(home)`` names the behavior or automaton ``Goto`` with its single parameter bound to the
target ``home``; ``distance-to(X)`` names a feature whose parameter is bound to the enclosing
automaton's parameter ``X``. A name is a letter followed by letters, digits, ``-`` or ``_``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from hitab.errors import DefinitionError

NAME_PATTERN = r"[A-Za-z][A-Za-z0-9_\-]*"
# Matched with fullmatch: ``$`` would also match before a trailing newline ("go\n").
_NAME_RE = re.compile(NAME_PATTERN)
MAX_NAME_LENGTH = 100
MAX_REF_LENGTH = 1_000
"""Longest reference text: a name and its arguments, with room for spaces."""


def check_name(name: object, what: str) -> str:
    """Return ``name`` if valid, else raise :class:`DefinitionError` naming ``what``."""
    if not isinstance(name, str):
        raise DefinitionError(f"{what} must be a string, got {type(name).__name__} {name!r}")
    if len(name) > MAX_NAME_LENGTH:
        raise DefinitionError(
            f"{what} is longer than {MAX_NAME_LENGTH} characters: {name[:40]!r}..."
        )
    if not _NAME_RE.fullmatch(name):
        raise DefinitionError(
            f"{what} {name!r} is not a valid name (a letter, then letters, digits, '-' or '_')"
        )
    return name


@dataclass(frozen=True, order=True)
class Ref:
    """A name with bound arguments, e.g. ``Ref("Goto", ("home",))``.

    Args:
        name: the behavior, automaton or feature name.
        args: what each parameter is bound to: a target name or a parameter of the enclosing
            automaton, in parameter order.
    """

    name: str
    args: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        check_name(self.name, "name")
        object.__setattr__(self, "args", tuple(self.args))
        for a in self.args:
            check_name(a, f"argument of {self.name}")

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.args)})" if self.args else self.name

    @classmethod
    def parse(cls, text: object) -> Ref:
        """Parse ``"Name"`` or ``"Name(a, b)"``; raise :class:`DefinitionError` if malformed."""
        if isinstance(text, Ref):
            return text
        if not isinstance(text, str):
            raise DefinitionError(f"a reference must be a string like 'Goto(home)', got {text!r}")
        if len(text) > MAX_REF_LENGTH:
            raise DefinitionError(
                f"reference {text[:40]!r}... is {len(text)} characters long, the limit is "
                f"{MAX_REF_LENGTH}"
            )
        # Split by hand: a regular expression with optional spaces around a lazy argument
        # list backtracks in cubic time on a long run of spaces (minutes for 10,000).
        body = text.strip()
        name, paren, rest = body.partition("(")
        name = name.rstrip()
        inner = rest[:-1].strip() if paren and rest.endswith(")") else None
        if (
            not _NAME_RE.fullmatch(name)
            or (paren and inner is None)
            or (inner is not None and ("(" in inner or ")" in inner))
        ):
            raise DefinitionError(
                f"malformed reference {text[:60]!r}, expected 'Name' or 'Name(arg, ...)'"
            )
        if inner is None:
            return cls(name)
        if inner == "":
            raise DefinitionError(f"empty argument list in {text!r}; write {name!r} instead")
        return cls(name, tuple(a.strip() for a in inner.split(",")))

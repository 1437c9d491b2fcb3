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
_NAME_RE = re.compile(rf"^{NAME_PATTERN}$")
_REF_RE = re.compile(rf"^\s*({NAME_PATTERN})\s*(?:\(\s*([^()]*?)\s*\))?\s*$")
MAX_NAME_LENGTH = 100


def check_name(name: object, what: str) -> str:
    """Return ``name`` if valid, else raise :class:`DefinitionError` naming ``what``."""
    if not isinstance(name, str):
        raise DefinitionError(f"{what} must be a string, got {type(name).__name__} {name!r}")
    if len(name) > MAX_NAME_LENGTH:
        raise DefinitionError(
            f"{what} is longer than {MAX_NAME_LENGTH} characters: {name[:40]!r}..."
        )
    if not _NAME_RE.match(name):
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
        m = _REF_RE.match(text)
        if not m:
            raise DefinitionError(
                f"malformed reference {text[:60]!r}, expected 'Name' or 'Name(arg, ...)'"
            )
        name, inner = m.group(1), m.group(2)
        if inner is None:
            return cls(name)
        if inner == "":
            raise DefinitionError(f"empty argument list in {text!r}; write {name!r} instead")
        return cls(name, tuple(a.strip() for a in inner.split(",")))

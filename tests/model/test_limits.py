"""Hostile definitions are refused at stated limits, and checking a large one is linear work."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from hitab.errors import DefinitionError
from hitab.model.automaton import Automaton, State, StateKind
from hitab.model.refs import MAX_REF_LENGTH, Ref, check_name

S, B = StateKind.START, StateKind.BEHAVIOR


@pytest.mark.parametrize(
    "make",
    [
        lambda: check_name("go\n", "state name"),
        lambda: State("go\n", B, Ref("rest")),
        lambda: Automaton("patrol\n", (State("start", S),)),
        lambda: Automaton("patrol", (State("start", S),), params=("X\n",)),
        lambda: Ref("goto", ("home\n",)),
    ],
    ids=["check_name", "state", "automaton", "parameter", "argument"],
)
def test_a_name_with_a_trailing_newline_is_refused(make: Callable[[], object]) -> None:
    with pytest.raises(DefinitionError, match="is not a valid name"):
        make()


def test_references_are_parsed_in_linear_time_and_capped() -> None:
    # Long enough that the old pattern took seconds to backtrack over the spaces (cubic).
    with pytest.raises(DefinitionError, match=f"the limit is {MAX_REF_LENGTH}"):
        Ref.parse("goto(" + " " * 2_000 + "home")
    assert Ref.parse(" goto ( home , X ) ") == Ref("goto", ("home", "X"))
    assert Ref.parse("rest\n") == Ref("rest")
    for bad in ("goto(home", "goto)", "goto(a(b))", "goto(home)x", "1goto", "goto(" + " " * 900):
        with pytest.raises(DefinitionError, match="malformed reference"):
            Ref.parse(bad)
    with pytest.raises(DefinitionError, match="empty argument list"):
        Ref.parse("goto( )")

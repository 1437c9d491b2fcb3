"""Rendered rules are simplified: thresholds on one feature merge into the tightest bounds."""

from __future__ import annotations

import re

import pytest

from hitab.domains.testbed.world import Testbed
from hitab.learn.fitting import fit_transitions
from hitab.learn.render import describe, edge_counts, rule_lines, simplify_rule
from hitab.model.automaton import Automaton, Catalog, Example, State, StateKind
from hitab.model.refs import Ref


@pytest.mark.parametrize(
    ("rule", "simple"),
    [
        # The case: two lower bounds on one feature are one.
        ("ball-x > 129 and ball-x > 208.4 -> forwardR  [4/4]", "ball-x > 208.4 -> forwardR  [4/4]"),
        ("x <= 5 and x <= 3 -> a  [1/1]", "x <= 3 -> a  [1/1]"),
        # A lower and an upper bound make a range, where the feature was first named.
        (
            "x > 1 and y = true and x <= 5 and x <= 3 -> a  [2/3; b 1/3]",
            "1 < x <= 3 and y = true -> a  [2/3; b 1/3]",
        ),
        (
            "distance-to(home) <= 4.9 -> Release  [3/3]",
            "distance-to(home) <= 4.9 -> Release  [3/3]",
        ),
        # Negative numbers, exponents and bound references.
        ("d(a, b) > -2 and d(a, b) > -1e-05 -> go  [1/1]", "d(a, b) > -1e-05 -> go  [1/1]"),
        # What is not a threshold stays as it is: categories, arcs, text that is not a rule.
        (
            "h in [0, 1.5) and h in [0.5, 1) -> turn  [1/1]",
            "h in [0, 1.5) and h in [0.5, 1) -> turn  [1/1]",
        ),
        ("always -> seek  [3/3]", "always -> seek  [3/3]"),
        ("support vectors: a 3, b 2", "support vectors: a 3, b 2"),
        ("  x > 1 and x > 2 -> a  [1/1]", "  x > 2 -> a  [1/1]"),
    ],
)
def test_simplify_rule(rule: str, simple: str) -> None:
    assert simplify_rule(rule) == simple


def _bands() -> tuple[Automaton, Catalog]:
    """An automaton whose tree splits ``energy`` twice on the way to most leaves."""
    S, B = StateKind.START, StateKind.BEHAVIOR
    states = (
        State("start", S),
        State("rest", B, Ref("rest")),
        State("seek", B, Ref.parse("goto(beacon)")),
        State("home", B, Ref.parse("goto(home)")),
        State("jump", B, Ref("jump")),
    )
    bands = ["rest", "seek", "home", "jump"]
    examples = [Example("start", "rest", {"energy": 0.5}, True)]
    for i in range(40):
        energy = (i + 0.5) / 40
        examples.append(Example("rest", bands[int(energy * 4)], {"energy": energy}, True))
    a = Automaton("bands", states, (Ref("energy"),), examples=tuple(examples))
    return a, Catalog(Testbed.VOCABULARY, [a])


def test_learned_rules_name_each_feature_once() -> None:
    a, catalog = _bands()
    lines = rule_lines(a, fit_transitions(catalog, a))
    rules = [line for line in lines if "->" in line]
    assert lines[0] == "from start:"
    assert "from rest:" in lines
    assert len(rules) >= 5
    for rule in rules:
        assert len(re.findall(r"\benergy\b", rule)) <= 1, rule
    assert any(re.search(r"[0-9.]+ < energy <= [0-9.]+ -> (seek|home)", r) for r in rules), rules


def test_hitab_show_prints_simplified_rules() -> None:
    """``describe`` is what ``hitab show`` prints: its rules are the simplified ones."""
    a, catalog = _bands()
    text = describe(a, catalog)
    rules = [line for line in text.splitlines() if "->" in line and "energy" in line]
    assert rules
    assert all(len(re.findall(r"\benergy\b", r)) == 1 for r in rules)


def test_edge_counts_count_examples_and_provided() -> None:
    a, _ = _bands()
    a = a.replace(examples=(*a.examples, Example("rest", "rest", {"energy": 0.1}, False)))
    counts = {(f, t): (n, p) for f, t, n, p in edge_counts(a)}
    assert counts["start", "rest"] == (1, 1)
    assert counts["rest", "rest"] == (11, 10)
    assert counts["rest", "jump"] == (10, 10)
    assert [e[:2] for e in edge_counts(a)][:2] == [("start", "rest"), ("rest", "rest")]

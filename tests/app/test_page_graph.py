"""The automaton graph: directed edges with example counts, self-loops, labels
that fit their nodes, simplified rules."""

from __future__ import annotations

import re
from collections import Counter
from typing import Any

from conftest import LiveServer, new_behavior, open_trainer, press_state, stats, wait_for

STATES = "forwardLeft: walk-forward\nturnRight: turn-right\nstop-and-think: stop"


def test_the_graph_is_directed_with_counts_loops_and_labels_that_fit(
    live_server: LiveServer, page: Any
) -> None:
    open_trainer(page, live_server)
    new_behavior(page, "servo", "graph-look", STATES, "ball-x\nball-visible")
    page.focus("#world")
    # forwardLeft <-> turnRight both ways, and an explicit "keep doing this" in turnRight.
    for key, state in (("1", "forwardLeft"), ("2", "turnRight"), ("1", "forwardLeft")):
        press_state(page, key, state)
    press_state(page, "2", "turnRight")
    page.keyboard.press("k")
    wait_for(page, "() => window.hitabStats.session.counts.provided === 5")
    edges = Counter((e["from"], e["to"]) for e in stats(page)["session"]["examples"])
    assert edges[("forwardLeft", "turnRight")] == 2
    assert edges[("turnRight", "forwardLeft")] == 1
    assert edges[("turnRight", "turnRight")] == 3  # two defaults and one explicit
    # Every edge is an arrow, with its count beside it; self-loops are drawn.
    drawn = page.eval_on_selector_all(
        "#graph path.edge",
        "(ps) => ps.map((p) => [p.dataset.from, p.dataset.to, p.getAttribute('marker-end')])",
    )
    assert {(f, t) for f, t, _ in drawn} == set(edges)
    assert all(m == "url(#arrow)" for _, _, m in drawn)
    counts = page.eval_on_selector_all(
        "#graph text.count",
        "(ts) => ts.map((t) => [t.dataset.from, t.dataset.to, +t.childNodes[0].textContent])",
    )
    assert {(f, t): n for f, t, n in counts} == edges
    # Both directions between two states are told apart (two paths, not one line twice).
    paths = {
        (f, t): d
        for f, t, d in page.eval_on_selector_all(
            "#graph path.edge",
            "(ps) => ps.map((p) => [p.dataset.from, p.dataset.to, p.getAttribute('d')])",
        )
    }
    assert paths[("forwardLeft", "turnRight")] != paths[("turnRight", "forwardLeft")]
    # Each state's label fits its node.
    overflow = page.eval_on_selector_all(
        "#graph .node",
        """(gs) => gs.filter((g) => {
          const s = g.firstElementChild.getBBox(), t = g.querySelector('text').getBBox();
          return t.width > s.width || t.x < s.x || t.x + t.width > s.x + s.width;
        }).map((g) => g.dataset.state)""",
    )
    assert overflow == []
    labels = page.eval_on_selector_all("#graph .node text", "(ts) => ts.map((t) => t.textContent)")
    assert set(labels) == {"start", "forwardLeft", "turnRight", "stop-and-think"}
    # Testing: the rules name each feature once per condition list (thresholds merged).
    page.keyboard.press("t")
    wait_for(page, "() => window.hitabStats.session.mode === 'testing'")
    rules = page.inner_text("#rules")
    assert "from turnRight:" in rules
    for line in rules.splitlines():
        for feature in ("ball-x", "ball-visible"):
            assert len(re.findall(rf"{feature}\b", line)) <= 1, line

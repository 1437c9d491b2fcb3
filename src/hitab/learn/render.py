"""Human-readable renderings of automata: a state list, a text state graph and the learned rules.

The rules are the classifiers' own renderings (:meth:`TransitionClassifier.render`), simplified
for reading by :func:`simplify_rule`: a decision tree repeats a feature on the way to a leaf
(``ball-x > 129 and ball-x > 208.4``), and only the tightest bounds say anything.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

from hitab.learn.base import TransitionClassifier
from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import Automaton, Catalog, StateKind

_THRESHOLD = re.compile(r"^(?P<name>\S(?:.*\S)?) (?P<op><=|>) (?P<value>\S+)$")


def _number(text: str) -> float | None:
    try:
        value = float(text)
    except ValueError:
        return None
    return None if math.isnan(value) else value


def simplify_rule(rule: str) -> str:
    """One rendered rule with the thresholds on each feature merged into the tightest bounds.

    ``ball-x > 129 and ball-x > 208.4 -> forwardR`` becomes ``ball-x > 208.4 -> forwardR``, and
    ``x > 1 and y = true and x <= 5 and x <= 3 -> a`` becomes ``1 < x <= 3 and y = true -> a``:
    the merged condition takes the place of the feature's first one. Conditions other than
    ``feature <= number`` and ``feature > number`` (categories, arcs of toroidal features) are
    kept as they are, and so is a line that is not a rule (``head -> tail``).
    """
    head, sep, tail = rule.rpartition(" -> ")
    if not sep or head.strip() in ("", "always"):
        return rule
    indent = head[: len(head) - len(head.lstrip())]
    conds = head.strip().split(" and ")
    # Per feature: the tightest lower bound (x > lo) and upper bound (x <= hi), as written.
    lower: dict[str, tuple[float, str]] = {}
    upper: dict[str, tuple[float, str]] = {}
    order: list[str | tuple[str]] = []  # a feature name, or (a condition kept as it is,)
    for cond in conds:
        m = _THRESHOLD.match(cond)
        value = _number(m["value"]) if m else None
        if m is None or value is None:
            order.append((cond,))
            continue
        name = m["name"]
        if name not in lower and name not in upper:
            order.append(name)
        if m["op"] == ">":
            if name not in lower or value > lower[name][0]:
                lower[name] = (value, m["value"])
        elif name not in upper or value < upper[name][0]:
            upper[name] = (value, m["value"])
    out = []
    for item in order:
        if isinstance(item, tuple):
            out.append(item[0])
        elif item in lower and item in upper:
            out.append(f"{lower[item][1]} < {item} <= {upper[item][1]}")
        elif item in lower:
            out.append(f"{item} > {lower[item][1]}")
        else:
            out.append(f"{item} <= {upper[item][1]}")
    return f"{indent}{' and '.join(out)}{sep}{tail}"


def rule_lines(a: Automaton, learned: Mapping[str, TransitionClassifier]) -> list[str]:
    """Each state's rules, simplified: ``from s:`` then one indented line per rule.

    Args:
        a: the automaton (its state order names the classes).
        learned: the classifier of each state that has one (:func:`fit_transitions`).
    """
    names = list(a.state_names)
    lines: list[str] = []
    for s in a.states:
        clf = learned.get(s.name)
        if clf is None:
            continue
        lines.append(f"from {s.name}:")
        lines.extend(f"  {simplify_rule(r)}" for r in clf.render(names).splitlines())
    return lines


def state_label(a: Automaton, name: str) -> str:
    """``name [what it runs]`` for display."""
    s = a.state(name)
    if s.run is not None:
        return f"{s.name} [{s.run}]"
    if s.kind is StateKind.START:
        return s.name
    return f"{s.name} [{s.kind.value}]"


def graph_lines(a: Automaton) -> list[str]:
    """The state graph as text: one line per state with outgoing examples, ``s -> t1, t2``.

    Edges are the transitions the examples demonstrate (self-loops are the "keep doing this"
    examples); a state without examples stays where it is.
    """
    lines = []
    for s in a.states:
        targets = sorted({a.examples[i].to_state for i in a.examples_from(s.name)}, key=a.index)
        if targets:
            lines.append(f"{s.name} -> {', '.join(targets)}")
        elif s.kind is not StateKind.FLAG:
            lines.append(f"{s.name} (no examples: stays)")
    return lines


def edge_counts(a: Automaton) -> list[tuple[str, str, int, int]]:
    """The state graph's edges with their example counts: ``(from, to, examples, provided)``.

    In state order (of ``from``, then ``to``); ``provided`` counts the demonstrator's own
    examples, the rest are the default "keep doing this" ones.
    """
    counts: dict[tuple[str, str], list[int]] = {}
    for e in a.examples:
        c = counts.setdefault((e.from_state, e.to_state), [0, 0])
        c[0] += 1
        c[1] += int(e.provided)
    keys = sorted(counts, key=lambda k: (a.index(k[0]), a.index(k[1])))
    return [(f, t, counts[f, t][0], counts[f, t][1]) for f, t in keys]


def describe(a: Automaton, catalog: Catalog) -> str:
    """A full text description: header, states, features, graph and per-state rules."""
    head = f"automaton {a.name}"
    if a.params:
        head += f"({', '.join(a.params)})"
    out = [
        head,
        f"  classifier: {a.classifier.type} {dict(a.classifier.params) or ''}".rstrip(),
        f"  examples: {len(a.examples)}",
        "  states:",
        *(f"    {state_label(a, s.name)}" for s in a.states),
        "  features:",
        *(f"    {f}" for f in a.features),
        "  graph:",
        *(f"    {line}" for line in graph_lines(a)),
        "  rules:",
    ]
    out.extend(f"    {line}" for line in rule_lines(a, fit_transitions(catalog, a)))
    return "\n".join(out)

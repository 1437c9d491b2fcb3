"""Human-readable renderings of automata: a state list, a text state graph and the learned rules."""

from __future__ import annotations

from hitab.learn.fitting import fit_transitions
from hitab.model.automaton import Automaton, Catalog, StateKind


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
    learned = fit_transitions(catalog, a)
    names = list(a.state_names)
    for s in a.states:
        clf = learned.get(s.name)
        if clf is None:
            continue
        out.append(f"    from {s.name}:")
        out.extend(f"      {line}" for line in clf.render(names).splitlines())
    return "\n".join(out)

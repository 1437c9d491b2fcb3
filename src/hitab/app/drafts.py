"""The *New behavior* form's message as an automaton draft (no state here)."""

from __future__ import annotations

from hitab.app.protocol import NewSession
from hitab.errors import HitabError
from hitab.model.automaton import START, Automaton, Catalog, ClassifierSpec, State, StateKind
from hitab.model.refs import Ref


def draft_from(msg: NewSession, catalog: Catalog) -> Automaton:
    """The draft ``msg`` describes, each state's ``run`` resolved in ``catalog``.

    Raises:
        HitabError: no states, a state called ``start``, a state with neither ``run`` nor
            ``kind``, or a reference the catalog does not know.
    """
    if not msg.states:
        raise HitabError(
            "list at least one state, one per line: 'name: behavior' (or 'name: flag')"
        )
    states = [State(START, StateKind.START)]
    for sd in msg.states:
        if sd.name == START:
            raise HitabError(
                "a state cannot be called 'start': every automaton has its own start state "
                "(it idles there until a transition leaves it); choose another name"
            )
        if sd.kind is not None:
            states.append(State(sd.name, StateKind(sd.kind)))
        elif sd.run is not None:
            ref = Ref.parse(sd.run)
            states.append(State(sd.name, catalog.resolve_run(ref), ref))
        else:
            raise HitabError(f"state {sd.name!r} needs 'run' or 'kind'")
    return Automaton(
        msg.name,
        tuple(states),
        tuple(Ref.parse(f) for f in msg.features),
        tuple(msg.params),
        classifier=ClassifierSpec(msg.classifier),
    )


__all__ = ["draft_from"]

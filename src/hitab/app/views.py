"""What the trainer sends the page, built from a domain, a team and a session (no state here).

- :func:`world_info`: a domain as the *New behavior* form offers it (its vocabulary, drawing and
  default draft);
- :func:`palette`: what the trainee of a team's top level may use: basic behaviors (for a
  controller: wrappers of the level below), library automata with their versions, features and
  targets;
- :func:`colouring`: per agent, what the canvas colours it by: its state stack (the leaf state
  is the last) and, under controllers, the state of its controller at each level;
- :func:`rounded`: a snapshot with its floats rounded for the wire.

Everything is read from what the domain declares: nothing here names a world.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from hitab.domains import DomainSpec
from hitab.model.automaton import Vocabulary
from hitab.teams.hierarchy import Hierarchy, Wrapper
from hitab.teams.session import TeamSession, top_world
from hitab.training.library import Library

MAX_BINDINGS = 24
"""Bound forms of one parametrised feature listed in a palette (``distance-to(deposit)``, ...)."""


def rounded(obj: Any) -> Any:
    """``obj`` with floats rounded to 3 decimals (a quarter of the bytes on the wire) and
    non-finite ones replaced by None.

    A list of floats (an agent coordinate) is rounded in one numpy call: done float by float,
    this was most of the time a 781-agent frame took.
    """
    if isinstance(obj, float):
        return round(obj, 3) if math.isfinite(obj) else None
    if isinstance(obj, list):
        if obj and all(type(v) is float for v in obj):
            values = np.round(np.asarray(obj, dtype=np.float64), 3)
            if np.isfinite(values).all():
                out: list[Any] = values.tolist()
                return out
            return [v if math.isfinite(v) else None for v in values.tolist()]
        return [rounded(v) for v in obj]
    if isinstance(obj, dict):
        return {k: rounded(v) for k, v in obj.items()}
    return obj


def _ref(name: str, params: Sequence[str]) -> str:
    return f"{name}({', '.join(params)})" if params else name


def world_info(spec: DomainSpec) -> dict[str, Any]:
    """What the page needs to offer a domain: its vocabulary, its drawing, its draft."""
    v = spec.vocabulary
    draft = spec.default_draft()
    return {
        "name": spec.name,
        "summary": spec.summary,
        "behaviors": [_ref(b.name, b.params) for b in v.behaviors.values()],
        "features": [_ref(f.name, f.params) for f in v.features.values()],
        "targets": sorted(v.targets),
        "drawing": spec.world.drawing.to_dict(),
        "controllers": spec.team is not None,
        "lessons": [lesson.outline() for lesson in spec.lessons()] if spec.curriculum else [],
        "draft": {
            "states": [
                {"name": st.name, "run": str(st.run) if st.run else None, "kind": st.kind.value}
                for st in draft.states
                if st.name != "start"
            ],
            "features": [str(f) for f in draft.features],
        },
    }


def _features(vocab: Vocabulary) -> list[dict[str, Any]]:
    """Every world feature, bound to the targets when it has parameters (at most
    :data:`MAX_BINDINGS` bindings each)."""
    targets = sorted(vocab.targets)
    out = []
    for f in vocab.features.values():
        bound = [
            _ref(f.name, args)
            for args in itertools.islice(
                itertools.product(targets, repeat=len(f.params)), MAX_BINDINGS
            )
        ]
        out.append({"ref": _ref(f.name, f.params), "doc": f.doc, "bound": bound})
    return out


def _origin(team: Hierarchy, name: str, saved: Sequence[Mapping[str, int]]) -> dict[str, Any]:
    """Where a controller's wrapper ``name`` comes from, looking down the levels: an automaton
    the user saved for level ``j`` (with its version), one built into the domain's team, or a
    basic behavior of level ``j`` (for ``j = 0``, the agents')."""
    for j in range(team.n_levels - 1, -1, -1):
        catalog = team.catalogs[j]
        if name in saved[j]:
            return {"origin": "library", "of_level": j, "version": saved[j][name]}
        if name in catalog.automata:
            return {"origin": "built-in", "of_level": j}
        behavior = catalog.vocabulary.behaviors.get(name)
        if behavior is not None and not isinstance(behavior, Wrapper):
            return {"origin": "basic", "of_level": j}
    return {"origin": "basic", "of_level": 0}


def palette(
    team: Hierarchy,
    library: Library,
    saved: Sequence[Mapping[str, int]],
    *,
    world: str,
    structure: str,
) -> dict[str, Any]:
    """What the trainee at the top of ``team`` may use, for the page's palette.

    Args:
        team: the team (its top level is the trainee's).
        library: the top level's library (automata the trainee's states may run).
        saved: for each level below the top (0: the agents), the automata the user saved there
            and their latest versions: what a controller's wrappers command.
        world: the domain's name; structure: the team's structure (``"flat"``, ``"5x5"``), for
            the page to tell one palette from another.

    Returns:
        ``behaviors`` (each with its ``origin``: ``basic``, ``built-in`` or ``library``, and for
        a controller the level it comes from), ``automata`` (the top level's library, with
        versions and sample counts), ``features`` (bound to the targets), ``builtins`` and
        ``targets``.
    """
    level = team.n_levels
    vocab = top_world(team).vocabulary()
    behaviors = []
    for b in vocab.behaviors.values():
        item: dict[str, Any] = {"ref": _ref(b.name, b.params), "doc": b.doc}
        if b.one_shot:
            item["one_shot"] = True
        if isinstance(b, Wrapper) and level:
            item.update(_origin(team, b.name, saved))
        else:
            item.update(origin="basic", of_level=level)
        behaviors.append(item)
    catalog = library.catalog()
    automata = [
        {
            "ref": _ref(e.name, catalog[e.name].params),
            "version": e.version,
            "examples": e.counts.total,
            "provided": e.counts.provided,
        }
        for e in library.entries()
    ]
    return {
        "world": world,
        "structure": structure,
        "level": level,
        "behaviors": behaviors,
        "automata": automata,
        "features": _features(vocab),
        "builtins": ["counter", "done", "failed", "child-counter", "flag(name)"],
        "targets": [{"name": t.name, "doc": t.doc} for t in vocab.targets.values()],
    }


def controllers_only(spec: DomainSpec, saved: Sequence[str]) -> list[str]:
    """The automata a domain's own teams give its agents that only a controller can command.

    The built-in automata of the agents' level of a one-level team (for box foraging, the
    hand-coded behaviors of chapter 7) run only when a controller's wrapper commands them: an
    agent's state cannot run them. Automata the user saved (``saved``) are not listed: those an
    agent can run.
    """
    if spec.team is None:
        return []
    team = spec.new_team(1, 0, (1,))
    return [name for name in team.catalogs[0].automata if name not in saved]


def _stack_paths(session: TeamSession) -> tuple[list[list[str]], list[int]]:
    rt = session.agents_runtime
    stacks = rt.stacks()
    unique, inverse = np.unique(stacks, axis=0, return_inverse=True)
    paths = [rt.program.describe([int(v) for v in row]) for row in unique]
    return paths, np.asarray(inverse).reshape(-1).tolist()


def colouring(session: TeamSession) -> dict[str, Any]:
    """What the canvas colours each agent of the session's world by (in every frame).

    Returns:
        ``paths``: the distinct state stacks of the agents (names from the root down: the last
        is the agent's leaf state); ``agent``: per agent, the index of its stack in ``paths``;
        ``levels``: per controller level (1 first), ``states`` (the level's root states) and
        ``current`` (per controller, its state: an index into ``states``). Which controller
        each agent has is the same all session long: :func:`controllers_of`.
    """
    paths, agent = _stack_paths(session)
    team = session.team
    levels = []
    for k in range(1, team.n_levels + 1):
        rt = team.runtimes[k]
        root = rt.program.nodes[0].automaton
        levels.append({"states": list(root.state_names), "current": rt.stacks()[:, 0].tolist()})
    return {"paths": paths, "agent": agent, "levels": levels}


def controllers_of(team: Hierarchy) -> list[list[int]]:
    """Per controller level (1 first), per agent of the world: the index of its controller."""
    out = []
    for layer in team.layers:
        of_agent = np.zeros(team.world.n_agents, dtype=np.intp)
        of_agent[layer.leaves] = np.arange(layer.leaves.shape[0])[:, None]
        out.append(of_agent.tolist())
    return out


def sessions_list(
    rows: Sequence[Any], examples: Mapping[int, int], current: int | None, known: set[str]
) -> list[dict[str, Any]]:
    """The stored sessions, newest first, for the page's list of sessions to return to.

    Args:
        rows: the stored sessions (:class:`~hitab.training.storage.SessionRow`).
        examples: live examples per session id.
        current: the open session's id.
        known: the registered domains (a session of another one cannot be opened here).
    """
    out = []
    for r in reversed(rows):
        world, _, level = r.world.partition(":L")
        out.append(
            {
                "id": r.id,
                "world": world,
                "level": int(level) if level.isdigit() else 0,
                "name": r.name,
                "created": r.created,
                "examples": examples.get(r.id, 0),
                "current": r.id == current,
                "available": world in known,
            }
        )
    return out

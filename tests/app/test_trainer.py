"""The trainer's teams: automata the user saved for a level run there when training above it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hitab.app.protocol import parse_message
from hitab.app.trainer import Trainer
from hitab.runtime.policies import HandCoded
from hitab.teams.session import TeamSession


def send(t: Trainer, **msg: Any) -> None:
    t.handle(parse_message(json.dumps(msg)))


def trained(t: Trainer, name: str, state: str, steps: int, **session: Any) -> None:
    """Start a foraging session, demonstrate ``state`` for ``steps`` steps (nothing saved)."""
    send(t, type="new_session", world="foraging", name=name, **session)
    send(t, type="select_state", state=state)
    send(t, type="step", n=steps)


def names_in(t: Trainer, level: int) -> dict[str, list[object]]:
    """Automaton name -> the classifier lists of its nodes, in the team's level ``level``."""
    s = t.session
    assert isinstance(s, TeamSession)
    out: dict[str, list[object]] = {}
    for node in s.team.runtimes[level].program.nodes:
        out.setdefault(node.automaton.name, []).extend(node.classifiers)
    return out


def test_a_saved_level_is_commanded_from_the_level_above(tmp_path: Path) -> None:
    t = Trainer(tmp_path / "t.sqlite")
    # Level 1: a controller of five agents, trained to send them foraging, saved.
    trained(
        t,
        "my-control",
        "go",
        3,
        structure="5",
        level=1,
        agents=5,
        states=[{"name": "go", "run": "forage"}],
        features=["someone-is-attached-to-a-box"],
    )
    send(t, type="save", name="my-control")
    # Level 2 over 5 x 5: its wrappers include the saved level-1 controller, which runs as
    # trained under it (the built-in control-forage-1 stays hand-coded).
    trained(
        t,
        "boss",
        "delegate",
        3,
        structure="5x5",
        level=2,
        agents=25,
        states=[
            {"name": "delegate", "run": "my-control"},
            {"name": "builtin", "run": "control-forage-1"},
        ],
        features=["someone-needs-help"],
    )
    level1 = names_in(t, 1)
    assert "my-control" in level1
    assert not any(isinstance(c, HandCoded) for c in level1["my-control"])
    assert any(isinstance(c, HandCoded) for c in level1["control-forage-1"])
    s = t.session
    assert isinstance(s, TeamSession)
    rt = s.team.runtimes[1]
    root = rt.program.nodes[0].automaton
    under = s.team.layers[-1].subordinates[s.trainee]
    running = {root.states[i].name for i in rt.stacks()[under, 0]}
    assert running == {"my-control"}
    t.close()


def test_a_saved_agent_behavior_replaces_the_built_in(tmp_path: Path) -> None:
    """An agent automaton saved under a built-in's name runs as trained, not hand-coded."""
    t = Trainer(tmp_path / "t.sqlite")
    trained(
        t,
        "wander",
        "ahead",
        2,
        agents=1,
        states=[{"name": "ahead", "run": "forward"}, {"name": "turn", "run": "rotate-left"}],
        features=["i-can-see-a-box"],
    )
    send(t, type="save", name="wander")
    trained(
        t,
        "boss",
        "go",
        2,
        structure="5",
        level=1,
        agents=5,
        states=[{"name": "go", "run": "forage"}],
    )
    agents = names_in(t, 0)
    s = t.session
    assert isinstance(s, TeamSession)
    # The saved version (trimmed to the states visited), not the built-in four-state walk.
    assert s.team.catalogs[0]["wander"].state_names == ("start", "ahead")
    assert not any(isinstance(c, HandCoded) for c in agents["wander"])
    assert any(isinstance(c, HandCoded) for c in agents["forage"])
    t.close()

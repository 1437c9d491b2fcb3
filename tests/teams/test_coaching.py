"""Controller sessions record examples like agent sessions and drive the top of a hierarchy."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.foraging.teachers import (
    AGENT_SCRIPTS,
    control_forage_1_draft,
    controller_scripts,
    controller_spec,
)
from hitab.domains.foraging.training import hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.errors import HitabError
from hitab.model.automaton import Automaton
from hitab.runtime.policies import install_hand_coded
from hitab.teams.coaching import ControllerSession, correct, demonstrate
from hitab.teams.hierarchy import Hierarchy


def build(a: Automaton, episode: int) -> Hierarchy:
    world = Foraging(5, 20 + episode, size=(60.0, 60.0), boxes=(5, 5))
    h = Hierarchy(
        world,
        hand_coded_behaviors().agent_catalog(),
        branching=(5,),
        top=a,
        specs=[controller_spec()],
    )
    install_hand_coded(h.runtimes[:1], AGENT_SCRIPTS)
    return h


def test_recording_rules() -> None:
    s = ControllerSession(build, control_forage_1_draft())
    assert s.state == "start"
    s.select("forage")
    assert [(e.from_state, e.to_state, e.provided) for e in s.examples] == [
        ("start", "forage", True),
        ("forage", "forage", False),
    ]
    s.select("forage")  # already there: nothing
    s.keep_doing()
    assert len(s.examples) == 3
    assert set(s.examples[0].values) >= {"someone-is-attached-to-a-box", "everyone-is-done"}
    s.step()
    agents = s.hierarchy.runtimes[0]
    assert {agents.stack_names(i)[0] for i in range(5)} == {"forage"}
    assert s.counts.total == 3
    assert s.counts.provided == 2


def test_demonstrate_then_correct_learns_the_script() -> None:
    script = controller_scripts(1)[0]
    rng = np.random.default_rng(0)
    s = ControllerSession(build, script.draft)
    demonstrate(s, script, 1500, rng)
    s.restart(1)
    corrections = correct(s, script, 600, rng)
    assert corrections >= 0
    learned = s.automaton
    assert {e.from_state for e in learned.examples} >= {"start", "forage", "join"}
    assert s.proposal() in learned.state_names


def test_needs_controllers() -> None:
    def flat(a: Automaton, episode: int) -> Hierarchy:
        return Hierarchy(
            Foraging(2, 0), hand_coded_behaviors().agent_catalog(), agent_root="forage"
        )

    with pytest.raises(HitabError, match="needs a hierarchy with controllers"):
        ControllerSession(flat, control_forage_1_draft())

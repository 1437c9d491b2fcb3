"""Training the top controller of a hierarchy with the ordinary session."""

from __future__ import annotations

import numpy as np

from hitab.domains.testbed.world import Testbed
from hitab.model import Automaton, Catalog, Example, Ref, State, StateKind
from hitab.teams.hierarchy import Hierarchy
from hitab.teams.session import HierarchySession, controller_library
from hitab.testing import controllers_for_testbed
from hitab.training.session import Mode, TrainingSession
from hitab.training.storage import Database

S, B = StateKind.START, StateKind.BEHAVIOR


def agents() -> Catalog:
    always = {"start": "go"}
    go_home = Automaton(
        "go-home",
        (State("start", S), State("go", B, Ref("goto", ("home",)))),
        (),
        (),
        tuple(Example(a, b, {}) for a, b in always.items()),
    )
    return Catalog(Testbed.VOCABULARY, [go_home])


def hierarchy(seed: int = 0) -> Hierarchy:
    return Hierarchy(Testbed(6, seed), agents(), branching=(3,), specs=[controllers_for_testbed(1)])


DRAFT = Automaton(
    "boss",
    (State("start", S), State("home", B, Ref("go-home")), State("rest", B, Ref("rest"))),
    (Ref("someone-near-home"),),
)


def test_controller_session_records_and_commands() -> None:
    db = Database(":memory:")
    h = hierarchy()
    lib = controller_library(db, h)
    assert lib.world == "testbed:L1"
    s = HierarchySession(h, DRAFT, library=lib)
    assert s.world.n_agents == 2
    s.select("home")
    s.step()
    names = list(h.runtimes[0].program.root.state_names)
    agent_states = {names[i] for i in h.stacks()[0][:, 0]}
    # Only controller 0 is driven; the other is held by nothing and stays at start.
    assert "go-home" in agent_states
    assert s.counts.total == 2
    assert s.counts.provided == 1
    for _ in range(40):
        s.step()
    s.select("rest")
    s.step()
    assert s.state == "rest"
    s.mode = Mode.TESTING
    for _ in range(5):
        s.step()
    saved = s.save()
    assert saved.version == 1
    reopened = HierarchySession(hierarchy(), DRAFT, library=lib, session_id=s.id)
    assert [r.id for r in reopened.examples] == [r.id for r in s.examples]
    assert isinstance(reopened, TrainingSession)
    assert np.all(h.world.feature("distance-to(home)") >= 0)

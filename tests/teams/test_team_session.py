"""Training the top level of a team (controllers, or agents) with the ordinary session."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.foraging.teachers import (
    AGENT_SCRIPTS,
    control_forage_1_draft,
    controller_scripts,
    controller_spec,
)
from hitab.domains.foraging.teams import hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model import Automaton, Catalog, Example, Ref, State, StateKind
from hitab.runtime.policies import install_hand_coded
from hitab.teams.hierarchy import Hierarchy
from hitab.teams.session import TeamSession, team_library
from hitab.testing import controllers_for_testbed
from hitab.training.session import Mode, TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import ScriptTeacher, coach, run_teacher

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
    lib = team_library(db, h)
    assert lib.world == "testbed:L1"
    s = TeamSession(h, DRAFT, library=lib)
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
    reopened = TeamSession(hierarchy(), DRAFT, library=lib, session_id=s.id)
    assert [r.id for r in reopened.examples] == [r.id for r in s.examples]
    assert isinstance(reopened, TrainingSession)
    assert np.all(h.world.feature("distance-to(home)") >= 0)


def foraging_team(seed: int = 20) -> Hierarchy:
    """Five hand-coded foragers under one level-1 controller, top open."""
    h = Hierarchy(
        Foraging(5, seed, size=(60.0, 60.0), boxes=(5, 5)),
        hand_coded_behaviors().agent_catalog(),
        branching=(5,),
        specs=[controller_spec()],
    )
    h.on_start.append(lambda runtimes: install_hand_coded(runtimes[:1], AGENT_SCRIPTS))
    return h


def test_recording_rules_at_the_controller_level() -> None:
    team = foraging_team()
    s = TeamSession(
        team, control_forage_1_draft(), library=team_library(Database(":memory:"), team)
    )
    assert s.level == 1
    assert s.state == "start"
    s.select("forage")
    examples = [r.example for r in s.examples]
    assert [(e.from_state, e.to_state, e.provided) for e in examples] == [
        ("start", "forage", True),
        ("forage", "forage", False),
    ]
    s.select("forage")  # already there: nothing
    s.keep_doing()
    assert len(s.examples) == 3
    assert set(examples[0].values) >= {"someone-is-attached-to-a-box", "everyone-is-done"}
    s.step()
    agents = s.agents_runtime
    assert {agents.stack_names(i)[0] for i in range(5)} == {"forage"}
    assert s.counts.total == 3
    assert s.counts.provided == 2
    assert s.trainee_agents().tolist() == [0, 1, 2, 3, 4]
    assert s.member_of(3) == 0
    with pytest.raises(HitabError, match="agent index"):
        s.member_of(5)


def test_demonstrate_then_correct_on_new_scenes_learns_the_script() -> None:
    """The teachers drive a controller as they drive an agent; a new episode is a new world
    under the same team (reset_world), and a scene hook rearranges the world before steps."""
    script = controller_scripts(1)[0]
    team = foraging_team()
    s = TeamSession(team, script.draft, library=team_library(Database(":memory:"), team))
    teacher = ScriptTeacher(script)
    seen: list[int] = []
    run = run_teacher(s, teacher, 1500, scene=lambda session: seen.append(session.base_world.t))
    assert run.selections > 0
    assert seen[:3] == [0, 1, 2]
    first = s.base_world
    s.reset_world(Foraging(5, 21, size=(60.0, 60.0), boxes=(5, 5)))
    assert s.base_world is not first
    assert s.team.world is s.base_world
    assert s.state == "start"
    coach(s, teacher, 600)
    learned = s.automaton
    assert {e.from_state for e in learned.examples} >= {"start", "forage", "gather"}
    assert s.proposal() in learned.state_names
    with pytest.raises(HitabError, match="needs a 'foraging' world"):
        s.reset_world(Testbed(5, 0))


def test_a_flat_team_session_is_an_agent_session() -> None:
    """With no controllers the team's top level is the agents: the same examples and the same
    trajectory as a plain training session on the same world."""
    draft = Automaton(
        "walk",
        (State("start", S), State("go", B, Ref("goto", ("home",))), State("r", B, Ref("rest"))),
        (Ref("near", ("home",)), Ref("energy")),
    )
    plain = TrainingSession(Testbed(4, 3), draft)
    team = Hierarchy(Testbed(4, 3), Catalog(Testbed.VOCABULARY))
    flat = TeamSession(team, draft, library=team_library(Database(":memory:"), team))
    assert flat.level == 0
    for s in (plain, flat):
        for t in range(60):
            if t % 20 == 5:
                s.select("go" if s.state != "go" else "r")
            s.step(hold=np.array([False, True, False, False]))
        s.mode = Mode.TESTING
        for _ in range(30):
            s.step()
    assert [r.example for r in plain.examples] == [r.example for r in flat.examples]
    np.testing.assert_array_equal(plain.world.pos, flat.world.pos)  # type: ignore[attr-defined]
    np.testing.assert_array_equal(plain.runtime.stacks(), flat.runtime.stacks())


def _jump_or_rest(name: str, features: tuple[str, ...]) -> Automaton:
    return Automaton(
        name,
        (State("start", S), State("jump", B, Ref("jump")), State("rest", B, Ref("rest"))),
        tuple(Ref.parse(f) for f in features),
    )


@pytest.mark.parametrize(("state", "recorded"), [("jump", 1), ("rest", 2)])
def test_a_commanded_one_shot_behavior_gets_no_default_example(state: str, recorded: int) -> None:
    """Line 932: entering a one-shot state records <S, f, S'> alone, a lasting one also the
    default <S', f, S'>. A controller's wrapper of the one-shot ``jump`` is one-shot too, so a
    controller's session records exactly what an agent's does."""
    agent = TrainingSession(Testbed(1, 0), _jump_or_rest("hop", ("energy",)))
    team = hierarchy()
    boss = TeamSession(
        team,
        _jump_or_rest("boss", ("someone-near-home",)),
        library=team_library(Database(":memory:"), team),
    )
    assert team.layers[0].vocabulary().behaviors["jump"].one_shot
    for s in (agent, boss):
        assert s.one_shot(state) is (state == "jump")
        assert len(s.select(state)) == recorded
        assert [(r.example.from_state, r.example.to_state) for r in s.examples] == [
            ("start", state),
            *([(state, state)] if recorded == 2 else []),
        ]


def test_the_trainer_offers_a_count_among_the_controller_features() -> None:
    """The palette of a foraging controller session (what the trainer lists) has the count
    statistic ``agents-done`` at every level."""
    from hitab.app.views import palette
    from hitab.domains import get_domain

    spec = get_domain("foraging")
    for branching in ((5,), (5, 5)):
        team = spec.new_team(int(np.prod(branching)), 0, branching)
        lib = team_library(Database(":memory:"), team)
        listed = palette(team, lib, [{}] * len(branching), world="foraging", structure="5")
        assert "agents-done" in [f["ref"] for f in listed["features"]]

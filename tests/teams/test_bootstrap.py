"""Behavior bootstrapping: do-nothing teammates, distribution to all, a random trainee each
round, and examples recorded only when the others are in a relevant state."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model import Automaton, Ref, State, StateKind
from hitab.model.world import World
from hitab.teams.bootstrap import Bootstrap, BootstrapRound, bootstrap
from hitab.training.session import Mode, TrainingSession
from hitab.training.teacher import FunctionTeacher

S, B = StateKind.START, StateKind.BEHAVIOR
DRAFT = Automaton(
    "walk",
    (State("start", S), State("go", B, Ref("goto", ("home",))), State("rest", B, Ref("rest"))),
    (Ref("near", ("home",)),),
)


def session(n: int = 4) -> TrainingSession:
    return TrainingSession(Testbed(n, 3), DRAFT)


def test_round_zero_teammates_do_nothing() -> None:
    s = session()
    boot = Bootstrap(s)
    assert boot.teammates().tolist() == [1, 2, 3]
    s.select("go")
    for _ in range(5):
        s.step()
    assert s.stack == ["go"]
    assert [s.runtime.stack_names(i) for i in (1, 2, 3)] == [["start"]] * 3


def test_distribute_copies_the_behavior_to_all_and_draws_a_new_trainee() -> None:
    s = session()
    boot = Bootstrap(s, seed=1)
    s.select("go")
    for _ in range(3):
        s.step()
    before = s.trainee
    nxt = boot.distribute()
    assert nxt != before
    assert s.trainee == nxt
    assert boot.round == 1
    assert boot.trainees == [before, nxt]
    assert s.held is None
    s.mode = Mode.TESTING
    s.step()
    # every agent, the old trainee and the new one included, runs the learned start -> go
    assert [s.runtime.stack_names(i) for i in range(4)] == [["go"]] * 4


def test_nothing_is_recorded_while_the_others_are_not_in_a_relevant_state() -> None:
    s = session()
    ready = [False]
    boot = Bootstrap(s, relevant=lambda _: ready[0])
    assert s.select("go") == []
    assert s.state == "go"  # still driven
    assert s.keep_doing() is None
    assert s.counts.total == 0
    ready[0] = True
    assert len(s.select("rest")) == 2
    assert s.counts.total == 2
    boot.relevant = None
    assert s.keep_doing() is not None


def test_a_team_of_one_cannot_bootstrap() -> None:
    with pytest.raises(HitabError, match="at least two agents"):
        Bootstrap(session(1))


def test_bootstrap_rounds_with_a_scripted_teacher() -> None:
    """Two rounds: the first trainee among idle teammates, the second among copies."""

    def go_home(state: str, f: object) -> str:
        return "go"

    def rest_near_home(state: str, f: dict[str, float]) -> str:  # type: ignore[type-arg]
        return "rest" if f["near(home)"] > 0.5 else "go"

    def place(world: World, episode: int) -> None:
        assert isinstance(world, Testbed)
        world.pos[:] = np.array([3.0, 3.0]) + np.arange(world.n_agents)[:, None]

    s = session()
    seen: list[tuple[int, bool]] = []
    logs = bootstrap(
        s,
        [
            BootstrapRound(FunctionTeacher(go_home), episodes=1, steps=20),
            BootstrapRound(FunctionTeacher(rest_near_home), episodes=2, steps=80),  # type: ignore[arg-type]
        ],
        place,
        seed=2,
        after_round=lambda b, log: seen.append((log.trainee, b.session.held is not None)),
    )
    assert [log.round for log in logs] == [0, 1]
    assert logs[0].trainee != logs[1].trainee
    assert seen == [(logs[0].trainee, True), (logs[1].trainee, False)]
    assert logs[1].counts.total > logs[0].counts.total
    assert s.record_when is None


def test_the_demonstrators_pick_replaces_the_draw_and_round_zero_holds_follow() -> None:
    s = session()
    boot = Bootstrap(s, seed=1)
    boot.set_trainee(2)
    assert s.trainee == 2
    assert boot.trainees == [2]
    assert s.held is not None
    assert s.held.tolist() == [True, True, False, True]
    boot.distribute()
    boot.set_trainee(0)  # after round 0 nobody is held any more
    assert s.held is None


def test_a_round_can_correct_from_its_first_episode_in_its_own_scenes() -> None:
    """``demonstrations=0``: the round only corrects the distributed behavior (testing mode);
    a round's ``place`` sets up its own episodes."""
    placed: list[tuple[str, int]] = []

    def place(world: World, episode: int) -> None:
        placed.append(("default", episode))

    def own(world: World, episode: int) -> None:
        placed.append(("own", episode))

    s = session()
    modes: list[Mode] = []

    class Watch(FunctionTeacher):
        def choose(self, view: object) -> str:  # type: ignore[override]
            modes.append(s.mode)
            return "go"

    logs = bootstrap(
        s,
        [
            BootstrapRound(FunctionTeacher(lambda st, f: "go"), episodes=1, steps=3),
            BootstrapRound(
                Watch(lambda st, f: "go"), episodes=2, steps=3, demonstrations=0, place=own
            ),
        ],
        place,
    )
    assert placed == [("default", 0), ("own", 1), ("own", 2)]
    assert logs[1].runs[0].corrections == 0  # the learned start -> go is accepted
    assert set(modes) == {Mode.TESTING}

"""Behavior bootstrapping: do-nothing teammates, distribution to all, a random trainee each
round, and examples recorded only when the others are in a relevant state (a curriculum's
rounds drive it: ``test_curriculum.py``)."""

from __future__ import annotations

import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model import Automaton, Ref, State, StateKind
from hitab.training.bootstrap import Bootstrap
from hitab.training.session import Mode, TrainingSession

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

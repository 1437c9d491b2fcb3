"""Training keepaway: the relevant-state condition, the copy to all keepers, the demonstrators,
and seeded runs of every training (both decompositions, with and without bootstrapping)."""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.keepaway import Keepaway
from hitab.domains.keepaway.evaluation import Keepers, measure
from hitab.domains.keepaway.teachers import DECOMPOSITIONS, Demonstrator, Thresholds
from hitab.domains.keepaway.training import (
    ROUNDS,
    TeammatesIn,
    Trained,
    restart_with,
    teammate_states,
    train,
    train_lower,
    train_without_bootstrap,
)
from hitab.learn.fitting import check_spec
from hitab.model import Automaton, Ref, State, StateKind
from hitab.model.document import parse
from hitab.training.bootstrap import Bootstrap
from hitab.training.session import Mode, TrainingSession
from hitab.training.teacher import View

S, B = StateKind.START, StateKind.BEHAVIOR
OPEN_OR_HOLD = Automaton(
    "open-or-hold",
    (State("start", S), State("get-open", B, Ref("get-open")), State("hold", B, Ref("hold-ball"))),
    (Ref("closest-to-ball"),),
)


def _session(seed: int = 0) -> TrainingSession:
    return TrainingSession(Keepaway(3, seed), OPEN_OR_HOLD)


def test_teammate_states_reads_the_trainees_own_field() -> None:
    s = TrainingSession(Keepaway(6, 0), OPEN_OR_HOLD, trainee=4)
    assert teammate_states(s) == ("start", "start")
    s.select("hold")
    s.step(hold=np.array([False, False, False, True, False, True]))
    assert s.stack == ["hold"]
    assert teammate_states(s) == ("start", "start")  # agents 0-2 play in another field
    lonely = TrainingSession(Keepaway(1, 0), OPEN_OR_HOLD)
    assert teammate_states(lonely) == ("start", "start")  # the do-nothing keepers


def test_nothing_is_recorded_until_the_teammates_are_in_a_relevant_state() -> None:
    s = _session()
    both_open = TeammatesIn.of(("get-open", "get-open"))
    boot = Bootstrap(s)  # round 0, always relevant: the trainee learns start -> get-open
    assert len(s.select("get-open")) == 2
    s.step()
    boot.relevant = both_open
    assert s.select("hold") == []  # the teammates idle in start: not relevant
    assert s.state == "hold"  # but the trainee is driven all the same
    assert s.keep_doing() is None
    assert s.counts.total == 2
    nxt = boot.distribute()  # the teammates now get open from the start
    s.restart()
    s.step()
    mates = [i for i in range(3) if i != nxt]
    assert [s.runtime.stack_names(i) for i in mates] == [["get-open"], ["get-open"]]
    assert teammate_states(s) == ("get-open", "get-open")
    assert len(s.select("hold")) == 2
    assert s.counts.total == 4
    assert both_open.describe() == "(get-open, get-open)"
    assert TeammatesIn.of(("get-open", "control")) == TeammatesIn.of(("control", "get-open"))


def test_distribute_copies_the_top_level_to_every_keeper_of_the_field() -> None:
    s = _session(seed=4)
    boot = Bootstrap(s, seed=3)
    first = s.trainee
    s.select("hold")
    s.step()
    assert [s.runtime.stack_names(i) for i in range(3) if i != first] == [["start"]] * 2
    nxt = boot.distribute()
    assert nxt != first
    assert s.held is None
    s.mode = Mode.TESTING
    s.restart()
    s.step()
    # every keeper, the new trainee and the old one included, runs the learned start -> hold
    assert [s.runtime.stack_names(i) for i in range(3)] == [["hold"]] * 3


def test_restart_with_puts_the_trainee_at_the_ball_or_away_from_it() -> None:
    w = Keepaway(3, 5)
    rng = np.random.default_rng(0)
    for trainee in range(3):
        for closest in (True, False):
            restart_with(w, trainee, closest=closest, rng=rng)
            d = np.hypot(*(w.pos[0, :3] - w.ball_pos[0]).T)
            assert (int(np.argmin(d)) == trainee) is closest
    assert len(w.episodes()) == 0  # the interrupted episodes are not logged


def _view(state: str, **features: float) -> View:
    return View(0, state, features, Keepaway(1, 0), 0, 0)


def test_the_demonstrator_tolerates_thresholds_and_corrects_only_what_it_teaches() -> None:
    approach = DECOMPOSITIONS["A"][0]
    teacher = Demonstrator(approach, Thresholds(), tolerance=0.15)
    view = _view("fast", **{"distance-to(ball)": 4.6})  # medium below 5 m, fast within 15 %
    assert teacher.choose(view) == "medium"
    assert teacher.accepts(view, "fast")
    assert teacher.accepts(view, "medium")
    assert not teacher.accepts(view, "slow")
    top = DECOMPOSITIONS["A"][-1]
    focused = Demonstrator(top, teaches=frozenset({"get-open"}))
    yelled = {"a-teammate-is-closer-to-ball": 1.0, "i-was-yelled-at": 1.0, "done": 0.0}
    assert not focused.accepts(_view("get-open", **yelled), "get-open")
    assert focused.accepts(_view("control", **yelled), "get-open")  # not taught this round


def test_rounds_follow_the_dissertations_order() -> None:
    a, b = ROUNDS["A"], ROUNDS["B"]
    assert [r.teaches for r in a] == [{"start"}, {"control"}, {"get-open"}]
    assert [r.teaches for r in b] == [{"start", "get-open", "get-ball"}, {"get-open", "wait"}]
    assert a[0].relevant == b[0].relevant == TeammatesIn.of(("start", "start"))
    assert a[1].relevant == TeammatesIn.of(("get-open", "get-open"))


def test_lower_automata_train_the_same_from_the_same_seed() -> None:
    one, two = train_lower("A", 3), train_lower("A", 3)
    for part in DECOMPOSITIONS["A"][:-1]:
        assert one.get(part.name).examples == two.get(part.name).examples


@pytest.mark.parametrize(("decomposition", "dissertation"), [("A", 49), ("B", 42)])
def test_train_a_decomposition_with_bootstrapping(decomposition: str, dissertation: int) -> None:
    trained = train(decomposition, seed=0)
    names = [p.name for p in DECOMPOSITIONS[decomposition]]
    assert list(trained.counts) == names
    assert trained.total.total <= dissertation  # Tables 6.1 and 6.2
    assert [r.round for r in trained.rounds] == list(range(len(ROUNDS[decomposition])))
    assert trained.rounds[-1].counts == trained.counts[names[-1]]
    totals = [r.counts.total for r in trained.rounds]
    assert totals == sorted(totals)
    assert totals[0] > 0
    main, catalog = parse(trained.document, Keepaway.VOCABULARY, check_spec=check_spec)
    assert main.name == names[-1]
    assert {a.name for a in catalog.dependencies(main)} == set(names[:-1])
    # The last round taught the transition on a yell, recorded while the others were relevant.
    answer = {"A": "control", "B": "wait"}[decomposition]
    assert any(
        (e.from_state, e.to_state) == ("get-open", answer) and e.values["i-was-yelled-at"] > 0.5
        for e in main.examples
    )
    again = Trained.from_dict(trained.to_dict())
    assert again == trained
    episodes = measure(Keepers(document=trained.document), episodes=6, fields=3, seed=1)
    assert len(episodes) == 6
    assert (episodes.seconds > 0).all()


def test_without_bootstrapping_the_trainee_is_never_yelled_at() -> None:
    trained = train_without_bootstrap("A", budget=6, seed=0, max_episodes=8)
    top = parse(trained.document, Keepaway.VOCABULARY, check_spec=check_spec)[0]
    assert trained.rounds == ()
    assert trained.counts["keepaway-a"].total >= 6
    # Among idle teammates nobody passes to the trainee: no example has a yell.
    assert all(e.values["i-was-yelled-at"] == 0.0 for e in top.examples)

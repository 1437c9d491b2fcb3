"""Scripted teachers drive sessions as a human would: examples only on changes, counted as in
Table 4.3; coaching corrects only what the learned automaton gets wrong."""

from __future__ import annotations

from collections.abc import Mapping

from hitab.domains.testbed.world import Testbed
from hitab.model.automaton import Automaton, State, StateKind
from hitab.model.refs import Ref
from hitab.training.session import Mode, TrainingSession
from hitab.training.teacher import FunctionTeacher, Teacher, View, coach, run_teacher


def draft() -> Automaton:
    S, B = StateKind.START, StateKind.BEHAVIOR
    return Automaton(
        "zone-walker",
        (
            State("start", S),
            State("left", B, Ref("turn-left")),
            State("ahead", B, Ref("forward")),
            State("jump", B, Ref("jump")),
        ),
        (Ref("zone"),),
    )


def policy(state: str, f: Mapping[str, float]) -> str:
    """Walk ahead in the northern zones, turn in the southern ones."""
    return "ahead" if f["zone"] in (0.0, 1.0) else "left"


def test_run_teacher_records_only_on_changes() -> None:
    s = TrainingSession(Testbed(1, 3), draft())
    changes = 0
    last = "start"
    seen: list[str] = []

    class Watching(FunctionTeacher):
        def choose(self, view: View) -> str:
            nonlocal changes, last
            want = super().choose(view)
            if want != last:
                changes += 1
                last = want
            seen.append(want)
            return want

    run = run_teacher(s, Watching(policy), 300)
    assert run.steps == 300
    assert run.selections == changes
    assert run.keep_doings == 0
    assert s.counts.provided == changes
    assert s.counts.total == 2 * changes  # a default example after every change
    assert run.added == s.counts
    provided = [r.example for r in s.examples if r.example.provided]
    assert [e.to_state for e in provided] == [
        seen[i] for i in range(len(seen)) if i == 0 or seen[i] != seen[i - 1]
    ]


def test_keep_every_adds_provided_self_loops() -> None:
    s = TrainingSession(Testbed(1, 3), draft())
    run = run_teacher(s, FunctionTeacher(lambda st, f: "left", keep_every=10), 35)
    assert run.selections == 1
    assert run.keep_doings == 3
    assert s.counts.provided == 4
    assert s.counts.total == 5


def test_stop_ends_a_run() -> None:
    s = TrainingSession(Testbed(1, 3), draft())
    run = run_teacher(s, FunctionTeacher(policy), 100, stop=lambda v: v.t >= 7)
    assert run.stopped
    assert run.steps == 7


class Strict(Teacher):
    def choose(self, view: View) -> str:
        return policy(view.state, view.features)


def test_coach_corrects_until_the_automaton_agrees() -> None:
    s = TrainingSession(Testbed(1, 4), draft())
    first = coach(s, Strict(), 200)
    assert first.corrections > 0
    assert s.counts.provided == first.selections + first.keep_doings == first.corrections
    assert s.mode is Mode.TESTING
    # Now the learned automaton makes the teacher's choices on its own.
    later = coach(s, Strict(), 200)
    assert later.corrections <= 1
    agree = 0
    for _ in range(100):
        view_features = s.features()
        if s.proposal() == policy(s.state, view_features):
            agree += 1
        s.step()
    assert agree >= 99

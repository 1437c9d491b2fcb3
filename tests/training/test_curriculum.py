"""Curricula: how a lesson's episodes go (set-up, restart, runs, scene, end), when a lesson is
done, rounds of bootstrapping, options, teaching some lessons only; and the worked example of
docs/training.md, which runs as written."""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hitab.domains import DomainSpec
from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model import Automaton, Ref, State, StateKind
from hitab.training.curriculum import (
    Curriculum,
    Episode,
    Lesson,
    Option,
    Round,
    Setup,
    agent_session,
)
from hitab.training.library import Library
from hitab.training.session import Mode, TrainingSession
from hitab.training.storage import Database
from hitab.training.teacher import FunctionTeacher, View

DOCS = Path(__file__).resolve().parents[2] / "docs" / "training.md"
S, B, A = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON
WALK = Automaton(
    "walk",
    (State("start", S), State("go", B, Ref("goto", ("home",))), State("rest", B, Ref("rest"))),
    (Ref("near", ("home",)),),
)


def rest_near_home(state: str, f: Mapping[str, float]) -> str:
    return "rest" if f["near(home)"] > 0.5 else "go"


def library() -> Library:
    return Library(Database(":memory:"), Testbed)


def walk_lesson(**kw: Any) -> Lesson:
    args: dict[str, Any] = {
        "session": agent_session(lambda s: Testbed(1, s.lesson_seed)),
        "teacher": lambda seed: FunctionTeacher(rest_near_home),
        "steps": 60,
    }
    return Lesson("walk", lambda: WALK, **{**args, **kw})


def anywhere(ep: Episode) -> None:
    ep.world.pos[0] = ep.rng.uniform(0.0, 20.0, size=2)  # type: ignore[attr-defined]


def test_the_worked_example_of_the_docs_runs() -> None:
    text = DOCS.read_text()
    section = text.split("## Curricula: how a world teaches its behaviors", 1)[1]
    block = re.findall(r"```python\n(.*?)```", section, flags=re.S)[0]
    namespace: dict[str, Any] = {}
    exec(compile(block, str(DOCS), "exec"), namespace)
    taught = namespace["taught"]
    assert list(taught) == ["go-home", "seek-or-home"]
    home, seek = taught["go-home"], taught["seek-or-home"]
    assert home.episodes[0].kind == "demonstration"
    assert [e.run.corrections for e in home.episodes[-2:]] == [0, 0]  # done once quiet
    assert [r.round for r in seek.rounds] == [0, 1]
    assert seek.rounds[0].trainee != seek.rounds[1].trainee
    assert {e.kind for e in seek.episodes[1:]} == {"correction"}  # round 1: demonstrations=0
    lib = namespace["library"]
    assert {e.name for e in lib.entries()} == {"go-home", "seek-or-home"}
    # the bigger behavior runs the saved go-home as a state
    assert lib.get("seek-or-home").state("home").run == Ref("go-home")


def test_an_episode_is_set_up_then_restarted_then_run() -> None:
    calls: list[tuple[str, int, int]] = []

    def place(ep: Episode) -> None:
        calls.append(("place", ep.index, len(ep.session.stack)))
        ep.world.t += 100  # the scene takes the demonstrator some time

    def before_run(ep: Episode) -> None:
        calls.append(("run", ep.index, ep.start))
        ep.notes["runs"] = ep.notes.get("runs", 0) + 1

    lesson = walk_lesson(
        episodes=2, runs=2, steps=lambda ep: 5 + ep.index, place=place, before_run=before_run
    )
    taught = Curriculum("c", (lesson,)).run(library())["walk"]
    assert [c[0] for c in calls] == ["place", "run", "run", "place", "run", "run"]
    assert [c[1] for c in calls] == [0, 0, 0, 1, 1, 1]
    assert calls[1][2] == 100  # start: the world's time once the scene was set
    assert [e.run.steps for e in taught.episodes] == [10, 12]  # two runs of 5, of 6
    assert [e.kind for e in taught.episodes] == ["demonstration", "correction"]


def test_a_lesson_without_restart_goes_on_where_the_last_episode_ended() -> None:
    stacks: list[list[str]] = []

    def look(ep: Episode) -> None:
        stacks.append(ep.session.stack)

    Curriculum("c", (walk_lesson(episodes=2, steps=3, restart=False, before_run=look),)).run(
        library()
    )
    assert stacks[0] == ["start"]
    assert stacks[1] != ["start"]  # not restarted: still walking or resting


def test_an_episode_ends_when_over_says_so() -> None:
    def rested(view: View, ep: Episode) -> bool:
        return view.state == "rest"

    lesson = walk_lesson(episodes=1, steps=500, place=anywhere, over=rested)
    run = Curriculum("c", (lesson,)).run(library())["walk"].episodes[0].run
    assert run.stopped
    assert run.steps < 500


def test_a_lesson_ends_once_quiet_or_enough() -> None:
    quiet = walk_lesson(episodes=20, steps=80, place=anywhere, quiet=2)
    taught = Curriculum("c", (quiet,)).run(library())["walk"]
    logs = taught.episodes
    assert len(logs) < 20
    assert [e.run.corrections for e in logs[-2:]] == [0, 0]
    assert logs[-1].counts == taught.counts

    def enough(s: TrainingSession) -> bool:
        return s.counts.total >= 2

    few = walk_lesson(episodes=20, steps=80, place=anywhere, enough=enough)
    assert len(Curriculum("c", (few,)).run(library())["walk"].episodes) == 1


def test_the_same_seed_teaches_the_same_examples() -> None:
    lesson = walk_lesson(episodes=4, steps=80, place=anywhere)
    one = Curriculum("c", (lesson,)).run(library(), seed=3)["walk"].automaton.examples
    two = Curriculum("c", (lesson,)).run(library(), seed=3)["walk"].automaton.examples
    other = Curriculum("c", (lesson,)).run(library(), seed=4)["walk"].automaton.examples
    assert one == two
    assert one != other


def test_lesson_seeds_follow_their_index_or_offset() -> None:
    seeds: list[int] = []

    def world(setup: Setup) -> Testbed:
        seeds.append(setup.lesson_seed)
        return Testbed(1, setup.lesson_seed)

    first = walk_lesson(session=agent_session(world), steps=2)
    two = replace(first, name="two", draft=lambda: WALK.replace(name="two"))
    Curriculum("c", (first, two)).run(library(), seed=2)
    Curriculum("c", (first, replace(two, seed=7))).run(library(), seed=2)
    assert seeds == [2000, 2001, 2000, 2007]


def test_a_teacher_may_drop_the_default_example_of_a_change() -> None:
    class Jumpy(FunctionTeacher):
        def keeps_default(self, view: View, state: str) -> bool:
            return state != "go"

    lesson = walk_lesson(teacher=lambda _: Jumpy(lambda st, f: "go"), steps=3)
    automaton = Curriculum("c", (lesson,)).run(library())["walk"].automaton
    assert [(e.from_state, e.to_state, e.provided) for e in automaton.examples] == [
        ("start", "go", True)
    ]


def test_rounds_bootstrap_the_team() -> None:
    """Round 0 among held teammates; the behavior distributed between rounds; a round's own
    set-up, teacher focus and recording condition; the condition cleared at the end."""
    placed: list[tuple[int, int]] = []
    held: list[bool] = []
    modes: list[Mode] = []

    def place(ep: Episode) -> None:
        placed.append((ep.round, ep.index))
        held.append(ep.session.held is not None)
        world = ep.world
        assert isinstance(world, Testbed)
        world.pos[:] = np.array([3.0, 3.0]) + np.arange(world.n_agents)[:, None]

    class Watch(FunctionTeacher):
        """Round 1's own teacher, which notes the mode it is asked in."""

        def choose(self, view: View) -> str:
            modes.append(sessions_now[0].mode)
            return super().choose(view)

    sessions_now: list[TrainingSession] = []

    def session(setup: Setup, draft: Automaton) -> TrainingSession:
        sessions_now.append(TrainingSession(Testbed(4, setup.lesson_seed), draft))
        return sessions_now[0]

    relevant = [0]

    def counted(s: TrainingSession) -> bool:
        relevant[0] += 1
        return True

    lesson = Lesson(
        "walk",
        lambda: WALK,
        session,
        lambda seed: FunctionTeacher(lambda st, f: "go"),
        place=place,
        steps=20,
        rounds=(
            Round(1),
            Round(
                2,
                steps=80,
                demonstrations=0,
                relevant=counted,
                teacher=lambda seed: Watch(rest_near_home),
            ),
        ),
    )
    sessions: list[TrainingSession] = []
    taught = Curriculum("c", (lesson,)).run(
        library(), seed=2, after_round=lambda les, s, log: sessions.append(s)
    )["walk"]
    assert placed == [(0, 0), (1, 1), (1, 2)]
    assert held == [True, False, False]  # round 0's teammates idle, then they run copies
    assert [r.round for r in taught.rounds] == [0, 1]
    assert taught.rounds[0].trainee != taught.rounds[1].trainee
    assert taught.rounds[1].counts.total > taught.rounds[0].counts.total
    assert [e.kind for e in taught.episodes] == ["demonstration", "correction", "correction"]
    assert relevant[0] > 0
    assert set(modes) == {Mode.TESTING}  # round 1 only corrects, with its own teacher
    assert sessions[-1].record_when is None


def test_a_round_corrects_only_the_states_it_teaches() -> None:
    """A teacher that objects to everything corrects nothing outside ``teaches``."""

    class Contrary(FunctionTeacher):
        def accepts(self, view: View, state: str) -> bool:
            return False

    def lesson(teaches: frozenset[str]) -> Lesson:
        return Lesson(
            "walk",
            lambda: WALK,
            agent_session(lambda s: Testbed(3, s.lesson_seed)),
            lambda seed: Contrary(rest_near_home),
            steps=30,
            rounds=(Round(1), Round(1, demonstrations=0, teaches=teaches)),
        )

    none = Curriculum("c", (lesson(frozenset({"nowhere"})),)).run(library())["walk"]
    some = Curriculum("c", (lesson(frozenset({"go", "rest", "start"})),)).run(library())["walk"]
    assert none.rounds[1].corrections == 0
    assert some.rounds[1].corrections > 0


def walk(state: str, f: Mapping[str, float]) -> str:
    return "walk"


def test_teaching_some_lessons_reads_the_others_from_the_library() -> None:
    home = walk_lesson(steps=40, place=anywhere)
    outer_draft = Automaton(
        "outer", (State("start", S), State("walk", A, Ref("walk"))), (Ref("done"),)
    )

    def reads_walk(setup: Setup, draft: Automaton) -> TrainingSession:
        setup.automaton("walk")  # as taught in this run, else the library's
        return TrainingSession(Testbed(1, setup.lesson_seed), draft, library=setup.library)

    outer = Lesson(
        "outer", lambda: outer_draft, reads_walk, lambda _: FunctionTeacher(walk), steps=5
    )
    both = Curriculum("c", (home, outer))
    lib = library()
    with pytest.raises(HitabError, match="run the lesson 'walk' first"):
        both.run(lib, lessons=["outer"])
    both.run(lib, lessons=["walk"])
    taught = both.run(lib, lessons=["outer"])
    assert list(taught) == ["outer"]
    assert lib.latest_version("outer") == 1
    with pytest.raises(HitabError, match="has no lesson nope"):
        both.run(lib, lessons=["nope"])


def test_options_build_the_lessons() -> None:
    def lessons(steps: int = 5, names: tuple[str, ...] = ("a",)) -> tuple[Lesson, ...]:
        one = walk_lesson(steps=steps)
        return tuple(replace(one, name=n, draft=lambda n=n: WALK.replace(name=n)) for n in names)

    def positive(text: str) -> int:
        if not text.isdigit() or int(text) < 1:
            raise HitabError(f"--steps must be a positive whole number, got {text!r}")
        return int(text)

    c = Curriculum(
        "c",
        lessons,
        options=(
            Option("steps", "steps per run", 5, positive),
            Option("names", "lessons", ("a",), str, repeatable=True),
        ),
    )
    assert [x.name for x in c.plan()] == ["a"]
    assert c.parse({"steps": ["7"], "names": ["a", "b"]}) == {"steps": 7, "names": ("a", "b")}
    assert [(x.name, x.steps) for x in c.plan(**c.parse({"names": ["b", "c"]}))] == [
        ("b", 5),
        ("c", 5),
    ]
    with pytest.raises(HitabError, match="has no option colour"):
        c.parse({"colour": ["red"]})
    with pytest.raises(HitabError, match="given more than once"):
        c.parse({"steps": ["1", "2"]})
    with pytest.raises(HitabError, match="positive whole number"):
        c.parse({"steps": ["0"]})
    with pytest.raises(HitabError, match="teaches a twice"):
        c.plan(names=("a", "a"))


def test_a_lesson_needs_an_episode_and_a_run() -> None:
    with pytest.raises(HitabError, match="episodes must be at least 1, got 0"):
        walk_lesson(episodes=0)
    with pytest.raises(HitabError, match="runs must be at least 1, got 0"):
        walk_lesson(runs=0)


def test_a_domain_without_a_curriculum_cannot_train() -> None:
    spec = DomainSpec(Testbed)
    with pytest.raises(HitabError, match="declares no curriculum"):
        spec.train(Database(":memory:"))
    taught = DomainSpec(Testbed, curriculum=Curriculum("c", (walk_lesson(steps=5),))).train(
        Database(":memory:"), seed=1
    )
    assert taught["walk"].library == "testbed"
    assert taught["walk"].lesson.outline()["states"] == ["start", "go", "rest"]

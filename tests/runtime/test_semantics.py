"""Timestep semantics (design section 3), run against both runtimes.

Every test here is parametrized over the reference interpreter and the vectorised runtime, in the
spirit of running a flat suite against the hierarchical machine: both must pass the same cases.
"""

from __future__ import annotations

import numpy as np
import pytest

from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model import Automaton, Catalog, Example, Ref, State, StateKind
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG
RUNTIMES = [ReferenceInterpreter, VectorisedRuntime]


def always(frm: str, to: str) -> Example:
    """An example that makes state ``frm`` always go to ``to`` (no features needed)."""
    return Example(frm, to, {})


def make(kind: type[Runtime], root: Automaton, *lib: Automaton, n: int = 3) -> Runtime:
    return kind(Testbed(n, 0), root, Catalog(Testbed.VOCABULARY, lib))


@pytest.fixture(params=RUNTIMES, ids=["reference", "vectorised"])
def runtime(request: pytest.FixtureRequest) -> type[Runtime]:
    kind: type[Runtime] = request.param
    return kind


def test_state_without_examples_stays(runtime: type[Runtime]) -> None:
    a = Automaton("idle", (State("start", S), State("x", B, Ref("forward"))))
    rt = make(runtime, a)
    rt.run(5)
    assert (rt.stacks()[:, 0] == 0).all()
    assert rt.last is not None
    assert rt.last.transitions.shape == (0, 4)


def test_flag_returns_to_start_and_parent_reads_it_next_step(runtime: type[Runtime]) -> None:
    blink = Automaton(
        "blink", (State("start", S), State("done", F)), (), (), (always("start", "done"),)
    )
    parent = Automaton(
        "parent",
        (State("start", S), State("c", A, Ref("blink")), State("r", B, Ref("rest"))),
        (Ref("done"),),
        (),
        (
            Example("start", "c", {"done": 0.0}),
            Example("c", "c", {"done": 0.0}),
            Example("c", "r", {"done": 1.0}),
        ),
    )
    rt = make(runtime, parent, blink)
    first = rt.step()
    # The parent enters c; the fresh child decides in the same step, raises done, returns to start.
    assert first.stacks.tolist() == [[1, 0]] * 3
    assert sorted(first.transitions[:, 1].tolist()) == [0, 0, 0, 1, 1, 1]
    second = rt.step()
    # The parent sees done = true now and moves to r; the child is discarded.
    assert second.stacks.tolist() == [[2, -1]] * 3


def test_counter_changes_once_per_entry(runtime: type[Runtime]) -> None:
    a = Automaton(
        "count",
        (State("start", S), State("inc", StateKind.INCREMENT_COUNTER)),
        (),
        (),
        (always("start", "inc"), always("inc", "start")),
    )
    rt = make(runtime, a)
    rt.run(10)
    counters = (
        rt.counter[0]
        if isinstance(rt, VectorisedRuntime)
        else np.array([r.counter for r in rt.roots])  # type: ignore[attr-defined]
    )
    assert counters.tolist() == [5, 5, 5]


def test_counter_state_that_persists_increments_once(runtime: type[Runtime]) -> None:
    a = Automaton(
        "count-once",
        (State("start", S), State("inc", StateKind.INCREMENT_COUNTER), State("x", B, Ref("rest"))),
        (),
        (),
        (always("start", "inc"), always("inc", "inc")),
    )
    rt = make(runtime, a)
    rt.run(6)
    counters = (
        rt.counter[0]
        if isinstance(rt, VectorisedRuntime)
        else np.array([r.counter for r in rt.roots])  # type: ignore[attr-defined]
    )
    assert counters.tolist() == [1, 1, 1]


def test_one_shot_behavior_runs_once_per_entry(runtime: type[Runtime]) -> None:
    a = Automaton(
        "hop",
        (State("start", S), State("jump", B, Ref("jump"))),
        (),
        (),
        (always("start", "jump"), always("jump", "jump")),
    )
    rt = make(runtime, a)
    rt.run(8)
    assert isinstance(rt.world, Testbed)
    assert rt.world.jumps.tolist() == [1, 1, 1]


def test_start_and_stop_hooks(runtime: type[Runtime]) -> None:
    a = Automaton(
        "toggle",
        (State("start", S), State("go", B, Ref("goto", ("home",))), State("r", B, Ref("rest"))),
        (),
        (),
        (always("start", "go"), always("go", "r"), always("r", "go")),
    )
    rt = make(runtime, a)
    rt.run(5)  # go, r, go, r, go
    assert isinstance(rt.world, Testbed)
    assert rt.world.starts.tolist() == [3, 3, 3]
    assert rt.world.stops.tolist() == [2, 2, 2]


def test_restart_stops_the_behavior_and_starts_afresh(runtime: type[Runtime]) -> None:
    """A restarted agent's behavior is stopped at once; what it enters next is started anew,
    even the same behavior; the others are untouched."""
    a = Automaton(
        "stay",
        (
            State("start", S),
            State("go", B, Ref("goto", ("home",))),
            State("c", StateKind.INCREMENT_COUNTER),
        ),
        (),
        (),
        (always("start", "c"), always("c", "go"), always("go", "go")),
    )
    rt = make(runtime, a)
    rt.run(3)  # c, go, go
    assert isinstance(rt.world, Testbed)
    assert rt.world.starts.tolist() == [1, 1, 1]
    assert rt.builtin_feature("counter").tolist() == [1.0, 1.0, 1.0]
    rt.restart_agents(np.array([1, 1]))
    assert rt.world.stops.tolist() == [0, 1, 0]
    assert rt.stack_names(1) == ["start"]
    assert rt.builtin_feature("counter").tolist() == [1.0, 0.0, 1.0]
    rt.run(2)  # agent 1: c, go (started again)
    assert rt.world.starts.tolist() == [1, 2, 1]
    assert rt.builtin_feature("counter").tolist() == [1.0, 1.0, 1.0]
    assert [rt.stack_names(i) for i in range(3)] == [["go"]] * 3
    with pytest.raises(HitabError, match="agents must be in"):
        rt.restart_agents(np.array([3]))


def test_builtin_features_of_the_root(runtime: type[Runtime]) -> None:
    child = Automaton(
        "tick",
        (
            State("start", S),
            State("inc", StateKind.INCREMENT_COUNTER),
            State("done", StateKind.FLAG),
        ),
        (),
        (),
        (always("start", "inc"), always("inc", "done")),
    )
    parent = Automaton(
        "outer",
        (State("start", S), State("c", A, Ref("tick"))),
        (),
        (),
        (always("start", "c"),),
    )
    rt = make(runtime, parent, child)
    rt.step()  # outer: c; tick: inc (its counter 1)
    assert rt.builtin_feature("child-counter").tolist() == [1.0, 1.0, 1.0]
    assert rt.builtin_feature("done").tolist() == [0.0, 0.0, 0.0]
    rt.step()  # tick: done (flag raised, back to start)
    assert rt.builtin_feature("done").tolist() == [1.0, 1.0, 1.0]
    assert rt.builtin_feature("flag(done)").tolist() == [1.0, 1.0, 1.0]
    with pytest.raises(HitabError, match="not a built-in feature"):
        rt.builtin_feature("energy")


def test_child_gets_a_fresh_instance_on_each_entry(runtime: type[Runtime]) -> None:
    child = Automaton(
        "tick",
        (State("start", S), State("inc", StateKind.INCREMENT_COUNTER), State("x", B, Ref("rest"))),
        (),
        (),
        (always("start", "inc"), always("inc", "x")),
    )
    parent = Automaton(
        "outer",
        (State("start", S), State("c", A, Ref("tick")), State("r", B, Ref("rest"))),
        (),
        (),
        (always("start", "c"), always("c", "r"), always("r", "c")),
    )
    rt = make(runtime, parent, child)
    seen = []
    for _ in range(6):
        rt.step()
        seen.append(rt.stacks()[0].tolist())
    # c (child at inc) / r / c (fresh child: inc again, counter 1 not 2) ...
    assert seen == [[1, 1], [2, -1], [1, 1], [2, -1], [1, 1], [2, -1]]


def test_parameter_bound_through_the_hierarchy(runtime: type[Runtime]) -> None:
    seek = Automaton(
        "seek",
        (State("start", S), State("go", B, Ref("goto", ("X",)))),
        (),
        ("X",),
        (always("start", "go"),),
    )
    top = Automaton(
        "top",
        (State("start", S), State("s", A, Ref("seek", ("home",)))),
        (),
        (),
        (always("start", "s"),),
    )
    rt = make(runtime, top, seek, n=20)
    world = rt.world
    assert isinstance(world, Testbed)
    before = world.feature("distance-to(home)").mean()
    rt.run(60)
    assert world.feature("distance-to(home)").mean() < before / 3


def test_hooks_receive_records(runtime: type[Runtime]) -> None:
    a = Automaton(
        "h", (State("start", S), State("x", B, Ref("rest"))), (), (), (always("start", "x"),)
    )
    rt = make(runtime, a)
    got = []
    rt.add_hook(lambda r, rec: got.append((rec.t, rec.stacks.copy())))
    rt.run(3)
    assert [t for t, _ in got] == [1, 2, 3]
    assert rt.stack_names(0) == ["x"]


def test_behaviors_say_whether_they_have_hooks() -> None:
    """The vectorised runtime groups entries and exits only for behaviors with hooks."""
    from hitab.model.behaviors import BasicBehavior, FunctionBehavior

    def noop(world: object, idx: object, args: object) -> None:
        return None

    class Stepper(BasicBehavior):
        name = "stepper"

        def step(self, world: object, idx: object, args: object) -> None:
            return None

    class Starter(Stepper):
        def start(self, world: object, idx: object, args: object) -> None:
            return None

    assert not FunctionBehavior("plain", noop).has_hooks
    assert FunctionBehavior("hooked", noop, stop=noop).has_hooks
    assert not Stepper().has_hooks
    assert Starter().has_hooks
    vocab = Testbed.VOCABULARY
    assert vocab.behaviors["goto"].has_hooks  # the hooks the test above counts

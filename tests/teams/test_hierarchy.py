"""Agent hierarchies: commands flow down, statistics flow up, both runtimes agree."""

from __future__ import annotations

import json
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hitab.domains.foraging.design import LEGACY
from hitab.domains.foraging.teams import ForagingBehaviors, build_hierarchy, hand_coded_behaviors
from hitab.domains.foraging.world import Foraging
from hitab.domains.testbed.world import Testbed
from hitab.errors import HitabError
from hitab.model import Automaton, Catalog, Example, Ref, State, StateKind
from hitab.model.automaton import Vocabulary
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.runtime.backend import available_backends
from hitab.teams.hierarchy import Hierarchy, controller_vocabulary, parse_structure
from hitab.testing import controllers_for_testbed, random_library

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG


def random_hierarchy(seed: int, branching: tuple[int, ...], runtime: type[Runtime]) -> Hierarchy:
    agents = random_library(Testbed.VOCABULARY, seed, depth=2)
    below = agents.catalog
    specs = [controllers_for_testbed(k + 1) for k in range(len(branching))]
    libraries = []
    top = None
    for k, spec in enumerate(specs):
        vocab = controller_vocabulary(below, spec, has_superior=k + 1 < len(branching))
        case = random_library(vocab, seed + 1000 * (k + 1), depth=2, prefix=f"c{k + 1}x")
        libraries.append(list(case.catalog.automata.values()))
        below = Catalog(vocab, libraries[-1])
        top = case.root
    groups = 1 + seed % 2
    world = Testbed(groups * (int(np.prod(branching)) if branching else 4), seed)
    return Hierarchy(
        world,
        agents.catalog,
        agent_root=agents.root,
        branching=branching,
        top=top,
        controller_libraries=libraries,
        specs=specs,
        runtime=runtime,
    )


@settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(
    seed=st.integers(0, 2**31 - 1),
    branching=st.sampled_from([(), (3,), (2, 2), (2, 3), (2, 2, 2)]),
)
def test_hierarchy_runtimes_agree(seed: int, branching: tuple[int, ...]) -> None:
    """The reference interpreter and every backend; the testbed's controller statistics and
    group-centre target have no compiled forms, so controllers run mixed nodes and leaves."""
    ref = random_hierarchy(seed, branching, ReferenceInterpreter)
    vecs = [
        random_hierarchy(seed, branching, partial(VectorisedRuntime, backend=b))
        for b in available_backends()
    ]
    for t in range(120):
        ref.step()
        for vec in vecs:
            vec.step()
            for level, (a, b) in enumerate(zip(ref.stacks(), vec.stacks(), strict=True)):
                np.testing.assert_array_equal(a, b, err_msg=f"level {level} differs at step {t}")
            np.testing.assert_array_equal(ref.world.pos, vec.world.pos)  # type: ignore[attr-defined]


@pytest.mark.skipif("numba" not in available_backends(), reason="Numba cannot run here")
@pytest.mark.parametrize("kind", ["hand-coded", "hand-coded legacy", "trained"])
def test_foraging_hierarchies_compiled_match_numpy(kind: str) -> None:
    """Box foraging under three levels runs wholly compiled (features, behaviors, rules,
    statistics, targets, wrappers) and step for step as the numpy backend runs it, under the
    default design and the legacy one (both forms of someone-needs-help)."""
    trained = kind == "trained"
    if trained:
        path = Path(__file__).parents[2] / "docs/results/foraging/behaviors.json"
        behaviors = ForagingBehaviors.from_dict(json.loads(path.read_text()))
    else:
        behaviors = hand_coded_behaviors(LEGACY if kind.endswith("legacy") else None)
    runs = []
    for backend in ("numpy", "numba"):
        world = Foraging(125, 4, size=(120.0, 120.0), boxes=(5,) * 8 + (25,) * 2)
        rt = partial(VectorisedRuntime, backend=backend)
        runs.append((world, build_hierarchy(world, behaviors, (5, 5, 5), runtime=rt)))
    (wa, ha), (wb, hb) = runs
    held = 0
    for t in range(600):
        ha.step()
        hb.step()
        for level, (a, b) in enumerate(zip(ha.stacks(), hb.stacks(), strict=True)):
            np.testing.assert_array_equal(a, b, err_msg=f"level {level} differs at step {t}")
        for attr in ("pos", "heading", "attached", "box_pos"):
            np.testing.assert_array_equal(getattr(wa, attr), getattr(wb, attr), err_msg=attr)
        held += int(np.count_nonzero(wa.attached >= 0))
    assert all(rt.compiled for rt in hb.runtimes)
    if not trained:  # hand-coded: every node and leaf has its compiled form
        for rt in hb.runtimes:
            packed = rt._engine.packed  # type: ignore[union-attr]
            assert packed is not None
            assert packed.compiled_nodes == len(rt.program.nodes)
            assert not packed.python_leaves
    assert held > 0  # boxes were found and held


def test_random_hierarchies_exercise_commands() -> None:
    """Across seeds, controllers do switch their subordinates' behaviors. (Random controllers
    whose classifiers take their majority settle more often than those that draw, so it takes
    more seeds than when every classifier drew.)"""
    switched = 0
    for seed in range(24):
        h = random_hierarchy(seed, (2, 2), VectorisedRuntime)
        seen: set[int] = set()
        for _ in range(80):
            h.step()
            seen |= set(h.stacks()[0][:, 0].tolist())
        switched += len(seen) > 2
    assert switched >= 4


def test_parse_structure() -> None:
    assert parse_structure("5x5x5x5") == (5, 5, 5, 5)
    assert parse_structure("flat") == ()
    with pytest.raises(HitabError, match="bad hierarchy structure"):
        parse_structure("5xfive")


def always(frm: str, to: str, **values: float) -> Example:
    return Example(frm, to, values)


def go_home() -> Automaton:
    """Go home; raise ``done`` there."""
    return Automaton(
        "go-home",
        (State("start", S), State("go", B, Ref("goto", ("home",))), State("done", F)),
        (Ref("near", ("home",)),),
        (),
        (
            always("start", "go", **{"near(home)": 0.0}),
            always("go", "go", **{"near(home)": 0.0}),
            always("go", "done", **{"near(home)": 1.0}),
        ),
    )


def test_controller_commands_and_reads_flags() -> None:
    """A controller sends its agents home; when one is done it makes them all rest."""
    vocab = Testbed.VOCABULARY
    agents = Catalog(vocab, [go_home()])
    spec = controllers_for_testbed()
    cvocab = controller_vocabulary(agents, spec, has_superior=False)
    boss = Automaton(
        "boss",
        (State("start", S), State("home", B, Ref("go-home")), State("rest", B, Ref("rest"))),
        (Ref("someone-done"),),
        (),
        (
            always("start", "home", **{"someone-done": 0.0}),
            always("home", "home", **{"someone-done": 0.0}),
            always("home", "rest", **{"someone-done": 1.0}),
        ),
    )
    Catalog(cvocab, [boss])
    world = Testbed(6, 3)
    h = Hierarchy(world, agents, branching=(3,), top=boss, specs=[spec])
    names = [s.name for s in h.runtimes[0].program.root.states]
    assert names == ["start", "go-home", "rest"] or names == ["start", "rest", "go-home"]
    h.step()
    agent_states = [names[i] for i in h.stacks()[0][:, 0]]
    assert agent_states == ["go-home"] * 6
    for _ in range(300):
        h.step()
        if (h.stacks()[1][:, 0] == 2).all():
            break
    # Both controllers saw a subordinate finish and switched every subordinate to rest.
    assert (h.stacks()[1][:, 0] == 2).all()
    assert [names[i] for i in h.stacks()[0][:, 0]] == ["rest"] * 6


def test_wrong_agent_count() -> None:
    agents = random_library(Testbed.VOCABULARY, 1, depth=1)
    with pytest.raises(HitabError, match="needs a multiple of 6 agents"):
        Hierarchy(
            Testbed(5, 0),
            agents.catalog,
            branching=(3, 2),
            top="x",
            specs=[controllers_for_testbed(1), controllers_for_testbed(2)],
        )


def test_member_rows_are_the_gathers() -> None:
    """Block views of per-member arrays equal indexing by the member lists, in any order."""
    from hitab.teams.hierarchy import ControllerLayer

    rng = np.random.default_rng(0)
    world = Testbed(12, 0)
    below = random_library(Testbed.VOCABULARY, 1, depth=1).catalog
    spec = controllers_for_testbed()
    blocks = np.arange(12).reshape(4, 3)
    shuffled = rng.permutation(12).reshape(4, 3)
    for members in (blocks, shuffled):
        layer = ControllerLayer(world, 1, members, below, spec, has_superior=False)
        for values in (rng.random(12), rng.random((12, 2)), rng.integers(0, 5, 12)):
            for idx in (np.arange(4), np.array([1, 3]), np.array([2])):
                np.testing.assert_array_equal(layer.leaf_values(values, idx), values[members[idx]])
                np.testing.assert_array_equal(
                    layer.subordinate_values(values, idx), values[members[idx]]
                )


def test_pass_cache_lives_for_one_controller_pass() -> None:
    """Statistics share per-agent arrays only while the controllers decide, and a level with
    behaviors of its own (which may change the world) empties the cache for the levels below."""
    h = random_hierarchy(3, (2, 2), VectorisedRuntime)
    top, low = h.layers[1], h.layers[0]
    calls: list[str] = []
    seen: list[bool] = []

    def compute() -> np.ndarray:
        calls.append("computed")
        return np.zeros(h.world.n_agents)

    def spy(rt: Runtime, layer: object, put: bool) -> None:
        inner = rt._decide_and_act

        def wrapped(forced: np.ndarray | None) -> np.ndarray:
            assert layer.pass_cache is not None  # type: ignore[attr-defined]
            if put:
                layer.per_pass("probe", compute)  # type: ignore[attr-defined]
            else:
                seen.append("probe" in layer.pass_cache)  # type: ignore[attr-defined]
            return inner(forced)

        rt._decide_and_act = wrapped  # type: ignore[method-assign]

    spy(h.runtimes[2], top, True)
    spy(h.runtimes[1], low, False)
    h.step()
    assert calls == ["computed"]
    assert seen == [True]
    assert top.pass_cache is None
    assert low.pass_cache is None
    assert top.per_pass("probe", compute) is not top.per_pass("probe", compute)  # no pass: fresh
    calls.clear()
    h._own_behaviors[2] = True  # as if the top level ran a behavior of its own
    h.step()
    assert seen == [True, False]


def test_unread_transitions_are_not_built() -> None:
    """Levels below the top skip building transition rows; their trajectories are unchanged."""
    a = random_hierarchy(5, (2, 2), VectorisedRuntime)
    b = random_hierarchy(5, (2, 2), VectorisedRuntime)
    assert [rt.keep_transitions for rt in a.runtimes] == [False, False, True]
    for rt in b.runtimes:
        rt.keep_transitions = True
    for _ in range(60):
        np.testing.assert_array_equal(a.step(), b.step())
        for x, y in zip(a.stacks(), b.stacks(), strict=True):
            np.testing.assert_array_equal(x, y)
    case = random_library(Testbed.VOCABULARY, 2, depth=2)
    kept = VectorisedRuntime(Testbed(6, 1), case.root, case.catalog)
    dropped = VectorisedRuntime(Testbed(6, 1), case.root, case.catalog)
    dropped.keep_transitions = False
    rows = 0
    for _ in range(40):
        rows += len(kept.step().transitions)
        assert len(dropped.step().transitions) == 0
        np.testing.assert_array_equal(kept.stacks(), dropped.stacks())
    assert rows > 0


def test_library_functions_get_their_levels_vocabulary() -> None:
    """A controller library given as a function is read against its level's vocabulary as the
    levels are built, and runs exactly as the same library given as a list."""
    plain = random_hierarchy(7, (2, 2), VectorisedRuntime)
    agents = random_library(Testbed.VOCABULARY, 7, depth=2)
    libraries = [list(c.automata.values()) for c in plain.catalogs[1:]]
    seen: list[object] = []

    def reader(k: int) -> Callable[[Vocabulary], list[Automaton]]:
        def read(vocab: Vocabulary) -> list[Automaton]:
            seen.append(vocab)
            return libraries[k]

        return read

    top = plain.runtimes[-1].program.root
    lazy = Hierarchy(
        Testbed(plain.world.n_agents, 7),
        agents.catalog,
        agent_root=agents.root,
        branching=(2, 2),
        top=top,
        controller_libraries=[reader(0), reader(1)],
        specs=[controllers_for_testbed(1), controllers_for_testbed(2)],
    )
    assert seen == [layer.vocab for layer in lazy.layers]
    for _ in range(60):
        plain.step()
        lazy.step()
        for a, b in zip(plain.stacks(), lazy.stacks(), strict=True):
            np.testing.assert_array_equal(a, b)


def _two_step() -> Automaton:
    """An agent automaton whose progress shows: ``first`` on its first step, ``second`` after."""
    return Automaton(
        "two-step",
        (State("start", S), State("first", B, Ref("rest")), State("second", B, Ref("rest"))),
        (Ref("near", ("home",)),),
        (),
        (
            always("start", "first", **{"near(home)": 0.0}),
            always("first", "second", **{"near(home)": 0.0}),
            always("second", "second", **{"near(home)": 0.0}),
        ),
    )


@pytest.mark.parametrize("runtime", [ReferenceInterpreter, VectorisedRuntime])
def test_same_behavior_in_two_states_restarts_an_agent_but_not_a_command(
    runtime: type[Runtime],
) -> None:
    """Design section 3 applies to each automaton's own state.

    A single agent moving between two states that run the same automaton restarts it (``s' !=
    s``: the child gets a fresh instance). A controller moving between two states that command
    the same behavior does not restart its subordinates: the commanded behavior is their
    top-level state, and it has not changed (design section 5: subordinates switch to ``B``
    "until the controller changes state" to another command). docs/model.md says so.
    """
    vocab = Testbed.VOCABULARY
    two_step = _two_step()
    x_y = (State("start", S), State("x", A, Ref("two-step")), State("y", A, Ref("two-step")))
    patrol = Automaton(
        "patrol",
        x_y,
        (Ref("near", ("home",)),),
        (),
        tuple(
            always(a, b, **{"near(home)": 0.0}) for a, b in [("start", "x"), ("x", "x"), ("y", "y")]
        ),
    )
    catalog = Catalog(vocab, [two_step, patrol])
    single = runtime(Testbed(3, 0), "patrol", catalog)
    for _ in range(3):
        single.step()
    assert single.stack_names(0) == ["x", "second"]
    y = [s.name for s in single.program.root.states].index("y")
    single.step(np.full(3, y, dtype=np.intp))
    assert single.stack_names(0) == ["y", "first"]  # a fresh instance of two-step

    agents = Catalog(vocab, [two_step])
    spec = controllers_for_testbed()
    cvocab = controller_vocabulary(agents, spec, has_superior=False)
    boss = Automaton(
        "boss",
        (State("start", S), State("x", B, Ref("two-step")), State("y", B, Ref("two-step"))),
        (Ref("someone-done"),),
        (),
        tuple(
            always(a, b, **{"someone-done": 0.0})
            for a, b in [("start", "x"), ("x", "x"), ("y", "y")]
        ),
    )
    Catalog(cvocab, [boss])
    h = Hierarchy(Testbed(6, 0), agents, branching=(3,), top=boss, specs=[spec], runtime=runtime)
    for _ in range(3):
        h.step()
    agent_rt = h.runtimes[0]
    assert [agent_rt.stack_names(i) for i in range(6)] == [["two-step", "second"]] * 6
    top_y = [s.name for s in h.runtimes[1].program.root.states].index("y")
    h.step(np.full(2, top_y, dtype=np.intp))
    assert h.runtimes[1].stack_names(0) == ["y"]
    # The command is unchanged, so the subordinates go on where they were.
    assert [agent_rt.stack_names(i) for i in range(6)] == [["two-step", "second"]] * 6


RUNTIMES = {
    "reference": ReferenceInterpreter,
    **{b: partial(VectorisedRuntime, backend=b) for b in available_backends()},
}


@pytest.mark.parametrize("name", sorted(RUNTIMES))
def test_a_one_shot_command_stands_until_the_controller_leaves_it(name: str) -> None:
    """A controller in its one-shot ``jump`` wrapper: its agents jump once, on entry, and stay
    in the commanded ``jump`` (doing nothing) while it stays; leaving the wrappers for a
    counter state, which runs no behavior, sends them back to ``start``."""
    boss = Automaton(
        "boss",
        (
            State("start", S),
            State("jump", B, Ref("jump")),
            State("rest", B, Ref("rest")),
            State("count", StateKind.INCREMENT_COUNTER),
        ),
        (),
    )
    world = Testbed(6, 0)
    h = Hierarchy(
        world,
        Catalog(Testbed.VOCABULARY),
        branching=(3,),
        top=boss,
        specs=[controllers_for_testbed(1)],
        runtime=RUNTIMES[name],
    )
    assert h.layers[0].vocabulary().behaviors["jump"].one_shot
    assert not h.layers[0].vocabulary().behaviors["rest"].one_shot
    agents = h.runtimes[0]
    names = agents.program.root.state_names

    def commanded() -> list[str]:
        return [names[i] for i in agents.stacks()[:, 0]]

    for want in ["jump", "jump", "jump", "rest", "rest", "count", "count", "jump"]:
        h.step(np.full(2, boss.state_names.index(want), dtype=np.intp))
        below = "start" if want == "count" else want
        assert commanded() == [below] * 6, (want, commanded())
    assert world.jumps.tolist() == [2] * 6  # once per entry of the controller's jump


def homing_team(branching: tuple[int, ...], runtime: Callable[..., Runtime]) -> Hierarchy:
    """Agents sent home by level-1 controllers (``lead``: go-home until everyone is done, then
    raise ``done``), under a level-2 controller that keeps them leading: agents and level-1
    controllers raise ``done`` at different steps."""
    agents = Catalog(Testbed.VOCABULARY, [go_home()])
    lead = Automaton(
        "lead",
        (State("start", S), State("home", B, Ref("go-home")), State("done", F)),
        (Ref("everyone-done"),),
        (),
        (
            always("start", "home", **{"everyone-done": 0.0}),
            always("home", "home", **{"everyone-done": 0.0}),
            always("home", "done", **{"everyone-done": 1.0}),
        ),
    )
    specs = [controllers_for_testbed(k + 1) for k in range(len(branching))]
    top: Automaton = lead
    libraries: list[list[Automaton]] = [[]]
    if len(branching) == 2:
        top = Automaton(
            "top",
            (State("start", S), State("lead", B, Ref("lead"))),
            (),
            (),
            (always("start", "lead"),),
        )
        libraries = [[lead], []]
    return Hierarchy(
        Testbed(int(np.prod(branching)) * 2, 4),
        agents,
        branching=branching,
        top=top,
        controller_libraries=libraries,
        specs=specs,
        runtime=runtime,
    )


@pytest.mark.skipif("numba" not in available_backends(), reason="Numba cannot run here")
@pytest.mark.parametrize("branching", [(3,), (2, 3)])
def test_compiled_counts_equal_their_numpy_forms(branching: tuple[int, ...]) -> None:
    """``count_flag``, ``count_feature`` and ``count_leaf_flag`` (the testbed controllers'
    ``how-many-done``, ``how-many-near-home`` and ``agents-done``): the compiled form gives the
    numpy form's values at every level and step, on random teams and on one whose members
    raise ``done`` one after another, and every count takes more than one value."""
    from hitab.model.compiled import arguments
    from hitab.runtime.jit import compiled

    names = ("how-many-done", "how-many-near-home", "agents-done")
    seen: dict[str, set[float]] = {f: set() for f in names}
    numba = partial(VectorisedRuntime, backend="numba")
    teams = [homing_team(branching, numba)] + [
        random_hierarchy(s, branching, numba) for s in range(2)
    ]
    for h in teams:
        for _ in range(150):
            h.step()
            for layer in h.layers:
                idx = np.arange(layer.n_agents, dtype=np.int64)
                for f in names:
                    spec = layer.vocabulary().features[f]
                    assert spec.compiled is not None
                    want = spec.fn(layer, idx, ())
                    got = np.full(layer.n_agents, -1.0)
                    ints = np.asarray(arguments(spec.compiled, layer, ()), dtype=np.int64)
                    compiled(spec.compiled.fn)(layer.compiled_state(), idx, ints, got)
                    np.testing.assert_array_equal(want, got, err_msg=f)
                    seen[f].update(want.tolist())
    assert all(len(v) > 1 for v in seen.values()), seen

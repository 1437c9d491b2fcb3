"""Agent hierarchies: commands flow down, statistics flow up, both runtimes agree."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hitab.errors import HitabError
from hitab.model import Automaton, Catalog, Example, Ref, State, StateKind
from hitab.runtime import ReferenceInterpreter, Runtime, VectorisedRuntime
from hitab.teams.hierarchy import Hierarchy, controller_vocabulary, parse_structure
from hitab.testing import controllers_for_testbed, random_library
from hitab.worlds.testbed import Testbed

S, B, A, F = StateKind.START, StateKind.BEHAVIOR, StateKind.AUTOMATON, StateKind.FLAG


def random_hierarchy(seed: int, branching: tuple[int, ...], runtime: type[Runtime]) -> Hierarchy:
    agents = random_library(Testbed.vocabulary(), seed, depth=2)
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
    ref = random_hierarchy(seed, branching, ReferenceInterpreter)
    vec = random_hierarchy(seed, branching, VectorisedRuntime)
    for t in range(120):
        ref.step()
        vec.step()
        for level, (a, b) in enumerate(zip(ref.stacks(), vec.stacks(), strict=True)):
            np.testing.assert_array_equal(a, b, err_msg=f"level {level} differs at step {t}")
        np.testing.assert_array_equal(ref.world.pos, vec.world.pos)  # type: ignore[attr-defined]


def test_random_hierarchies_exercise_commands() -> None:
    """Across seeds, controllers do switch their subordinates' behaviors."""
    switched = 0
    for seed in range(12):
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


def test_controller_commands_and_reads_flags() -> None:
    """A controller sends its agents home; when one is done it makes them all rest."""
    vocab = Testbed.vocabulary()
    go_home = Automaton(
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
    agents = Catalog(vocab, [go_home])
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
    agents = random_library(Testbed.vocabulary(), 1, depth=1)
    with pytest.raises(HitabError, match="needs a multiple of 6 agents"):
        Hierarchy(
            Testbed(5, 0),
            agents.catalog,
            branching=(3, 2),
            top="x",
            specs=[controllers_for_testbed(1), controllers_for_testbed(2)],
        )
